// Automated calibration of the bonded-disc micro-parameters (paper 3.2-3.3, Figs 6-7, Table 3):
// sigma_0 installed on the packing before bonding, alpha for the plane-strain Poisson's ratio
// (root finder) and kn for E, both on the small-strain tangent (homogeneous strain probes), G
// predicted by the probe's C66 and by direct shear, and for the matrix the bond strength for
// Y_mc = 120 MPa (platen tests). The logic lives in
// protocol/calibration.hpp; this program packs, calls it and writes the outputs.
//
//   calibrate --material matrix --out out/calibrate_matrix          (63 um sample)
//   calibrate --material fibre --size-um 40 --samples 3 --out out/calibrate_fibre  (mean of seeds 1-3)
//   calibrate --material fibre --size-um 40 --seed 2 --check-parameters P.json      (probe only)
#include "crackle/materials/paper.hpp"
#include "crackle/protocol/calibration.hpp"
#include "crackle/protocol/calibration_report.hpp"
#include "crackle/specimen/parameters_io.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include "support/cli.hpp"
#include "support/run.hpp"

#include <chrono>
#include <cmath>

using namespace crackle;
using examples::number_in, examples::positive;

int main(int argc, char** argv) {
    CLI::App app{"Calibrate particle and bond parameters to the paper's plane-strain targets (Table 3)", "calibrate"};
    examples::CommonOptions c{.out = "out/calibrate"};
    std::string material = "matrix";
    double size_um = 63.0, target_E = NAN, target_nu = NAN, target_strength = NAN, tolerance = 0.005;
    int samples = 1, concurrent_tests = 0;
    std::vector<double> bracket{2.0, 4.0};
    double elastic_rate = 0.0, strength_rate = 0.0, strength_ratio = protocol::CalibrationOptions{}.expected_strength_ratio, dt_factor = 2.0, sigma0 = 1e6, gap_ratio = protocol::CalibrationOptions{}.bond_gap_ratio, probe_strain = 1e-5, probe_relax = 1e-6;
    bool consistent = false, no_strength = false, no_comparison = false, creation_order = false;
    std::string check_file;
    app.add_option("--material", material, "matrix or fibre")->check(CLI::IsMember({"matrix", "fibre"}))->capture_default_str();
    app.add_option("--size-um", size_um, "side of the square sample (um); the paper's is 63")->check(number_in(4.0, 500.0))->capture_default_str();
    // Moduli and strengths of solids, 1 MPa to 10 TPa: past them the step and the step count
    // overflow before anything can be said about the target.
    app.add_option("--target-E", target_E, "target plane-strain E (Pa), in [1e6, 1e13]; default the paper's (Eqs 22-23)")
        ->check(number_in(1e6, 1e13));
    app.add_option("--target-nu", target_nu, "target plane-strain nu; default the paper's")->check(number_in(0.001, 0.99));
    app.add_option("--target-strength", target_strength, "target compressive strength (Pa), matrix, in [1e3, 1e11]; default 120e6")
        ->check(number_in(1e3, 1e11));
    app.add_flag("--consistent-targets", consistent, "use E' = E/(1-nu^2), nu' = nu/(1-nu) of Table 1 instead (README 2)");
    app.add_flag("--no-strength", no_strength, "skip the strength calibration");
    app.add_flag("--no-comparison", no_comparison, "skip the direct shear and platen tests of the calibrated parameters "
                                                   "(compared only; most of a large sample's time): G is the probe's C66");
    auto* samples_opt = app.add_option("--samples", samples, "calibrate E and nu on the mean over this many seeds "
                                                            "(--seed, --seed + 1, ...) of the sample size")
                            ->check(CLI::Range(1, 16))->capture_default_str();
    app.add_option("--alpha-bracket", bracket, "first bracket of alpha = kn/ks (lo hi); widened outward until nu "
                                               "changes sign")->expected(2)->capture_default_str();
    app.add_option("--tolerance", tolerance, "relative tolerance on E and nu")->check(number_in(1e-5, 0.2))->capture_default_str();
    app.add_option("--elastic-rate", elastic_rate, "strain rate of the elastic tests (1/s); 0: 3e-5 strain per wave transit")->check(number_in(0.0))->capture_default_str();
    app.add_option("--strength-rate", strength_rate, "strain rate of the strength tests (1/s); 0: 3e-4 strain per wave transit")->check(number_in(0.0))->capture_default_str();
    app.add_option("--expected-strength-ratio", strength_ratio, "Y_mc / bond strength expected of the first strength "
                                                               "run; 0: as measured at --gap-ratio (63 um matrix: "
                                                               "1.23 at 0.01, 1.60 at 0.05, linear between); a run "
                                                               "within 2 % of the target ends the stage")
        ->check(number_in(0.0, 100.0))->capture_default_str();
    app.add_option("--dt-factor", dt_factor, "dt / critical step; > 1 uses density scaling (default 2: bench/time_step_error)")->check(number_in(0.01, 100.0))->capture_default_str();
    auto* gap_opt = app.add_option("--gap-ratio", gap_ratio, "bond pairs with gap < this x the smaller radius; recorded in "
                                   "parameters.json, and RVEs built from it are bonded alike (the shipped data/parameters: "
                                   "0.05, scripts/calibrate-all.sh). With --check-parameters: the file's "
                                   "/bond_gap_ratio where it has one")->check(number_in(0.0, 1.0))->capture_default_str();
    app.add_option("--sigma0", sigma0, "isotropic stress (Pa) installed on the packing's walls before bonding, at most "
                                       "1e8 (a stress the bonds could not hold); 0: as packed")
        ->check(number_in(0.0, examples::max_installed_stress))->capture_default_str();
    app.add_option("--probe-strain", probe_strain, "amplitude of the homogeneous strain probes that measure E and nu")->check(number_in(1e-7, 1e-2))->capture_default_str();
    app.add_option("--probe-relax", probe_relax, "unbalanced-force ratio each probe's interior is relaxed to")
        ->check(number_in(1e-12, 1e-3))->capture_default_str();
    app.add_option("--check-parameters", check_file, "calibrate nothing: probe E and nu of these parameters.json on the "
                                                     "sample of --size-um and --seed (convergence over seeds)")
        ->check(CLI::ExistingFile)
        ->excludes(samples_opt);
    app.add_flag("--creation-order", creation_order, "keep the packing's particles in the order they were placed "
                                                     "(reproduces calibrations made before the space-filling-curve "
                                                     "order; slower steps, the same physics)");
    app.add_option("--concurrent-tests", concurrent_tests, "independent tests (probes, comparison tests, strength "
                                                           "points) run side by side, sharing --threads; 0: one per "
                                                           "thread. The results do not depend on it")
        ->check(CLI::Range(0, 1024))->capture_default_str();
    examples::add_common_options(app, c);
    return examples::run_main(argc, argv, app, [&] {
        const auto t0 = std::chrono::steady_clock::now();
        const bool matrix = material == "matrix";
        protocol::CalibrationOptions o;
        o.targets = matrix ? protocol::matrix_targets() : protocol::fibre_targets();
        if (consistent) {  // README section 2: the plane-strain map E/(1-nu^2), nu/(1-nu) of Table 1
            const double E = matrix ? 3.35e9 : 74e9, nu = matrix ? 0.35 : 0.2;
            o.targets.youngs_modulus = E / (1.0 - nu * nu);
            o.targets.poisson_ratio = nu / (1.0 - nu);
        }
        if (!std::isnan(target_E)) o.targets.youngs_modulus = target_E;
        if (!std::isnan(target_nu)) o.targets.poisson_ratio = target_nu;
        o.targets.paper_targets = !consistent && std::isnan(target_E) && std::isnan(target_nu);
        if (!std::isnan(target_strength)) o.targets.strength = target_strength;
        if (!matrix || no_strength) o.targets.strength = NAN;  // fibre strength is not calibrated (paper 3.3)
        if (!check_file.empty()) {  // probe the parameters on the network they were calibrated on
            // A file from before the key leaves the flag in charge (its run's summary says the gap).
            if (const auto file_gap = specimen::read_bond_gap_ratio(check_file)) {
                if (gap_opt->count() > 0 && gap_ratio != *file_gap)
                    throw InvalidArgument(fmt::format("--gap-ratio {} differs from the {} that --check-parameters {} "
                                                      "was calibrated at (/bond_gap_ratio)", gap_ratio, *file_gap, check_file));
                gap_ratio = *file_gap;
            }
        }
        o.tolerance = tolerance;
        o.alpha_lo = bracket[0], o.alpha_hi = bracket[1];
        o.comparison_tests = !no_comparison;
        o.elastic.strain_rate = o.shear.strain_rate = elastic_rate;
        o.strength.strain_rate = strength_rate;
        o.expected_strength_ratio = strength_ratio;
        o.elastic.dt_factor = o.shear.dt_factor = o.strength.dt_factor = dt_factor;
        o.threads = c.threads;
        o.concurrent_tests = concurrent_tests > 0 ? concurrent_tests : c.threads;
        o.installed_stress = sigma0;
        o.bond_gap_ratio = gap_ratio;
        o.spatial_order = !creation_order;
        o.probe.strain = probe_strain;
        o.probe.relax_ratio = probe_relax;
        o.probe_dt_factor = dt_factor;
        if (!c.quiet) o.log = [](std::string_view line) { fmt::print(stderr, "[calibrate] {}\n", line); };
        io::RunFolder run(c.out, app.get_name(), {{"--check-parameters", check_file}});  // stale runs/*.csv and parameters.json move aside with it
        o.run_dir = run.file("runs");
        const double density = matrix ? materials::matrix_density : materials::fibre_density;  // one value each (materials/paper.hpp)

        specimen::PackingSpec spec;
        spec.width = size_um * 1e-6;
        spec.seed = c.seed;
        spec.contact_modulus = o.targets.youngs_modulus;
        spec.density = density;
        spec.threads = c.threads;
        std::vector<specimen::Packing> packings;
        for (int k = 0; k < samples; ++k) {
            spec.seed = c.seed + static_cast<std::uint64_t>(k);
            packings.push_back(specimen::pack_radius_expansion(spec));
            fmt::print("packed {} discs in {:.0f} um x {:.0f} um (seed {})\n", packings.back().size(), size_um, size_um,
                       spec.seed);
        }
        const auto& packing = packings.front();
        if (!check_file.empty()) {
            const auto m = specimen::read_parameters_json(check_file, matrix ? specimen::BondedMaterial{} : specimen::fibre_material());
            const auto sample = protocol::calibration_sample(packing, density, o);  // the calibration's own sample
            const auto p = protocol::elastic_probe(sample, m, o.probe, o.probe_dt_factor, o.concurrent_tests);
            fmt::print("{} on seed {}: E {:.5g} GPa ({:+.2f} %), nu {:.5f} ({:+.2f} %), C11 {:.4g} C22 {:.4g} C12 {:.4g} C66 {:.4g} "
                       "GPa; {:.1f} s\n", check_file, c.seed, p.E * 1e-9, 100 * (p.E / o.targets.youngs_modulus - 1), p.nu,
                       100 * (p.nu / o.targets.poisson_ratio - 1), p.tangent.C11 * 1e-9, p.tangent.C22 * 1e-9,
                       p.tangent.C12 * 1e-9, p.tangent.C66 * 1e-9, p.wall_seconds);
            auto js = protocol::probe_summary(p, sample);
            js.set("parameters", check_file).set("seed", c.seed).set("size_um", size_um).set("gap_ratio", gap_ratio);
            js.set("alpha", m.contact_stiffness_ratio).set("kn", m.contact_modulus);  // which parameters, as numbers
            run.finish(std::move(js));
            return;
        }

        protocol::CalibrationResult r;
        try {
            r = protocol::calibrate(packings, density, o);
        } catch (const protocol::CalibrationError& e) {  // a target missed: keep the evidence, exit 2
            protocol::write_evaluations(e.result(), run.file("evaluations.csv"));
            run.fail(e.what(), io::JsonSummary{});
            throw examples::RunFailed(e.what());
        }
        r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        protocol::write_table3(r, run.dir(), material);
        protocol::write_parameters(r, run.file("parameters.json"));
        protocol::write_evaluations(r, run.file("evaluations.csv"));
        protocol::write_calibration_plots(r, run.dir());
        fmt::print("{}", io::read_text_file(run.file("table3.md")));
        if (!matrix) fmt::print("fibre: strength is not calibrated (the paper calibrates the matrix strength only)\n");
        for (std::size_t k = 0; k < r.per_sample.size() && samples > 1; ++k)
            fmt::print("seed {}: E {:.5g} GPa, nu {:.5f}\n", c.seed + k, r.per_sample[k].E * 1e-9, r.per_sample[k].nu);
        fmt::print("{} tests, all quasi-static: {}; wall time {:.1f} s\n", r.evaluations.size() + 1,
                   r.all_quasi_static ? "yes" : "NO", r.wall_seconds);

        // The protocol's summary, with the verdict: a calibration that missed a target fails.
        auto summary = protocol::summary_json(r).set("seed", c.seed).set("size_um", size_um).set("gap_ratio", gap_ratio);
        examples::conclude(run, examples::set_thread_summary(summary, c.threads), protocol::calibration_problems(r, o));
        fmt::print("G: direct shear {:.4g} GPa, probe C66 {:.4g} GPa, E/(2(1+nu)) {:.4g} GPa; platen E {:.4g} GPa, nu {:.4f}; "
                   "wall stress {:.3g} -> {:.3g} MPa before bonding\n", r.G * 1e-9, r.G_probe * 1e-9, r.G_isotropic * 1e-9,
                   r.platen.youngs_modulus * 1e-9, r.platen.poisson_ratio, r.installed.before * 1e-6, r.installed.after * 1e-6);
        if (!std::isnan(o.targets.strength))
            fmt::print("Y_mc = {:.4g} MPa at bond strength {:.4g} MPa; cohesion c (Eq 25, phi = 23 deg) = {:.4g} MPa\n",
                       r.strength * 1e-6, r.material.tensile_strength * 1e-6, r.cohesion * 1e-6);
    });
}
