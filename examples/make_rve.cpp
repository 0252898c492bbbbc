// A fibre RVE (paper 4.1, Fig 8): random fibres (d ~ N(6.6, 0.3106) um) at the volume fraction
// in a wall-bounded square, over a radius-expansion packing of the same box; particles whose
// centre lies in a fibre are fibre, the rest matrix; fibre and matrix parallel bonds, the
// softening interface between them. RVE #k is made from seed k. Writes
//   DIR/fibres.csv      x_m,y_m,radius_m, one fibre a row
//   DIR/particles.csv   the packing with phases (specimen/packing_io.hpp format)
//   DIR/rve.svg (+png)  particles by phase with the fibre outlines
//   DIR/summary.json    counts, volume fraction, times
//
//   make_rve --seed 1 --out out/rve1                     (63 um, V_f 0.6, porosity 0.16)
//   make_rve --seed 1 --porosity 0.17 --size-um 30 --out out/rve1_017
//   make_rve --seed 1 --packing out/specimen/packing.csv --out out/rve1
#include "crackle/io/run_folder.hpp"
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/rve.hpp"

#include "support/cli.hpp"
#include "support/pictures.hpp"
#include "support/run.hpp"

#include <chrono>
#include <cmath>
#include <optional>

using namespace crackle;

int main(int argc, char** argv) {
    CLI::App app{"Fibre RVE: random fibres over a bonded particle packing (paper 4.1)", "make_rve"};
    examples::CommonOptions c{.out = "out/make_rve"};
    double size_um = 63.0, vf = 0.6, porosity = specimen::PackingSpec{}.porosity;
    std::string packing_file;
    std::string parameters_dir;  // empty: the shipped calibration (data/parameters)
    double sigma0 = 1e6;
    bool release_walls = false;
    const specimen::FibreLayoutSpec fs;  // a box must hold the largest fibre between its wall gaps
    const double min_um = std::ceil((fs.mean_diameter + 3.0 * fs.diameter_sd + 2.0 * fs.wall_gap) * 1e8) / 100.0;
    app.add_option("--size-um", size_um, "side of the square RVE (um); the paper's is 63, at most 200 (1.5e5 particles)")
        ->check(examples::number_in(min_um, 200.0))->capture_default_str();
    app.add_option("--vf", vf, "fibre volume fraction")
        ->check(examples::number_in(0.0, specimen::max_fibre_volume_fraction, true))->capture_default_str();
    auto* porosity_option =
        app.add_option("--porosity", porosity, "target packing porosity, 1 - disc area / box area (the library's and "
                                               "the calibration samples' default)")
            ->check(examples::number_in(specimen::min_packing_porosity, specimen::max_packing_porosity))
            ->capture_default_str();
    app.add_option("--packing", packing_file, "reuse this packing file (of the same box, from a finished make_specimen run)")
        ->check(CLI::ExistingFile)->excludes(porosity_option);
    app.add_option("--parameters", parameters_dir, "folder of matrix.json and fibre.json (a finished calibration run "
                                                   "folder); default: the shipped data/parameters")
        ->check(CLI::ExistingDirectory);
    app.add_option("--sigma0", sigma0, "isotropic stress (Pa) installed on the packing walls before bonding, at most "
                                       "1e8 (a stress the bonds could not hold); 0: as packed")
        ->check(examples::number_in(0.0, examples::max_installed_stress))->capture_default_str();
    app.add_flag("--release-walls", release_walls, "remove the packing walls after bonding and relax (events_at_assembly "
                                                   "then counts the pairs the locked-in stress breaks)");
    examples::add_common_options(app, c);
    app.get_option("--seed")->description("RVE number k: fibre layout and packing from seed k");
    return examples::run_main(argc, argv, app, [&] {
        const auto t0 = std::chrono::steady_clock::now();
        specimen::RveSpec spec;
        spec.box = size_um * 1e-6;
        spec.volume_fraction = vf;
        spec.seed = c.seed;
        spec.packing.porosity = porosity;
        spec.packing.threads = spec.bonding.threads = c.threads;
        spec.bonding.installed.target = sigma0;
        spec.bonding.keep_walls = !release_walls;
        specimen::with_materials(spec, specimen::rve_materials_from(parameters_dir.empty() ? specimen::default_parameters_dir()
                                                                                           : std::filesystem::path(parameters_dir)));
        // A reused packing is read (from a finished run only) before this run's folder takes its place.
        std::optional<specimen::Packing> packing;
        if (!packing_file.empty()) {
            io::require_complete_run(std::filesystem::absolute(packing_file).parent_path());
            packing = specimen::read_packing_csv(packing_file);
            const double tol = 1e-9 * spec.box;
            if (std::abs(packing->width - spec.box) > tol || std::abs(packing->height - spec.box) > tol)
                throw InvalidArgument(fmt::format("--packing {}: its box is {:g} x {:g} um, but --size-um is {:g}",
                                                  packing_file, packing->width * 1e6, packing->height * 1e6, size_um));
        }
        io::RunFolder run(c.out, app.get_name(),
                          {{"--packing", packing_file},
                           {"--parameters", parameters_dir.empty() ? specimen::default_parameters_dir()
                                                                   : std::filesystem::path(parameters_dir)}});
        fmt::print("RVE #{}: {:g} um, V_f {:g}: fibres, {}...\n", c.seed, size_um, vf,
                   packing ? "bonding the packing of " + packing_file : std::string("packing, bonding"));
        const auto rve = packing ? specimen::make_rve(spec, std::move(*packing)) : specimen::make_rve(spec);
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const auto& n = rve.counts;
        fmt::print("  {} fibres (V_f {:.4f}), {} particles: {} fibre, {} matrix\n", n.fibres,
                   rve.layout.volume_fraction(), n.particles, n.fibre_particles, n.matrix_particles);
        fmt::print("  materials: {} and {}; wall stress {:.3g} -> {:.3g} MPa before bonding\n", spec.materials.matrix_file,
                   spec.materials.fibre_file, rve.bonding.installed.before * 1e-6, rve.bonding.installed.after * 1e-6);
        fmt::print("  {} matrix bonds, {} fibre bonds, {} interface pairs; unbalanced-force ratio {:.3g}; {:.1f} s\n",
                   n.matrix_bonds, n.fibre_bonds, n.interface_pairs, rve.bonding.unbalanced_force_ratio, wall_s);

        specimen::write_fibres_csv(rve.layout, run.file("fibres.csv"));
        specimen::write_packing_csv(run.file("particles.csv"), rve.packing,
                                    {{"fibres", fmt::format("{}", n.fibres)},
                                     {"volume_fraction", fmt::format("{}", rve.layout.volume_fraction())},
                                     {"made_by", "make_rve (phases by fibre geometry, paper 4.1)"}});
        io::SvgOptions o;
        o.width_px = 1200;
        o.title = fmt::format("RVE #{}: {:g} \u00b5m, {} fibres, V_f {:.3f}", c.seed, size_um, n.fibres,
                              rve.layout.volume_fraction());
        examples::save_particles(run.file("rve.svg"), io::snapshot_of<2>(rve.packing), o, {},
                                 specimen::fibre_outlines(rve.layout));

        io::JsonSummary js;
        js.set("fibres", n.fibres).set("vf", rve.layout.volume_fraction()).set("vf_target", vf);
        js.set("particles", n.particles).set("fibre_particles", n.fibre_particles);
        js.set("matrix_particles", n.matrix_particles).set("particle_fibre_fraction", n.particle_fibre_fraction);
        js.set("interface_pairs", n.interface_pairs).set("fibre_fibre_interfaces", n.fibre_fibre_interfaces);
        js.set("matrix_bonds", n.matrix_bonds).set("fibre_bonds", n.fibre_bonds);
        js.set("extra_bonds", rve.bonding.extra_bonds).set("unbonded", rve.bonding.unbonded);
        js.set("unbalanced_force_ratio", rve.bonding.unbalanced_force_ratio);
        js.set("presettle_steps", rve.bonding.presettle_steps).set("relax_steps", rve.bonding.relax_steps);
        js.set("settle_displacement_m", rve.settle_displacement).set("edge_crossings", rve.edge_crossings);
        js.set("events_at_assembly", rve.model.events().size()).set("porosity", specimen::porosity(rve.packing));
        if (packing_file.empty()) js.set("porosity_target", porosity);
        js.set("min_fibre_gap_m", rve.layout.min_gap_found).set("min_wall_gap_m", specimen::min_wall_gap(rve.layout));
        js.set("layout_iterations", rve.layout.iterations).set("time_step_s", rve.model.dt()).set("box_m", spec.box);
        js.set("periodic", rve.layout.periodic ? 1 : 0).set("packing_reused", packing_file.empty() ? 0 : 1);
        js.set("matrix_parameters", spec.materials.matrix_file).set("fibre_parameters", spec.materials.fibre_file);
        js.set("matrix_bond_strength_Pa", spec.materials.matrix.tensile_strength);
        js.set("interface_strength_Pa", spec.materials.interface.tensile_strength).set("bond_gap_ratio", spec.bonding.gap_ratio);
        js.set("wall_stress_before_Pa", rve.bonding.installed.before).set("wall_stress_after_Pa", rve.bonding.installed.after);
        js.set("install_radius_factor", rve.bonding.installed.radius_factor).set("walls_released", release_walls ? 1 : 0);
        js.set("seed", c.seed).set("wall_s", wall_s);
        examples::set_thread_summary(js, c.threads);
        run.finish(std::move(js));
        fmt::print("wrote {}\n", run.dir().string());
    });
}
