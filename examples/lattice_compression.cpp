// Uniaxial compression of a bonded hexagonal lattice between two rigid frictionless platens
// (paper 3.1, Fig 5a), measuring E and nu from the interior strain and comparing them with
// the lattice's closed form. The one specimen whose elastic constants are known exactly, so
// this is the check of the whole chain: bond law, damping, walls, strain fit, regression.
//
//   lattice_compression --nx 40 --ny 40 --out out/lattice_compression
#include "crackle/crackle.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/plot.hpp"
#include "crackle/io/png.hpp"
#include "crackle/io/vtk.hpp"
#include "crackle/protocol/uniaxial_compression.hpp"

#include "cli_checks.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

using namespace crackle;

// Bonds only: no contact law, so no neighbour search; the platens are walls.
using LatticeModel = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>,
                           integrate::Leapfrog<damping::Local>>;

int main(int argc, char** argv) {
    CLI::App app{"Uniaxial compression of a bonded hexagonal lattice; E and nu against the closed form"};
    // 2:1 tall, like a rock-mechanics specimen: the platen corners then barely touch nu (see below).
    int nx = 40, ny = 80, threads = 1;
    double radius = 0.25e-6, kn = 4.0e9, ks = 0.8e9, density = 2500.0, velocity = 5e-3, strain = 1e-3;
    double dt_fraction = 0.5, margin = 0.2;
    std::string out = "out/lattice_compression";
    app.add_option("--nx", nx, "discs per row")->check(CLI::Range(4, 100000))->capture_default_str();
    app.add_option("--ny", ny, "rows")->check(CLI::Range(4, 100000))->capture_default_str();
    app.add_option("--radius", radius, "disc radius (m)")->check(examples::positive())->capture_default_str();
    app.add_option("--kn", kn, "bond normal stiffness k̄n·A (N/m)")->check(examples::positive())->capture_default_str();
    app.add_option("--ks", ks, "bond shear stiffness k̄s·A (N/m)")->check(examples::positive())->capture_default_str();
    app.add_option("--density", density, "disc density (kg/m^3)")->check(examples::positive())->capture_default_str();
    app.add_option("--velocity", velocity, "speed of each platen (m/s); the paper uses 5e-3")
        ->check(examples::positive())->capture_default_str();
    app.add_option("--strain", strain, "target platen strain")->check(examples::number_in(0.0, 0.5, true))->capture_default_str();
    app.add_option("--dt-fraction", dt_fraction, "time step as a fraction of the critical step")
        ->check(examples::number_in(1e-6, 1.0))->capture_default_str();
    app.add_option("--margin", margin, "interior margin for the strain fit (fraction of the size per side)")
        ->check(examples::number_in(0.0, 0.45))->capture_default_str();
    app.add_option("--threads", threads, "threads for the step loops")->check(CLI::Range(1, 1024))->capture_default_str();
    app.add_option("--out", out, "output directory")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        namespace fs = std::filesystem;
        const fs::path dir(out);
        fs::create_directories(dir);

        const auto lat = specimen::make_hex_lattice({nx, ny, radius, density, 0});
        law::BondMaterial bond;
        bond.normal_stiffness = kn;  // k̄n A, N/m
        bond.stiffness_ratio = kn / ks;
        LatticeModel model{law::ParallelBond(bond)};
        for (const auto& x : lat.positions) model.add_particle({x, radius, density});
        for (const auto& [i, j] : lat.neighbours) model.bond<law::ParallelBond>(i, j);
        model.set_threads(threads);

        protocol::UniaxialCompressionOptions opt;
        opt.axis = 1;
        opt.wall_velocity = velocity;
        opt.target_strain = strain;
        opt.interior_margin = margin;
        // Stress over the lattice's own width (nx discs of 2r per row), not the ragged
        // edge-to-edge extent (2 nx + 1) r: see "finite size" below.
        opt.cross_section = lat.width() * Ball<2>::thickness;
        opt.csv = dir / "stress_strain.csv";
        opt.label = "lattice_compression";
        protocol::UniaxialCompression test(model, opt);
        model.use_critical_fraction(dt_fraction);  // after the platens exist: they add stiffness
        const auto r = test.run();

        const auto ref = specimen::hex_lattice_elasticity(kn, ks);
        const double e_err = r.youngs_modulus / ref.youngs_modulus - 1.0;
        const double nu_err = r.poisson_ratio / ref.poisson_ratio - 1.0;
        fmt::print("lattice {} x {} discs, r = {:.4g} m: {} particles, {} bonds, {} interior\n", nx, ny, radius,
                   r.particles, r.bonds, r.interior_particles);
        fmt::print("dt = {:.4g} s ({} x critical {:.4g} s), {} steps, {:.3g} s simulated, {:.2f} s wall\n", r.dt,
                   dt_fraction, r.critical_dt, r.steps, r.simulated_time, r.wall_seconds);
        fmt::print("elastic window: axial strain {:.3e} .. {:.3e} ({} records, basis {})\n", r.window_strain_lo,
                   r.window_strain_hi, r.window_records, protocol::to_string(r.window_basis));
        fmt::print("{:>10} {:>14} {:>14} {:>10}\n", "", "measured", "closed form", "error");
        fmt::print("{:>10} {:>14.6g} {:>14.6g} {:>+9.3f}%\n", "E (Pa)", r.youngs_modulus, ref.youngs_modulus, 100 * e_err);
        fmt::print("{:>10} {:>14.6g} {:>14.6g} {:>+9.3f}%\n", "nu", r.poisson_ratio, ref.poisson_ratio, 100 * nu_err);
        fmt::print("max KE/SE in the window {:.3g} (threshold {:.3g}): {}\n", r.max_energy_ratio,
                   r.quasi_static_threshold, r.quasi_static ? "quasi-static" : "LOADED TOO FAST");
        // Finite size (quasi-static runs, margin 0.2):  nx x ny   20x20  40x40  80x80  20x40  40x80
        //                                     E error %   -2.7   -1.4   -0.8   -2.9   -1.5
        //                                    nu error %   -3.4   -1.5   -0.6   -0.5   -0.1
        // E: a row cut of nx discs is crossed by 2 nx - 1 bonds where the infinite lattice of the
        // closed form has 2 per 2r, so the load-carrying width is (2 nx - 1) r and E over 2 r nx
        // reads 1/(2 nx) low; that is all but 0.15-0.4 % of the E error. nu: under the affine field
        // the zigzag free edges are not traction-free (edge discs have 3 bonds on even rows, 5 on
        // odd), so they relax non-affinely; where they meet the platens the corners rotate and
        // the lateral strain is disturbed about a width into the specimen: hence 2:1 by default.
        const double e_eff = r.youngs_modulus * (2.0 * nx) / (2.0 * nx - 1.0);
        fmt::print("finite size: over the load-carrying width (2 nx - 1) r, E = {:.6g} Pa ({:+.3f}%);\n"
                   "  the width accounts for {:.3f}% of the E error (see the source for nu)\n",
                   e_eff, 100 * (e_eff / ref.youngs_modulus - 1.0), -100.0 / (2.0 * nx));

        io::JsonSummary s;
        protocol::add_to_summary(s, r);
        s.set("E_analytic_Pa", ref.youngs_modulus)
            .set("nu_analytic", ref.poisson_ratio)
            .set("E_error", e_err)
            .set("nu_error", nu_err)
            .set("E_effective_width_Pa", e_eff)
            .set("E_effective_width_error", e_eff / ref.youngs_modulus - 1.0)
            .set("nx", nx)
            .set("ny", ny)
            .set("radius_m", radius)
            .set("kn_N_m", kn)
            .set("ks_N_m", ks)
            .set("density_kg_m3", density)
            .set("dt_fraction", dt_fraction)
            .set("interior_margin", margin)
            .set("threads", threads);
        s.write(dir / "summary.json");

        std::vector<double> ea, sg, line_x, line_y, win_x, win_y;
        for (const auto& rec : r.records) ea.push_back(rec.axial_strain), sg.push_back(rec.stress * 1e-6);
        for (const double x : {0.0, r.final_axial_strain})
            line_x.push_back(x), line_y.push_back(ref.youngs_modulus * x * 1e-6);
        for (const double x : {r.window_strain_lo, r.window_strain_hi})
            win_x.push_back(x), win_y.push_back((r.stress_fit.slope * x + r.stress_fit.intercept) * 1e-6);
        io::LinePlot plot;
        plot.title(fmt::format("Hex lattice {}x{} in uniaxial compression", nx, ny))
            .xlabel("interior axial strain (compression +)")
            .ylabel("platen stress (MPa)")
            .add_series(fmt::format("fit over the elastic window: E = {:.4g} GPa", r.youngs_modulus * 1e-9), win_x,
                        win_y, {.colour = "#f4a582", .line_width = 7.0})
            .add_series("DEM (platen stress)", ea, sg, {.colour = "#0072b2", .line_width = 1.8})
            .add_series(fmt::format("closed form E = {:.4g} GPa", ref.youngs_modulus * 1e-9), line_x, line_y,
                        {.colour = "#000000", .line_width = 1.2, .dash = "6 4"});
        plot.write(dir / "stress_strain.svg");
        const bool png = io::svg_to_png(dir / "stress_strain.svg", dir / "stress_strain.png");

        io::ParticleSnapshot<2> snap;
        const auto& p = model.particles();
        snap.position = p.position;
        snap.velocity = p.velocity;
        snap.force = p.force;
        snap.radius = p.radius;
        snap.phase = p.phase;
        snap.spin = p.spin;
        snap.time = model.time();
        snap.step = static_cast<long>(model.step_count());
        io::write_vtp(dir / "final.vtp", snap);
        fmt::print("wrote {}/{{summary.json, stress_strain.csv, stress_strain.svg{}, final.vtp}}\n", dir.string(),
                   png ? ", stress_strain.png" : "");
        return 0;
    } catch (const std::exception& e) {
        fmt::print(stderr, "lattice_compression: error: {}\n", e.what());
        return 1;
    }
}
