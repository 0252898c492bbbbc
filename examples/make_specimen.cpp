// A matrix specimen by radius expansion (paper 3.1, Eq 21, Fig 4): packs discs of radius
// 0.2-0.332 um into a square box between four frictionless walls to the target porosity, bonds
// every contact and near contact with a parallel bond, and writes
//   DIR/packing.csv           the packing (specimen/packing_io.hpp format), read by the others
//   DIR/radius_histogram.csv  radius bins and counts (Fig 4b), and .svg/.png of it
//   DIR/packing.svg (+ .png)  the particles
//   DIR/summary.json          particles, porosity, coordination, times, ...
//
//   make_specimen --out out/specimen                  (63 um, seed 1, porosity 0.16)
//   make_specimen --size-um 20 --seed 3 --porosity 0.18 --out out/small
#include "cli_checks.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/plot.hpp"
#include "crackle/io/png.hpp"
#include "crackle/io/svg.hpp"
#include "crackle/specimen/bonding.hpp"
#include "crackle/specimen/packing_io.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

using namespace crackle;
namespace fs = std::filesystem;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Radius-expansion packing and bonding of a matrix specimen (paper 3.1)"};
    const CLI::Validator unsigned_integer = examples::unsigned_integer();
    double size_um = 63.0, porosity = 0.16, gap_ratio = 0.01;
    std::uint64_t seed = 1;
    int threads = 1, bins = 20;
    std::string out = "out/make_specimen";
    const double min_um = 10.0 * specimen::PackingSpec{}.max_radius * 1e6;  // 5 largest diameters
    app.add_option("--size-um", size_um, "side of the square box (um); the paper's sample is 63")
        ->check(examples::number_in(min_um))->capture_default_str();
    app.add_option("--seed", seed, "random seed (RVE #k of make_rve uses the packing of seed k)")->check(unsigned_integer)->capture_default_str();
    app.add_option("--porosity", porosity, "target porosity, 1 - disc area / box area (PFC's)")
        ->check(examples::number_in(specimen::min_packing_porosity, specimen::max_packing_porosity))->capture_default_str();
    app.add_option("--gap-ratio", gap_ratio, "bond pairs with gap < this x the smaller radius")
        ->check(examples::number_in(0.0, 1.0))->capture_default_str();
    app.add_option("--bins", bins, "radius histogram bins")->check(CLI::Range(1, 1000))->capture_default_str();
    app.add_option("--threads", threads, "threads for the step loops")->check(CLI::Range(1, 1024))->capture_default_str();
    app.add_option("--out", out, "output directory")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        const auto t0 = std::chrono::steady_clock::now();
        const fs::path dir(out);
        fs::create_directories(dir);
        specimen::PackingSpec spec;
        spec.width = size_um * 1e-6;
        spec.porosity = porosity;
        spec.seed = seed;
        spec.threads = threads;
        fmt::print("packing {:g} um x {:g} um to porosity {:g} (seed {})...\n", size_um, size_um, porosity, seed);
        const auto packing = specimen::pack_radius_expansion(spec);
        const double pack_s = seconds_since(t0);
        const auto stats = specimen::contact_stats(packing);
        fmt::print("  {} particles, {} cycles, {:.2f} s; coordination {:.3f}, wall stress {:.2f} MPa\n",
                   packing.size(), packing.steps, pack_s, stats.coordination, packing.wall_stress / 1e6);

        const auto t1 = std::chrono::steady_clock::now();
        specimen::BondingSpec bs;
        bs.gap_ratio = gap_ratio;
        bs.threads = threads;
        specimen::BondingReport br;
        const auto model = specimen::make_matrix_specimen(packing, {}, bs, &br);
        const double bond_s = seconds_since(t1), wall_s = seconds_since(t0);
        fmt::print("  {} bonds ({} for particles short of {}), unbalanced-force ratio {:.3g}; {:.2f} s in all\n",
                   br.bonds, br.extra_bonds, bs.min_bonds, br.unbalanced_force_ratio, wall_s);

        specimen::write_packing_csv(dir / "packing.csv", packing,
                                    {{"coordination", fmt::format("{}", stats.coordination)},
                                     {"wall_stress_Pa", fmt::format("{}", packing.wall_stress)},
                                     {"unbalanced_force_ratio", fmt::format("{}", packing.unbalanced_force_ratio)},
                                     {"made_by", "make_specimen (radius expansion, paper 3.1)"}});

        // Radius histogram (Fig 4b): the range of the drawn radii, after the final correction.
        const double lo = spec.min_radius * packing.radius_correction, hi = spec.max_radius * packing.radius_correction;
        const auto hist = specimen::radius_histogram(packing, bins, lo, hi);
        {
            io::CsvWriter csv(dir / "radius_histogram.csv", {"radius_lo_m", "radius_hi_m", "count"});
            for (const auto& b : hist) csv.row(b.lo, b.hi, b.count);
        }
        std::vector<double> xs, ys;  // a step outline of the bars, in um
        for (const auto& b : hist) {
            xs.insert(xs.end(), {b.lo * 1e6, b.hi * 1e6});
            ys.insert(ys.end(), 2, static_cast<double>(b.count));
        }
        const double expected = static_cast<double>(packing.size()) / bins;
        io::LinePlot plot;
        plot.title(fmt::format("Particle radii, {} particles (uniform, cf. Fig 4b)", packing.size()))
            .xlabel("radius (\u00b5m)").ylabel("particles per bin").ylim(0.0, 1.5 * expected)
            .add_series("count", xs, ys)
            .add_series("uniform", std::vector<double>{lo * 1e6, hi * 1e6}, std::vector<double>{expected, expected},
                        {.colour = "#888888", .dash = "6 3"});
        plot.write(dir / "radius_histogram.svg");
        io::svg_to_png(dir / "radius_histogram.svg", dir / "radius_histogram.png");

        io::ParticleSnapshot<2> snap;
        snap.position = packing.position;
        snap.radius = packing.radius;
        snap.phase = packing.phase;
        io::SvgOptions o;
        o.width_px = 1200;
        o.title = fmt::format("Matrix specimen {:g} \u00b5m, porosity {:.3f}, seed {}", size_um, specimen::porosity(packing), seed);
        io::write_svg(dir / "packing.svg", snap, {}, {}, o);
        const bool png = io::svg_to_png(dir / "packing.svg", dir / "packing.png");

        io::JsonSummary js;
        js.set("particles", packing.size())
            .set("porosity", specimen::porosity(packing))
            .set("porosity_target", porosity)
            .set("overlap_corrected_porosity", stats.overlap_corrected_porosity)
            .set("coordination", stats.coordination)
            .set("mechanical_coordination", stats.mechanical_coordination)
            .set("rattlers", stats.rattlers)
            .set("contacts", stats.contacts)
            .set("mean_overlap_over_radius", stats.mean_overlap)
            .set("max_overlap_over_radius", stats.max_overlap)
            .set("wall_stress_Pa", packing.wall_stress)
            .set("packing_unbalanced_force_ratio", packing.unbalanced_force_ratio)
            .set("packing_steps", packing.steps)
            .set("radius_min_m", lo)
            .set("radius_max_m", hi)
            .set("bonds", br.bonds)
            .set("extra_bonds", br.extra_bonds)
            .set("unbonded", br.unbonded)
            .set("unbalanced_force_ratio", br.unbalanced_force_ratio)
            .set("bond_presettle_steps", br.presettle_steps)
            .set("bond_relax_steps", br.relax_steps)
            .set("time_step_s", model.dt())
            .set("pack_s", pack_s)
            .set("bond_s", bond_s)
            .set("wall_s", seconds_since(t0))
            .set("seed", seed)
            .set("size_um", size_um)
            .set("box_m", packing.width)
            .set("threads", threads);
        js.write(dir / "summary.json");
        fmt::print("wrote {}/packing.csv, radius_histogram.csv, packing.svg{}, summary.json\n", dir.string(),
                   png ? " (+png)" : "");
    } catch (const std::exception& e) {
        fmt::print(stderr, "make_specimen: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
