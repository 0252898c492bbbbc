// Effective transverse elasticity against RVE size (paper 4.1, Fig 9) as a resumable sweep: each
// case builds RVE #seed of one size from the calibrated materials (as make_rve does) and measures
// E2, nu23, G23 with the small-strain homogeneous probe (experiment/rve_elasticity.hpp; conversion
// in docs/rve_elasticity.md). Cases run as worker processes (--workers) or over MPI ranks. Writes
//   elasticity.csv, elasticity_by_size.csv, fig9a_moduli.svg, fig9b_poisson.svg (+png),
//   summary.json, the sweep's table.csv, and DIR/<case>/summary.json.
//   rve_study --quick --out out/rve_study_quick       (30 and 40 um, RVEs #1-#2)
//   rve_study --paper --out out/rve_study             (30 .. 100 um, RVEs #1-#5)
#include "crackle/experiment/rve_elasticity_table.hpp"
#include "crackle/sweep/folder.hpp"
#include "crackle/sweep/sweep.hpp"

#include "support/cli.hpp"
#include "support/pictures.hpp"
#include "support/run.hpp"

#include <chrono>

using namespace crackle;
using namespace crackle::experiment;

namespace {
// interface_modulus > 0 replaces the interface's stiffness (paper 4.1: the fibre's), for the
// sensitivity in docs/rve_elasticity.md.
specimen::RveMaterials materials_of(const std::string& dir, double interface_modulus) {
    auto m = dir.empty() ? specimen::shipped_rve_materials() : specimen::rve_materials_from(dir);
    if (interface_modulus > 0.0) m.interface.effective_modulus = interface_modulus;
    return m;
}

int run_case(std::vector<std::string> args) {
    CLI::App app{"one RVE of the size study", "rve_study"};
    double size_um = 0.0, vf = 0.6, interface_modulus = 0.0;
    std::uint64_t seed = 1;
    int threads = crackle::default_threads();  // the sweep sets OMP_NUM_THREADS per case
    std::string parameters, out;
    app.add_option("--size-um", size_um)->required(), app.add_option("--seed", seed)->required();
    app.add_option("--vf", vf), app.add_option("--interface-modulus", interface_modulus);
    app.add_option("--parameters", parameters), app.add_option("--threads", threads);
    app.add_option("--out", out)->required();
    std::vector<char*> argv{const_cast<char*>("rve_study")};
    for (auto& a : args) argv.push_back(a.data());
    return examples::run_main(static_cast<int>(argv.size()), argv.data(), app, [&] {
        const auto r = rve_elasticity(rve_elasticity_spec(size_um, seed, materials_of(parameters, interface_modulus), vf), {.threads = threads});
        auto js = elasticity_summary(elasticity_row(size_um, seed, r));
        js.set("probe_steps", r.probe_steps).set("isotropy_error", r.tangent.isotropy_error()).set("complete", true);
        js.write(std::filesystem::path(out) / "summary.json");  // the sweep owns the case folder
        fmt::print("{:g} um RVE #{}: {} particles, E2 {:.2f} GPa, nu23 {:.3f}, G23 {:.2f} GPa, Ex/Ey {:.3f}; build {:.1f} s, "
                   "probe {:.1f} s\n", size_um, seed, r.counts.particles, r.elasticity.E2 * 1e-9, r.elasticity.nu23,
                   r.elasticity.G23 * 1e-9, r.elasticity.anisotropy, r.build_s, r.probe_s);
    });
}
}  // namespace

int main(int argc, char** argv) {
    if (auto args = sweep::case_invocation(argc, argv)) return run_case(*args);
    CLI::App app{"Transverse elasticity against RVE size (paper 4.1, Fig 9) as a resumable sweep", "rve_study"};
    examples::CommonOptions c{.out = "out/rve_study"};
    bool quick = false, paper = false;
    std::vector<double> sizes;
    unsigned seeds = 0, workers = 0;
    double vf = materials::fibre_volume_fraction, interface_modulus = 0.0;
    std::string parameters;
    app.add_flag("--quick", quick, "30 and 40 um, 2 RVEs each (the default)");
    app.add_flag("--paper", paper, "30, 40, 50, 63, 80 and 100 um, 5 RVEs each (Fig 9)");
    app.add_option("--sizes", sizes, "RVE sides (um), instead of the preset's")->check(examples::number_in(10.0, 200.0));
    app.add_option("--seeds", seeds, "RVEs #seed .. #seed+N-1 of each size")->check(CLI::Range(1, 100));
    app.add_option("--vf", vf, "fibre volume fraction")
        ->check(examples::number_in(0.0, specimen::max_fibre_volume_fraction, true))->capture_default_str();
    app.add_option("--parameters", parameters, "folder of matrix.json and fibre.json (a finished calibration run "
                                               "folder); default: the shipped data/parameters")->check(CLI::ExistingDirectory);
    app.add_option("--interface-modulus", interface_modulus, "interface stiffness E* (Pa); 0: the fibre's (paper 4.1)")
        ->check(examples::number_in(0.0, 1e12));
    app.add_option("--workers", workers, "cases at a time (default: one per core; under mpirun one per rank)");
    examples::add_common_options(app, c);
    app.get_option("--threads")->description("threads of each case (default: cores / workers)");
    app.get_option("--seed")->description("first RVE number");
    return examples::run_main(argc, argv, app, [&] {
        if (quick && paper) throw InvalidArgument("--quick and --paper: give one of them");
        if (sizes.empty()) sizes = paper ? std::vector<double>{30, 40, 50, 63, 80, 100} : std::vector<double>{30, 40};
        if (seeds == 0) seeds = paper ? 5 : 2;
        examples::check_seed_range(c.seed, seeds);
        const auto mat = materials_of(parameters, interface_modulus);  // refuses a bad folder before any case starts
        const auto t0 = std::chrono::steady_clock::now();
        const std::filesystem::path dir = c.out;
        auto lock = sweep::claim_folder(dir, fmt::format("rve_study vf {} matrix {} fibre {}{}", vf, mat.matrix_file, mat.fibre_file,
                                               interface_modulus > 0 ? fmt::format(" interface {}", interface_modulus) : ""),
                                        {{"--parameters", parameters.empty() ? specimen::default_parameters_dir()
                                                                             : std::filesystem::path(parameters)}});
        sweep::Sweep sw{dir};
        for (double L : sizes)
            for (std::uint64_t n = 0, k = c.seed; n < seeds; ++n, ++k) {  // k <= 2^64 - 1 (check_seed_range)
                std::vector<std::string> a{"--size-um", fmt::format("{}", L), "--seed", std::to_string(k), "--vf",
                                           fmt::format("{}", vf), "--interface-modulus",
                                           fmt::format("{}", interface_modulus), "--out", "{out}"};
                if (!parameters.empty()) a.insert(a.end(), {"--parameters", parameters});
                if (app.count("--threads")) a.insert(a.end(), {"--threads", std::to_string(c.threads)});
                sw.add(sweep::self_case(fmt::format("L{:g}_s{}", L, k), a));
            }
        sweep::Options opt;
        opt.workers = workers;
        opt.volatile_keys = {"wall_s", "build_s", "probe_s"};
        if (app.count("--threads")) opt.threads_per_case = static_cast<unsigned>(c.threads);
        if (!c.quiet) opt.on_progress = sweep::progress_printer(stdout);
        const auto rep = sweep::run(sw, opt);
        std::vector<ElasticityRow> rows;
        std::vector<std::string> problems;
        if (!rep.interrupted.empty()) problems.push_back(rep.interrupted);
        for (const auto& cr : rep.cases)
            if (cr.state == sweep::CaseState::failed) {
                const auto why = sweep::failure_reason(cr, 1);
                problems.push_back(fmt::format("case {} failed: {}{}", cr.id, cr.error, why.empty() ? "" : ": " + why.back()));
            } else {
                rows.push_back(elasticity_row_from(cr.summary, cr.id));
            }
        if (!sweep::is_lead_process()) return;
        io::JsonSummary js;
        js.set("cases", rep.cases.size()).set("finished", rows.size()).set("sizes", sizes.size()).set("seeds", seeds);
        js.set("vf", vf).set("interface_modulus_Pa", mat.interface.effective_modulus);
        js.set("matrix_parameters", mat.matrix_file).set("fibre_parameters", mat.fibre_file).set("bond_gap_ratio", mat.bond_gap_ratio);
        if (!rows.empty()) {
            write_elasticity_csv(dir / "elasticity.csv", rows);
            write_size_table(dir / "elasticity_by_size.csv", rows);
            const auto [moduli, poisson] = fig9_plots(rows);
            examples::save_plot(moduli, dir / "fig9a_moduli.svg");
            examples::save_plot(poisson, dir / "fig9b_poisson.svg");
            for (const auto& [L, g] : rows_by_size(rows)) fmt::print("{}\n", size_line(g));
        }
        js.set("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        for (std::size_t i = 0; i < problems.size(); ++i) js.set(fmt::format("problem_{}", i + 1), problems[i]);
        js.set("complete", problems.empty());
        if (!problems.empty()) js.set("failure", problems.front());
        js.write(dir / "summary.json");
        lock.remove_marker();
        fmt::print("wrote {}: {} of {} cases\n", dir.string(), rows.size(), rep.cases.size());
        if (!problems.empty()) throw examples::RunFailed(fmt::format("{} problem(s), first: {}", problems.size(), problems.front()));
    });
}
