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
#include "crackle/io/csv.hpp"
#include "crackle/io/run_folder.hpp"
#include "crackle/specimen/bonding.hpp"
#include "crackle/specimen/packing_io.hpp"

#include "support/cli.hpp"
#include "support/pictures.hpp"
#include "support/run.hpp"

#include <chrono>
#include <vector>

using namespace crackle;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Radius-expansion packing and bonding of a matrix specimen (paper 3.1)", "make_specimen"};
    examples::CommonOptions c{.out = "out/make_specimen"};
    double size_um = 63.0, porosity = 0.16, gap_ratio = 0.01;
    int bins = 20;
    const double min_um = 10.0 * specimen::PackingSpec{}.max_radius * 1e6;  // 5 largest diameters
    app.add_option("--size-um", size_um, "side of the square box (um); the paper's sample is 63, at most 200 (1.5e5 particles)")
        ->check(examples::number_in(min_um, 200.0))->capture_default_str();
    app.add_option("--porosity", porosity, "target porosity, 1 - disc area / box area (PFC's)")
        ->check(examples::number_in(specimen::min_packing_porosity, specimen::max_packing_porosity))->capture_default_str();
    app.add_option("--gap-ratio", gap_ratio, "bond pairs with gap < this x the smaller radius")
        ->check(examples::number_in(0.0, 1.0))->capture_default_str();
    app.add_option("--bins", bins, "radius histogram bins")->check(CLI::Range(1, 1000))->capture_default_str();
    examples::add_common_options(app, c);
    app.get_option("--seed")->description("random seed (RVE #k of make_rve uses the packing of seed k)");
    return examples::run_main(argc, argv, app, [&] {
        const auto t0 = std::chrono::steady_clock::now();
        io::RunFolder run(c.out, app.get_name());
        specimen::PackingSpec spec;
        spec.width = size_um * 1e-6;
        spec.porosity = porosity;
        spec.seed = c.seed;
        spec.threads = c.threads;
        fmt::print("packing {:g} um x {:g} um to porosity {:g} (seed {})...\n", size_um, size_um, porosity, c.seed);
        const auto packing = specimen::pack_radius_expansion(spec);
        const double pack_s = seconds_since(t0);
        const auto stats = specimen::contact_stats(packing);
        fmt::print("  {} particles, {} cycles, {:.2f} s; coordination {:.3f}, wall stress {:.2f} MPa\n",
                   packing.size(), packing.steps, pack_s, stats.coordination, packing.wall_stress / 1e6);

        const auto t1 = std::chrono::steady_clock::now();
        specimen::BondingSpec bs;
        bs.gap_ratio = gap_ratio;
        bs.threads = c.threads;
        specimen::BondingReport br;
        const auto model = specimen::make_matrix_specimen(packing, {}, bs, &br);
        const double bond_s = seconds_since(t1);
        fmt::print("  {} bonds ({} for particles short of {}), unbalanced-force ratio {:.3g}; {:.2f} s in all\n",
                   br.bonds, br.extra_bonds, bs.min_bonds, br.unbalanced_force_ratio, seconds_since(t0));
        specimen::write_packing_csv(run.file("packing.csv"), packing,
                                    {{"coordination", fmt::format("{}", stats.coordination)},
                                     {"wall_stress_Pa", fmt::format("{}", packing.wall_stress)},
                                     {"unbalanced_force_ratio", fmt::format("{}", packing.unbalanced_force_ratio)},
                                     {"made_by", "make_specimen (radius expansion, paper 3.1)"}});

        // Radius histogram (Fig 4b): the range of the drawn radii, after the final correction.
        const double lo = spec.min_radius * packing.radius_correction, hi = spec.max_radius * packing.radius_correction;
        const auto hist = specimen::radius_histogram(packing, bins, lo, hi);
        io::CsvWriter csv(run.file("radius_histogram.csv"), {"radius_lo_m", "radius_hi_m", "count"});
        std::vector<double> xs, ys;  // a step outline of the bars, in um
        for (const auto& b : hist) {
            csv.row(b.lo, b.hi, b.count);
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
        examples::save_plot(plot, run.file("radius_histogram.svg"));
        io::SvgOptions o;
        o.width_px = 1200;
        o.title = fmt::format("Matrix specimen {:g} \u00b5m, porosity {:.3f}, seed {}", size_um, specimen::porosity(packing), c.seed);
        examples::save_particles(run.file("packing.svg"), io::snapshot_of<2>(packing), o);

        io::JsonSummary js;
        js.set("particles", packing.size()).set("porosity", specimen::porosity(packing)).set("porosity_target", porosity);
        js.set("overlap_corrected_porosity", stats.overlap_corrected_porosity).set("coordination", stats.coordination);
        js.set("mechanical_coordination", stats.mechanical_coordination).set("rattlers", stats.rattlers);
        js.set("contacts", stats.contacts).set("mean_overlap_over_radius", stats.mean_overlap);
        js.set("max_overlap_over_radius", stats.max_overlap).set("wall_stress_Pa", packing.wall_stress);
        js.set("packing_unbalanced_force_ratio", packing.unbalanced_force_ratio).set("packing_steps", packing.steps);
        js.set("radius_min_m", lo).set("radius_max_m", hi).set("bonds", br.bonds).set("extra_bonds", br.extra_bonds);
        js.set("unbonded", br.unbonded).set("unbalanced_force_ratio", br.unbalanced_force_ratio);
        js.set("bond_presettle_steps", br.presettle_steps).set("bond_relax_steps", br.relax_steps);
        js.set("time_step_s", model.dt()).set("pack_s", pack_s).set("bond_s", bond_s).set("wall_s", seconds_since(t0));
        js.set("seed", c.seed).set("size_um", size_um).set("box_m", packing.width);
        examples::set_thread_summary(js, c.threads);
        run.finish(std::move(js));
        fmt::print("wrote {}\n", run.dir().string());
    });
}
