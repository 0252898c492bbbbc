// A fibre RVE (paper 4.1, Fig 8): random fibres (d ~ N(6.6, 0.3106) um) at the volume fraction
// in a wall-bounded square, over a radius-expansion packing of the same box; particles whose
// centre lies in a fibre are fibre, the rest matrix; fibre and matrix parallel bonds, the
// softening interface between them. RVE #k is made from seed k. Writes
//   DIR/fibres.csv      x_m,y_m,radius_m, one fibre a row
//   DIR/particles.csv   the packing with phases (specimen/packing_io.hpp format)
//   DIR/rve.svg (+png)  particles by phase with the fibre outlines
//   DIR/summary.json    counts, volume fraction, times
//
//   make_rve --seed 1 --out out/rve1                     (63 um, V_f 0.6)
//   make_rve --seed 1 --packing out/specimen/packing.csv --out out/rve1
#include "cli_checks.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/png.hpp"
#include "crackle/io/svg.hpp"
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/rve.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <string>

using namespace crackle;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
    CLI::App app{"Fibre RVE: random fibres over a bonded particle packing (paper 4.1)"};
    const CLI::Validator unsigned_integer = examples::unsigned_integer();
    double size_um = 63.0, vf = 0.6;
    std::uint64_t seed = 1;
    int threads = 1;
    std::string out = "out/make_rve", packing_file;
    const specimen::FibreLayoutSpec fs;  // a box must hold the largest fibre between its wall gaps
    const double min_um = std::ceil((fs.mean_diameter + 3.0 * fs.diameter_sd + 2.0 * fs.wall_gap) * 1e8) / 100.0;
    app.add_option("--size-um", size_um, "side of the square RVE (um); the paper's is 63")
        ->check(examples::number_in(min_um))->capture_default_str();
    app.add_option("--vf", vf, "fibre volume fraction")
        ->check(examples::number_in(0.0, specimen::max_fibre_volume_fraction, true))->capture_default_str();
    app.add_option("--seed", seed, "RVE number k: fibre layout and packing from seed k")->check(unsigned_integer)->capture_default_str();
    app.add_option("--packing", packing_file, "reuse this packing file (of the same box) instead of packing")
        ->check(CLI::ExistingFile);
    app.add_option("--threads", threads, "threads for the step loops")->check(CLI::Range(1, 1024))->capture_default_str();
    app.add_option("--out", out, "output directory")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        const auto t0 = std::chrono::steady_clock::now();
        const fs::path dir(out);
        fs::create_directories(dir);
        specimen::RveSpec spec;
        spec.box = size_um * 1e-6;
        spec.volume_fraction = vf;
        spec.seed = seed;
        spec.packing.threads = spec.bonding.threads = threads;
        specimen::Rve rve;
        if (packing_file.empty()) {
            fmt::print("RVE #{}: {:g} um, V_f {:g}: fibres, packing, bonding...\n", seed, size_um, vf);
            rve = specimen::make_rve(spec);
        } else {
            auto packing = specimen::read_packing_csv(packing_file);
            const double tol = 1e-9 * spec.box;
            if (std::abs(packing.width - spec.box) > tol || std::abs(packing.height - spec.box) > tol)
                throw InvalidArgument(fmt::format("--packing {}: its box is {:g} x {:g} um, but --size-um is {:g}",
                                                  packing_file, packing.width * 1e6, packing.height * 1e6, size_um));
            fmt::print("RVE #{}: {:g} um, V_f {:g}: fibres, bonding the packing of {}...\n", seed, size_um, vf,
                       packing_file);
            rve = specimen::make_rve(spec, std::move(packing));
        }
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const auto& c = rve.counts;
        fmt::print("  {} fibres (V_f {:.4f}), {} particles: {} fibre, {} matrix\n", c.fibres,
                   rve.layout.volume_fraction(), c.particles, c.fibre_particles, c.matrix_particles);
        fmt::print("  {} matrix bonds, {} fibre bonds, {} interface pairs; unbalanced-force ratio {:.3g}; {:.1f} s\n",
                   c.matrix_bonds, c.fibre_bonds, c.interface_pairs, rve.bonding.unbalanced_force_ratio, wall_s);

        specimen::write_fibres_csv(rve.layout, dir / "fibres.csv");
        specimen::write_packing_csv(dir / "particles.csv", rve.packing,
                                    {{"fibres", fmt::format("{}", c.fibres)},
                                     {"volume_fraction", fmt::format("{}", rve.layout.volume_fraction())},
                                     {"made_by", "make_rve (phases by fibre geometry, paper 4.1)"}});
        io::ParticleSnapshot<2> snap;
        snap.position = rve.packing.position;
        snap.radius = rve.packing.radius;
        snap.phase = rve.packing.phase;
        io::SvgOptions o;
        o.width_px = 1200;
        o.title = fmt::format("RVE #{}: {:g} \u00b5m, {} fibres, V_f {:.3f}", seed, size_um, c.fibres,
                              rve.layout.volume_fraction());
        const auto outlines = specimen::fibre_outlines(rve.layout);
        io::write_svg(dir / "rve.svg", snap, {}, outlines, o);
        const bool png = io::svg_to_png(dir / "rve.svg", dir / "rve.png");

        io::JsonSummary js;
        js.set("fibres", c.fibres)
            .set("vf", rve.layout.volume_fraction())
            .set("vf_target", vf)
            .set("particles", c.particles)
            .set("fibre_particles", c.fibre_particles)
            .set("matrix_particles", c.matrix_particles)
            .set("particle_fibre_fraction", c.particle_fibre_fraction)
            .set("interface_pairs", c.interface_pairs)
            .set("fibre_fibre_interfaces", c.fibre_fibre_interfaces)
            .set("matrix_bonds", c.matrix_bonds)
            .set("fibre_bonds", c.fibre_bonds)
            .set("extra_bonds", rve.bonding.extra_bonds)
            .set("unbonded", rve.bonding.unbonded)
            .set("unbalanced_force_ratio", rve.bonding.unbalanced_force_ratio)
            .set("presettle_steps", rve.bonding.presettle_steps)
            .set("relax_steps", rve.bonding.relax_steps)
            .set("settle_displacement_m", rve.settle_displacement)
            .set("edge_crossings", rve.edge_crossings)
            .set("events_at_assembly", rve.model.events().size())
            .set("porosity", specimen::porosity(rve.packing))
            .set("min_fibre_gap_m", rve.layout.min_gap_found)
            .set("min_wall_gap_m", specimen::min_wall_gap(rve.layout))
            .set("layout_iterations", rve.layout.iterations)
            .set("time_step_s", rve.model.dt())
            .set("box_m", spec.box)
            .set("periodic", rve.layout.periodic ? 1 : 0)
            .set("packing_reused", packing_file.empty() ? 0 : 1)
            .set("seed", seed)
            .set("wall_s", wall_s);
        js.write(dir / "summary.json");
        fmt::print("wrote {}/fibres.csv, particles.csv, rve.svg{}, summary.json\n", dir.string(), png ? " (+png)" : "");
    } catch (const std::exception& e) {
        fmt::print(stderr, "make_rve: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
