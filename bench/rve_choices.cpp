// The modelling choices the paper leaves open, and the readings of what the paper did
// (docs/modelling_choices.md, docs/fidelity.md): one RVE, built once with the
// shipped calibrated materials (sigma0 installed before bonding), copied per variant; each
// variant changes one choice on the copy (materials set, pair Params remade) and runs C1
// (tension), C2 (shear) and C3 (compression) at one fixed rate. Strengths are comparable with
// each other at that rate, not rate-converged. One CSV row per run:
//   variant,case,setting,strength_MPa,sigma22_MPa,tau23_MPa,strain_at_peak,debonds_peak,
//   matrix_cracks_peak,debonds_end,matrix_cracks_end,interface_yields_peak,steps,wall_s,complete
// (sigma22 and tau23 at the peak; complete 0: no final failure by the strain cap, so the
// strength is the largest stress up to the cap). --curves DIR writes DIR/variant_case.csv.
// `setting` is read back from the copy's pair Params after the change (so a variant that did
// not take shows it). Examples:
//   rve_choices --list
//   rve_choices --size-um 25 --variants baseline,soft_1 --csv out/choices_a.csv
#include "crackle/experiment/biaxial.hpp"
#include "crackle/specimen/interface_perimeter.hpp"
#include "crackle/specimen/rve.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

using namespace crackle;
using specimen::fibre_phase;
using specimen::matrix_phase;
using specimen::RveModel;

namespace {

struct Variant {
    std::string name, what;
    std::function<void(RveModel&, const specimen::RveMaterials&, const specimen::Rve&)> apply;
    double rate = 0.0;  // strain per transit; 0: the run's --rate
};

void set_interface(RveModel& m, const law::InterfaceMaterial& im) {
    auto& law = m.law<law::SofteningInterface>();
    law.set_material(matrix_phase, fibre_phase, im);
    law.set_material(fibre_phase, fibre_phase, im);  // across two fibres (specimen/rve.hpp)
    m.refresh_params<law::SofteningInterface>();
}

Variant softening(double ratio) {
    return {fmt::format("soft_{:g}", ratio), fmt::format("interface softening_ratio {:g} (default 2)", ratio),
            [ratio](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                auto im = mat.interface;
                im.softening_ratio = ratio;
                set_interface(m, im);
            }};
}

Variant interface_strength(double factor) {
    return {fmt::format("iface_x{:g}", factor), fmt::format("interface strength x {:g}", factor),
            [factor](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                auto im = mat.interface;
                im.tensile_strength *= factor;
                im.shear_strength *= factor;
                set_interface(m, im);
            }};
}

Variant matrix_strength(double mpa) {
    return {fmt::format("matrix_{:g}", mpa), fmt::format("matrix bond strength {:g} MPa", mpa),
            [mpa](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                auto b = mat.matrix.bond();
                b.tensile_strength = b.shear_strength = mpa * 1e6;
                m.law<law::ParallelBond>().set_material(matrix_phase, matrix_phase, b);
                m.refresh_params<law::ParallelBond>();
            }};
}

Variant friction(double mu) {
    return {fmt::format("friction_{:g}", mu), fmt::format("contact friction {:g} (both phases)", mu),
            [mu](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                auto& c = m.law<law::LinearContact>();
                auto cm = mat.matrix.contact(), cf = mat.fibre.contact();
                cm.friction = cf.friction = mu;
                c.set_material(matrix_phase, cm);
                c.set_material(fibre_phase, cf);
                m.refresh_params<law::LinearContact>();
            }};
}

Variant contact_mode(const char* name, law::ContactMode mode, const char* what) {
    return {name, what, [mode](RveModel& m, const specimen::RveMaterials&, const specimen::Rve&) {
                m.law<law::LinearContact>().set_contact_mode(matrix_phase, fibre_phase, mode);
                m.refresh_params<law::LinearContact>();
            }};
}

// Paper 4.1, "the micro DEM parameters for the fibre/matrix interface are assumed to be the same
// as those of fibres", read literally: each matrix-fibre interface pair also carries a parallel
// bond with the fibre's stiffness, beside the softening contact. Its strength: the interface's
// (the matrix cohesion), or with `fibre_strength` the fibre's (unbreakable: the fibres are).
Variant interface_bond(const char* name, bool fibre_strength) {
    return {name,
            fibre_strength ? "matrix-fibre pairs also carry a fibre parallel bond (fibre stiffness and strength: never breaks)"
                           : "matrix-fibre pairs also carry a fibre parallel bond (fibre stiffness, interface strength)",
            [fibre_strength](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                auto b = mat.fibre.bond();
                if (!fibre_strength) {
                    b.tensile_strength = mat.interface.tensile_strength;
                    b.shear_strength = mat.interface.shear_strength;
                }
                m.law<law::ParallelBond>().set_material(matrix_phase, fibre_phase, b);
                const auto& p = m.particles();
                const auto& is = m.pair_set<law::SofteningInterface>();
                std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
                for (std::size_t k = 0; k < is.size(); ++k)
                    if (!is.removed[k] && p.phase[is.first[k]] != p.phase[is.second[k]])
                        pairs.emplace_back(is.first[k], is.second[k]);
                for (const auto& [i, j] : pairs) m.bond<law::ParallelBond>(i, j);
            }};
}

// Each matrix-fibre interface pair's strength from its share of the fibre's perimeter
// (specimen/interface_perimeter.hpp) instead of 2 R_min; `ratio` > 0 also sets the softening ratio.
Variant perimeter_share(std::string name, double ratio) {
    return {std::move(name),
            ratio > 0.0 ? fmt::format("interface strength per perimeter length (share of 2 pi R_f), softening ratio {:g}", ratio)
                        : std::string("interface strength per perimeter length (each pair its share of 2 pi R_f)"),
            [ratio](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve& rve) {
                if (ratio > 0.0) {
                    auto im = mat.interface;
                    im.softening_ratio = ratio;
                    set_interface(m, im);
                }
                const auto rep = specimen::apportion_interface_perimeter(m, rve.layout, rve.fibre_of);
                std::fprintf(stderr, "perimeter shares: %zu pairs on %zu fibres own %.4g of %.4g m of perimeter; "
                                     "mean share / old width %.4g\n",
                             rep.pairs, rep.fibres, rep.owned, rep.perimeter, rep.mean_share_over_width);
            }};
}

std::vector<Variant> all_variants() {
    std::vector<Variant> v;
    v.push_back({"baseline", "shipped calibrated materials, sigma0 1 MPa", {}});
    for (double r : {1.0, 5.0, 20.0, 50.0, 100.0, 300.0, 1000.0}) v.push_back(softening(r));
    v.push_back({"soft_never", "interface never fails (plastic displacement limit U = INFINITY)",
                 [](RveModel& m, const specimen::RveMaterials& mat, const specimen::Rve&) {
                     auto im = mat.interface;
                     im.plastic_displacement_limit = INFINITY;
                     set_interface(m, im);
                 }});
    for (double f : {1.5, 2.0}) v.push_back(interface_strength(f));
    // Only matrix-fibre pairs: the fibre-fibre interfaces (across two fibres) share phase (1, 1)
    // with the fibre bonds, which keep their contact (PFC: a parallel bond acts beside it).
    v.push_back(contact_mode("iface_contact_unbonded", law::ContactMode::unbonded,
                             "matrix-fibre contacts only once their interface has failed (PFC: one model per contact)"));
    v.push_back(contact_mode("iface_contact_never", law::ContactMode::never,
                             "no matrix-fibre contacts at all, also after debonding (what the contact carries)"));
    for (double s : {75.0, 88.0}) v.push_back(matrix_strength(s));
    for (double mu : {0.25, 1.0}) v.push_back(friction(mu));
    v.push_back({"rate_3e-5", "baseline at 3e-5 strain per transit", {}, 3e-5});
    v.push_back(interface_bond("iface_pb_fibre_k", false));
    v.push_back(interface_bond("iface_pb_fibre", true));
    v.push_back(perimeter_share("iface_perimeter", 0.0));
    for (double r : {100.0, 1000.0}) v.push_back(perimeter_share(fmt::format("iface_perimeter_soft_{:g}", r), r));
    return v;
}

// What the copy's Params say now: interface strength and U / elastic peak displacement (first
// matrix-fibre interface), matrix bond strength (first matrix bond), contact friction and the
// matrix-fibre contacts with zero stiffness (the unbonded mode zeroes them at the first step).
std::string setting_of(const RveModel& m) {
    const auto& p = m.particles();
    std::string s;
    const auto& is = m.pair_set<law::SofteningInterface>();
    for (std::size_t k = 0; k < is.size(); ++k)
        if (p.phase[is.first[k]] != p.phase[is.second[k]]) {
            const auto& q = is.params[k];
            s += fmt::format("iface {:.4g} MPa U/u_peak {:.4g}", q.tensile_force / q.area * 1e-6,
                             q.plastic_limit / std::max(q.tensile_force / q.kn, q.shear_force / q.ks));
            break;
        }
    const auto& bs = m.pair_set<law::ParallelBond>();
    for (std::size_t k = 0; k < bs.size(); ++k)
        if (p.phase[bs.first[k]] == matrix_phase && p.phase[bs.second[k]] == matrix_phase) {
            s += fmt::format("; matrix bond {:.4g} MPa", bs.params[k].tensile_strength * 1e-6);
            break;
        }
    std::size_t mixed_bonds = 0;
    double mixed_strength = NAN;
    for (std::size_t k = 0; k < bs.size(); ++k)
        if (!bs.removed[k] && p.phase[bs.first[k]] != p.phase[bs.second[k]])
            ++mixed_bonds, mixed_strength = bs.params[k].tensile_strength;
    if (mixed_bonds > 0) s += fmt::format("; {} matrix-fibre bonds of {:.4g} MPa", mixed_bonds, mixed_strength * 1e-6);
    const auto& cs = m.pair_set<law::LinearContact>();
    std::size_t off = 0, mixed = 0;
    double mu = NAN;
    for (std::size_t k = 0; k < cs.size(); ++k) {
        if (std::isnan(mu)) mu = cs.params[k].friction;
        if (p.phase[cs.first[k]] != p.phase[cs.second[k]]) ++mixed, off += cs.params[k].kn == 0.0;
    }
    return s + fmt::format("; friction {:g}; matrix-fibre contacts off {}/{}", mu, off, mixed);
}

constexpr const char* header =
    "variant,case,setting,strength_MPa,sigma22_MPa,tau23_MPa,strain_at_peak,debonds_peak,matrix_cracks_peak,debonds_end,"
    "matrix_cracks_end,interface_yields_peak,steps,wall_s,complete,size_um,seed,rate,dt_factor,band_deg,band_significance\n";

// Matrix-fibre contacts with zero springs against intact matrix-fibre interfaces now (after a
// run: the unbonded mode should leave exactly the contacts of intact interfaces at zero).
std::string contacts_left(RveModel& m) {
    const auto& p = m.particles();
    const auto& cs = m.pair_set<law::LinearContact>();
    const auto& is = m.pair_set<law::SofteningInterface>();
    std::size_t zero = 0, intact = 0, intact_touching = 0;
    for (std::size_t k = 0; k < cs.size(); ++k) zero += p.phase[cs.first[k]] != p.phase[cs.second[k]] && cs.params[k].kn == 0.0;
    for (std::size_t k = 0; k < is.size(); ++k)
        if (!is.removed[k] && p.phase[is.first[k]] != p.phase[is.second[k]]) {
            ++intact;
            intact_touching += m.geometry(is.first[k], is.second[k]).gap < m.neighbour_search().skin(p.radius);
        }
    return fmt::format("{} matrix-fibre contacts with zero springs; {} intact matrix-fibre interfaces, {} of them "
                       "within the skin", zero, intact, intact_touching);
}

struct Case {
    const char* id;
    experiment::BiaxialPath path;
};
constexpr Case cases[] = {{"C1", experiment::BiaxialPath::tension},
                          {"C2", experiment::BiaxialPath::shear},
                          {"C3", experiment::BiaxialPath::compression}};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"RVE strength against the modelling choices and readings the paper leaves open"};
    double size_um = 25.0, rate = 1e-4, dt_factor = 2.0, porosity = 0.17, sigma0 = 1e6;
    std::uint64_t seed = 1;
    int threads = 1;
    std::vector<std::string> names, case_ids{"C1", "C2", "C3"};
    std::string csv, curves;
    bool list = false, fixed_c2 = false;
    double dt_seconds = 0.0, platen_speed = 0.0;
    bool table2 = false;
    app.add_option("--size-um", size_um, "RVE side (um)")->capture_default_str();
    app.add_option("--seed", seed, "RVE number")->capture_default_str();
    app.add_option("--rate", rate, "strain per elastic wave transit (a variant may set its own)")->capture_default_str();
    app.add_option("--dt-factor", dt_factor, "time step / critical")->capture_default_str();
    app.add_option("--porosity", porosity, "packing porosity")->capture_default_str();
    app.add_option("--sigma0", sigma0, "stress installed before bonding (Pa)")->capture_default_str();
    app.add_option("--threads", threads, "threads")->check(CLI::Range(1, 64))->capture_default_str();
    app.add_option("--variants", names, "variants to run (default: all; see --list)")->delimiter(',');
    app.add_option("--cases", case_ids, "cases to run")->delimiter(',')->check(CLI::IsMember({"C1", "C2", "C3"}));
    app.add_option("--csv", csv, "append the rows to this file too (header when it is new)");
    app.add_option("--curves", curves, "write each run's record table to DIR/variant_case.csv (DIR must exist)")
        ->check(CLI::ExistingDirectory);
    app.add_flag("--c2-fixed-normal", fixed_c2, "C2 with the edges' normal fixed (BiaxialTest::pure_shear = false), as "
                                              "docs/modelling_choices.md measured it; default: sigma22 servoed to 0");
    app.add_option("--dt-seconds", dt_seconds, "time step in seconds (the paper's 1e-9), instead of --dt-factor: the "
                                               "factor is this over each run's critical step (density scaling above 0.8)");
    app.add_option("--platen-speed", platen_speed, "speed of each platen or edge in m/s (the paper's 5e-3), instead of "
                                                   "--rate: the rate is 2 v / c over the RVE's true-mass wave speed c");
    app.add_flag("--table2", table2, "build the RVE with Table 2's micro constants as given (matrix E* 4 GPa, kn/ks 5; "
                                     "fibre and interface 70 GPa, 2.5) instead of the calibrated ones; strengths stay calibrated");
    app.add_flag("--list", list, "list the variants and exit");
    CLI11_PARSE(app, argc, argv);
    try {
        for (const auto& [name, v] : {std::pair{"--platen-speed", platen_speed}, std::pair{"--dt-seconds", dt_seconds}})
            if (!(std::isfinite(v) && v >= 0.0)) throw_invalid(name, v, "must be a finite number >= 0 (0: not used)");
        const auto variants = all_variants();
        if (list) {
            for (const auto& v : variants) std::printf("%-18s %s\n", v.name.c_str(), v.what.c_str());
            return 0;
        }
        std::vector<const Variant*> chosen;
        for (const auto& n : names) {
            const Variant* f = nullptr;
            for (const auto& v : variants) f = v.name == n ? &v : f;
            if (!f) throw InvalidArgument(fmt::format("--variants: unknown variant '{}' (see --list)", n));
            chosen.push_back(f);
        }
        if (names.empty())
            for (const auto& v : variants) chosen.push_back(&v);

        const auto t0 = std::chrono::steady_clock::now();
        specimen::RveSpec spec;
        spec.box = size_um * 1e-6;
        spec.seed = seed;
        spec.packing.porosity = porosity;
        spec.packing.threads = spec.bonding.threads = threads;
        spec.bonding.installed.target = sigma0;
        specimen::with_materials(spec, specimen::shipped_rve_materials());
        if (table2) {
            auto& mm = spec.materials.matrix;
            auto& fm = spec.materials.fibre;
            mm.set_modulus(materials::matrix_table2.effective_modulus);
            mm.set_stiffness_ratio(materials::matrix_table2.stiffness_ratio);
            fm.set_modulus(materials::fibre_table2.effective_modulus);
            fm.set_stiffness_ratio(materials::fibre_table2.stiffness_ratio);
            spec.materials.interface.effective_modulus = fm.bond_modulus;  // "the same as those of fibres" (4.1)
            spec.materials.interface.stiffness_ratio = fm.bond_stiffness_ratio;
        }
        const specimen::Rve rve = specimen::make_rve(spec);
        std::fprintf(stderr, "RVE #%llu %g um: %zu particles, %zu interface pairs (%zu fibre-fibre), %zu matrix bonds; "
                             "wall stress %.3g MPa before bonding; %.1f s\n",
                     static_cast<unsigned long long>(seed), size_um, rve.counts.particles, rve.counts.interface_pairs,
                     rve.counts.fibre_fibre_interfaces, rve.counts.matrix_bonds, rve.bonding.installed.after * 1e-6,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

        std::FILE* out = nullptr;
        if (!csv.empty()) {
            const bool fresh = !std::ifstream(csv).good();
            out = std::fopen(csv.c_str(), "a");
            if (!out) throw InvalidArgument(fmt::format("--csv {}: cannot open for appending", csv));
            if (fresh) std::fputs(header, out);
        }
        std::fputs(header, stdout);
        for (const Variant* v : chosen)
            for (const auto& c : cases) {
                if (std::find(case_ids.begin(), case_ids.end(), c.id) == case_ids.end()) continue;
                RveModel model = rve.model;
                model.set_threads(threads);
                if (v->apply) v->apply(model, spec.materials, rve);
                const std::string setting = setting_of(model);
                double r_v = v->rate > 0.0 ? v->rate : rate, dt_f = dt_factor;
                experiment::BiaxialTest t{.path = c.path, .label = c.id};
                if (platen_speed > 0.0) {  // the runner's c: sqrt(wave_modulus / mean density), true masses
                    double mass = 0.0, area = 0.0;
                    for (std::size_t i = 0; i < model.size(); ++i)
                        mass += model.particles().mass[i], area += std::numbers::pi * std::pow(model.particles().radius[i], 2);
                    r_v = 2.0 * platen_speed / std::sqrt(t.wave_modulus / (mass / area));
                }
                if (dt_seconds > 0.0) dt_f = dt_seconds / model.critical_time_step().dt;
                if (platen_speed > 0.0 || dt_seconds > 0.0)
                    std::fprintf(stderr, "%s %s: %g strain per transit, dt %g x critical\n", v->name.c_str(), c.id, r_v, dt_f);
                t.strain_per_transit = r_v;
                t.dt_factor = dt_f;
                t.pure_shear = !fixed_c2;
                if (!curves.empty()) t.csv = std::filesystem::path(curves) / fmt::format("{}_{}.csv", v->name, c.id);
                const auto r = experiment::run_biaxial_test(model, t);
                const std::string row = fmt::format(
                    "{},{},\"{}\",{:.3f},{:.3f},{:.3f},{:.5f},{},{},{},{},{},{},{:.1f},{},{:g},{},{:g},{:g},{:.1f},{:.1f}\n", v->name, c.id, setting,
                    r.strength * 1e-6, r.peak.sigma22 * 1e-6, r.peak.tau23 * 1e-6, r.strain_at_peak, r.at_peak.debondings(), r.at_peak.matrix_cracks(),
                    r.at_end.debondings(), r.at_end.matrix_cracks(), r.at_peak.interface_yields(), r.steps,
                    r.wall_seconds, r.complete ? 1 : 0, size_um, seed, r_v, dt_f, r.band.angle_deg, r.band.significance);
                std::fputs(row.c_str(), stdout);
                std::fflush(stdout);
                if (out) std::fputs(row.c_str(), out), std::fflush(out);
                std::fprintf(stderr, "%s %s: %s\n", v->name.c_str(), c.id, contacts_left(model).c_str());
                for (const auto& w : r.warnings) std::fprintf(stderr, "warning (%s %s): %s\n", v->name.c_str(), c.id, w.c_str());
            }
        if (out) std::fclose(out);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rve_choices: %s\n", e.what());
        return 1;
    }
    return 0;
}
