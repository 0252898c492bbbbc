// Automated calibration of the bonded-disc micro-parameters (paper 3.2-3.3, Figs 6-7, Table 3):
// alpha for the plane-strain Poisson's ratio (root finder), kn for E (one rescale), G predicted
// by direct shear, and for the matrix the bond strength for Y_mc = 120 MPa. The logic lives in
// protocol/calibration.hpp; this program packs, calls it and writes the outputs.
//
//   calibrate --material matrix --out out/calibrate_matrix          (63 um sample)
//   calibrate --material fibre --size-um 20 --out out/calibrate_fibre
#include "crackle/protocol/calibration.hpp"
#include "crackle/protocol/calibration_report.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <string>

using namespace crackle;

int main(int argc, char** argv) {
    CLI::App app{"Calibrate particle and bond parameters to the paper's plane-strain targets (Table 3)"};
    std::string material = "matrix", out = "out/calibrate";
    double size_um = 63.0, target_E = 0.0, target_nu = 0.0, target_strength = 0.0, tolerance = 0.005;
    double elastic_rate = 0.0, strength_rate = 0.0, dt_factor = 2.0;
    std::uint64_t seed = 1;
    int threads = 1;
    bool consistent = false, no_strength = false;
    app.add_option("--material", material, "matrix or fibre")->check(CLI::IsMember({"matrix", "fibre"}))->capture_default_str();
    app.add_option("--size-um", size_um, "side of the square sample (um); the paper's is 63")->check(CLI::Range(4.0, 500.0))->capture_default_str();
    app.add_option("--target-E", target_E, "target plane-strain E (Pa); default the paper's (Eqs 22-23)")->check(CLI::PositiveNumber);
    app.add_option("--target-nu", target_nu, "target plane-strain nu; default the paper's")->check(CLI::Range(0.001, 0.99));
    app.add_option("--target-strength", target_strength, "target compressive strength (Pa), matrix; default 120e6")->check(CLI::PositiveNumber);
    app.add_flag("--consistent-targets", consistent, "use E' = E/(1-nu^2), nu' = nu/(1-nu) of Table 1 instead (README 2)");
    app.add_flag("--no-strength", no_strength, "skip the strength calibration");
    app.add_option("--tolerance", tolerance, "relative tolerance on E and nu")->check(CLI::Range(1e-5, 0.2))->capture_default_str();
    app.add_option("--elastic-rate", elastic_rate, "strain rate of the elastic tests (1/s); default 3e-5 strain per wave transit")->check(CLI::NonNegativeNumber)->capture_default_str();
    app.add_option("--strength-rate", strength_rate, "strain rate of the strength tests (1/s); default 3e-4 strain per wave transit")->check(CLI::NonNegativeNumber)->capture_default_str();
    app.add_option("--dt-factor", dt_factor, "dt / critical step; > 1 uses density scaling (default 2: bench/time_step_error)")->check(CLI::Range(0.01, 100.0))->capture_default_str();
    app.add_option("--seed", seed, "packing seed")->capture_default_str();
    app.add_option("--threads", threads, "threads")->check(CLI::Range(1, 1024))->capture_default_str();
    app.add_option("--out", out, "output directory")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        const auto t0 = std::chrono::steady_clock::now();
        const std::filesystem::path dir(out);
        std::filesystem::create_directories(dir);
        const bool matrix = material == "matrix";
        protocol::CalibrationOptions o;
        o.targets = matrix ? protocol::matrix_targets() : protocol::fibre_targets();
        if (consistent) {  // README section 2: the plane-strain map E/(1-nu^2), nu/(1-nu) of Table 1
            const double E = matrix ? 3.35e9 : 74e9, nu = matrix ? 0.35 : 0.2;
            o.targets.youngs_modulus = E / (1.0 - nu * nu);
            o.targets.poisson_ratio = nu / (1.0 - nu);
        }
        if (target_E > 0.0) o.targets.youngs_modulus = target_E;
        if (target_nu > 0.0) o.targets.poisson_ratio = target_nu;
        o.targets.paper_targets = !consistent && !(target_E > 0.0) && !(target_nu > 0.0);
        if (target_strength > 0.0) o.targets.strength = target_strength;
        if (!matrix || no_strength) o.targets.strength = NAN;  // fibre strength is not calibrated (paper 3.3)
        o.tolerance = tolerance;
        o.elastic.strain_rate = o.shear.strain_rate = elastic_rate;
        o.strength.strain_rate = strength_rate;
        o.elastic.dt_factor = o.shear.dt_factor = o.strength.dt_factor = dt_factor;
        o.threads = threads;
        o.run_dir = dir / "runs";
        const double density = matrix ? 1200.0 : 2550.0;  // epoxy, E-glass (kg/m^3)

        specimen::PackingSpec spec;
        spec.width = size_um * 1e-6;
        spec.seed = seed;
        spec.contact_modulus = o.targets.youngs_modulus;
        spec.density = density;
        spec.threads = threads;
        const auto packing = specimen::pack_radius_expansion(spec);
        fmt::print("packed {} discs in {:.0f} um x {:.0f} um (seed {})\n", packing.size(), size_um, size_um, seed);

        auto r = protocol::calibrate(packing, density, o);
        r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        protocol::write_table3(r, dir, material);
        protocol::write_parameters(r, density, dir / "parameters.json");
        protocol::write_summary(r, dir / "summary.json");
        protocol::write_evaluations(r, dir / "evaluations.csv");
        protocol::write_calibration_plots(r, dir);
        fmt::print("{}", io::read_text_file(dir / "table3.md"));
        if (!matrix) fmt::print("fibre: strength is not calibrated (the paper calibrates the matrix strength only)\n");
        else if (r.strength_calibrated)
            fmt::print("Y_mc = {:.4g} MPa at bond strength {:.4g} MPa; cohesion c (Eq 25, phi = 23 deg) = {:.4g} MPa\n",
                       r.strength * 1e-6, r.micro.bond_strength * 1e-6, r.cohesion * 1e-6);
        fmt::print("{} tests, all quasi-static: {}; wall time {:.1f} s\n", r.evaluations.size() + 1,
                   r.all_quasi_static ? "yes" : "NO", r.wall_seconds);
        return 0;
    } catch (const std::exception& e) {
        fmt::print(stderr, "calibrate: {}\n", e.what());
        return 1;
    }
}
