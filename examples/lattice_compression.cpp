// Uniaxial compression of a bonded hexagonal lattice between two rigid frictionless platens
// (paper 3.1, Fig 5a), measuring E and nu from the interior strain and comparing them with
// the lattice's closed form: the check of the whole chain (bond law, damping, walls, strain
// fit). Exits 2 when the run measures no E or nu, or was loaded too fast to be quasi-static.
//
//   lattice_compression --nx 40 --ny 40 --out out/lattice_compression
//
// Finite size (quasi-static runs, margin 0.2):  nx x ny   20x20  40x40  80x80  20x40  40x80
//                                     E error %   -2.7   -1.4   -0.8   -2.9   -1.5
//                                    nu error %   -3.4   -1.5   -0.6   -0.5   -0.1
// E: a row cut is crossed by 2 nx - 1 bonds, not 2 nx, so E over the width 2 r nx reads 1/(2 nx)
// low (all but 0.15-0.4 % of its error). nu: the zigzag free edges relax non-affinely and the
// platen corners disturb the lateral strain a width deep: hence 2:1 tall by default.
#include "crackle/crackle.hpp"
#include "crackle/damage.hpp"
#include "crackle/io/vtk.hpp"
#include "crackle/protocol/uniaxial_compression.hpp"

#include "support/cli.hpp"
#include "support/pictures.hpp"
#include "support/run.hpp"

using namespace crackle;
using examples::number_in, examples::positive;

// Bonds only: no contact law, so no neighbour search; the platens are walls.
using LatticeModel = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>,
                           integrate::Leapfrog<damping::Local>>;

int main(int argc, char** argv) {
    CLI::App app{"Uniaxial compression of a bonded hexagonal lattice; E and nu against the closed form",
                 "lattice_compression"};
    examples::CommonOptions c{.out = "out/lattice_compression"};
    int nx = 40, ny = 80;
    double radius = 0.25e-6, kn = 4.0e9, ks = 0.8e9, density = 2500.0, velocity = 5e-3, strain = 1e-3;
    double dt_fraction = 0.5, margin = 0.2;
    app.add_option("--nx", nx, "discs per row")->check(CLI::Range(4, 2000))->capture_default_str();
    app.add_option("--ny", ny, "rows")->check(CLI::Range(4, 2000))->capture_default_str();
    // Ranges of real grains and solids: beyond them the critical step leaves double's range and
    // the step estimate blames --velocity for what the option itself did.
    app.add_option("--radius", radius, "disc radius (m), in [1e-9, 1]")->check(number_in(1e-9, 1.0))->capture_default_str();
    app.add_option("--kn", kn, "bond normal stiffness k̄n·A (N/m), in [1e-3, 1e15]")->check(number_in(1e-3, 1e15))->capture_default_str();
    app.add_option("--ks", ks, "bond shear stiffness k̄s·A (N/m), in [1e-3, 1e15]")->check(number_in(1e-3, 1e15))->capture_default_str();
    app.add_option("--density", density, "disc density (kg/m^3), in [1, 1e5]")->check(number_in(1.0, 1e5))->capture_default_str();
    app.add_option("--velocity", velocity, "speed of each platen (m/s); the paper uses 5e-3")
        ->check(positive())->capture_default_str();
    app.add_option("--strain", strain, "target platen strain")->check(number_in(0.0, 0.5, true))->capture_default_str();
    app.add_option("--dt-fraction", dt_fraction, "time step as a fraction of the critical step")
        ->check(number_in(1e-6, 1.0))->capture_default_str();
    app.add_option("--margin", margin, "interior margin for the strain fit (fraction of the size per side)")
        ->check(number_in(0.0, 0.45))->capture_default_str();
    examples::add_common_options(app, c, false);
    examples::CheckpointCli ck;
    examples::add_checkpoint_options(app, ck);
    return examples::run_main(argc, argv, app, [&] {
        const auto lat = specimen::make_hex_lattice({nx, ny, radius, density, 0});
        law::BondMaterial bond;
        bond.normal_stiffness = kn;  // k̄n A, N/m
        bond.stiffness_ratio = kn / ks;
        LatticeModel model{law::ParallelBond(bond)};
        for (const auto& x : lat.positions) model.add_particle({x, radius, density});
        for (const auto& [i, j] : lat.neighbours) model.bond<law::ParallelBond>(i, j);
        model.set_threads(c.threads);

        // Load: refused up front unless the target is a measurable number of steps away.
        protocol::UniaxialCompressionOptions opt;
        opt.axis = 1;
        opt.wall_velocity = velocity;
        opt.target_strain = strain;
        opt.interior_margin = margin;
        opt.cross_section = lat.width() * Ball<2>::thickness;  // the lattice's own width: see the top
        opt.csv = std::filesystem::path(c.out) / "stress_strain.csv";
        opt.label = app.get_name();
        opt.progress = !c.quiet;
        opt.warn = false;  // problems end the run below instead
        protocol::UniaxialCompression test(model, opt);
        model.use_critical_fraction(dt_fraction);  // after the platens exist: they add stiffness
        examples::checked_step_estimate(strain * test.initial_gap() / (2.0 * velocity * model.dt()), 100.0,
                                        fmt::format("--velocity {:g} with --strain {:g} (dt {:.3g} s from --radius {:g}, "
                                                    "--density {:g}, --kn {:g})", velocity, strain, model.dt(), radius,
                                                    density, kn),
                                        "change --velocity or --strain");
        auto run = examples::open_run_folder(c.out, app.get_name(), ck);  // before the CSV streams into it
        test.set_checkpoint(examples::checkpoint_options(ck, run));
        const auto r = test.run();

        // Measure against the closed form.
        const auto ref = specimen::hex_lattice_elasticity(kn, ks);
        const double e_err = r.youngs_modulus / ref.youngs_modulus - 1.0;
        const double nu_err = r.poisson_ratio / ref.poisson_ratio - 1.0;
        const double e_eff = r.youngs_modulus * (2.0 * nx) / (2.0 * nx - 1.0);  // over (2 nx - 1) r
        fmt::print("lattice {} x {}: {} particles, {} bonds, {} interior; dt {:.4g} s, {} steps, {:.2f} s wall\n", nx, ny,
                   r.particles, r.bonds, r.interior_particles, r.dt, r.steps, r.wall_seconds);
        if (r.resumed_from_step >= 0) fmt::print("resumed from the checkpoint at step {}\n", r.resumed_from_step);
        fmt::print("{:>10} {:>14} {:>14} {:>10}\n{:>10} {:>14.6g} {:>14.6g} {:>+9.3f}%\n{:>10} {:>14.6g} {:>14.6g} {:>+9.3f}%\n",
                   "", "measured", "closed form", "error", "E (Pa)", r.youngs_modulus, ref.youngs_modulus, 100 * e_err,
                   "nu", r.poisson_ratio, ref.poisson_ratio, 100 * nu_err);
        fmt::print("E over the load-carrying width {:+.3f}% off; KE/SE <= {:.3g}\n", 100 * (e_eff / ref.youngs_modulus - 1), r.max_energy_ratio);

        // Write.
        io::JsonSummary s;
        protocol::add_to_summary(s, r);
        s.set("E_analytic_Pa", ref.youngs_modulus).set("nu_analytic", ref.poisson_ratio).set("E_error", e_err);
        s.set("nu_error", nu_err).set("E_effective_width_Pa", e_eff).set("nx", nx).set("ny", ny).set("radius_m", radius);
        s.set("kn_N_m", kn).set("ks_N_m", ks).set("density_kg_m3", density).set("dt_fraction", dt_fraction);
        s.set("interior_margin", margin);
        examples::set_thread_summary(s, c.threads);
        std::vector<double> ea, sg, line_x{0.0, r.final_axial_strain}, line_y;
        std::vector<double> win_x{r.window_strain_lo, r.window_strain_hi}, win_y;
        for (const auto& rec : r.records) ea.push_back(rec.axial_strain), sg.push_back(rec.stress * 1e-6);
        for (const double x : line_x) line_y.push_back(ref.youngs_modulus * x * 1e-6);
        for (const double x : win_x) win_y.push_back((r.stress_fit.slope * x + r.stress_fit.intercept) * 1e-6);
        io::LinePlot plot;
        plot.title(fmt::format("Hex lattice {}x{} in uniaxial compression", nx, ny))
            .xlabel("interior axial strain (compression +)").ylabel("platen stress (MPa)")
            .add_series(fmt::format("fit over the elastic window: E = {:.4g} GPa", r.youngs_modulus * 1e-9), win_x,
                        win_y, {.colour = "#f4a582", .line_width = 7.0})
            .add_series("DEM (platen stress)", ea, sg, {.colour = "#0072b2", .line_width = 1.8})
            .add_series(fmt::format("closed form E = {:.4g} GPa", ref.youngs_modulus * 1e-9), line_x, line_y,
                        {.colour = "#000000", .line_width = 1.2, .dash = "6 4"});
        examples::save_plot(plot, run.file("stress_strain.svg"));
        io::write_vtp(run.file("final.vtp"), particle_snapshot(model));
        std::vector<std::string> problems;  // each ends the run with exit 2
        if (r.interrupted) problems.push_back(examples::interrupted_problem(model.step_count(), run));
        else if (!std::isfinite(r.youngs_modulus) || !std::isfinite(r.poisson_ratio))
            problems.push_back(
                fmt::format("no E or nu: {} records in the elastic window after {} steps", r.window_records, r.steps));
        else if (!r.quasi_static)
            problems.push_back(fmt::format("loaded too fast (--velocity {:g}): kinetic/strain energy up to {:.3g} "
                                           "in the elastic window, over {:.3g}",
                                           velocity, r.max_energy_ratio, r.quasi_static_threshold));
        examples::conclude(run, std::move(s), problems);
        fmt::print("wrote {}\n", run.dir().string());
    });
}
