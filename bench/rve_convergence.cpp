// Quasi-static convergence of the RVE strength (docs/rve_experiments.md): one RVE, built once and copied,
// loaded to failure at each strain_per_transit:dt_factor[:fast_per_transit] given (fast: the
// adaptive rate's elastic rate, experiment/rate_control.hpp; 0 or absent: constant); one line per run:
//   kind size seed strain_per_transit dt_factor steps wall_s strength_MPa strain_at_peak modulus_GPa ...
//   rve_convergence --size-um 30 --kind compression --runs 2e-5:1 --runs 6.67e-6:0.5 --runs 1e-5:2:1e-4
// Materials as the examples (--parameters, --sigma0; examples/support/materials.hpp), named on stderr.
#include "../examples/support/materials.hpp"
#include "crackle/experiment/transverse_test.hpp"
#include "crackle/specimen/rve.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

using namespace crackle;

int main(int argc, char** argv) {
    CLI::App app{"RVE strength against loading rate and time step"};
    double size_um = 30.0;
    std::uint64_t seed = 1;
    int threads = 1;
    std::string kind = "compression";
    std::vector<std::string> runs{"2e-5:1"};
    std::string csv;
    double porosity = 0.16;  // the examples' (0.17 reproduces the session-3 tables)
    double damping = experiment::TransverseTest<specimen::RveModel>{}.damping;
    experiment::DamageHoldOptions hold;
    examples::MaterialsOptions materials;
    examples::add_materials_options(app, materials);
    app.add_option("--size-um", size_um, "RVE side (um)")->capture_default_str();
    app.add_option("--seed", seed, "RVE number")->capture_default_str();
    app.add_option("--threads", threads, "threads")->check(CLI::Range(1, 64))->capture_default_str();
    app.add_option("--kind", kind, "compression or shear")->check(CLI::IsMember({"compression", "shear"}))->capture_default_str();
    app.add_option("--runs", runs, "strain_per_transit:dt_factor, one per run")->capture_default_str();
    app.add_option("--porosity", porosity, "packing porosity")->capture_default_str();
    app.add_option("--damping", damping, "local damping alpha of every run")->check(examples::number_in(0.0, 1.0))->capture_default_str();
    app.add_flag("--hold", hold.enabled, "stop the boundary while pairs break (experiment/damage_hold.hpp)");
    app.add_option("--calm-transits", hold.calm_transits, "hold: no break for this many transits")->capture_default_str();
    app.add_option("--hold-energy-ratio", hold.energy_ratio, "hold: kinetic/strain energy to resume")->capture_default_str();
    app.add_option("--csv", csv, "record table of the last run to this file");
    CLI11_PARSE(app, argc, argv);
    try {
        specimen::RveSpec spec;
        spec.box = size_um * 1e-6;
        spec.seed = seed;
        spec.packing.porosity = porosity;
        spec.packing.threads = spec.bonding.threads = threads;
        examples::apply_materials(materials, spec);
        const specimen::Rve rve = specimen::make_rve(spec);
        std::fprintf(stderr, "rve_convergence: %s; %zu bonds\n", examples::materials_text(spec).c_str(), rve.bonding.bonds);
        std::printf("kind,size_um,seed,particles,strain_per_transit,dt_factor,steps,wall_s,strength_MPa,strain_at_peak,"
                    "failure_strain,modulus_GPa,dt_s,density_scaled,max_mass_factor,crack_angle_peak_deg,release_events,complete,"
                    "fast_per_transit,switch_strain,switch_by_damage,hold,calm_transits,holds,held_steps,forced_resumes,"
                    "record_strength_MPa,damping\n");
        for (const auto& s : runs) {
            const auto colon = s.find(':');
            if (colon == std::string::npos) throw InvalidArgument(fmt::format("--runs {}: expected rate:dt_factor", s));
            experiment::TransverseTest<specimen::RveModel> t;
            t.kind = kind == "shear" ? experiment::TransverseKind::shear : experiment::TransverseKind::compression;
            t.strain_per_transit = std::stod(s.substr(0, colon));
            const auto colon2 = s.find(':', colon + 1);
            t.dt_factor = std::stod(s.substr(colon + 1, colon2 - colon - 1));
            if (colon2 != std::string::npos) t.adaptive.fast_per_transit = std::stod(s.substr(colon2 + 1));
            t.hold = hold;
            t.damping = damping;
            t.csv = csv;
            auto model = rve.model;
            model.set_threads(threads);
            const auto r = experiment::run_transverse_test(model, t);
            std::printf("%s,%g,%llu,%zu,%g,%g,%lld,%.1f,%.2f,%.5f,%.5f,%.3f,%.3g,%d,%.3g,%.1f,%zu,%d,%g,%.5f,%d,%d,%g,%lld,%lld,%lld,%.2f,%g\n", kind.c_str(), size_um,
                        static_cast<unsigned long long>(seed), r.particles, t.loading_rate(), t.time_step_factor(),
                        static_cast<long long>(r.steps), r.wall_seconds, r.curve.strength * 1e-6, r.curve.strain_at_peak,
                        r.curve.failure_strain, r.curve.modulus * 1e-9, r.dt, r.density_scaled ? 1 : 0,
                        r.max_mass_factor, r.band_at_peak.inclination_deg, r.release_events, r.complete ? 1 : 0,
                        t.adaptive.fast_per_transit, r.rate_switch.strain, r.rate_switch.by_damage ? 1 : 0, hold.enabled ? 1 : 0, hold.calm_transits,
                        static_cast<long long>(r.hold.holds), static_cast<long long>(r.hold.held_steps),
                        static_cast<long long>(r.hold.forced_resumes), r.curve.record_strength * 1e-6, damping);
            for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rve_convergence: %s\n", e.what());
        return 1;
    }
    return 0;
}
