#pragma once
// What transverse_compression and transverse_shear share: their options, the run of one RVE to
// final failure (experiment/transverse_test.hpp) and its outputs in the run folder:
//   curve.csv             every record as it is taken (loading, damage counts, energies)
//   curve.svg (+png)      the stress-strain curve with the peak, failure and map strains
//   damage_counts.csv     strain, stress, debonds, matrix tensile / shear cracks, fibre breaks
//   damage_map_<e>pct.svg damage maps at the --maps-at strains, and damage_map_final.svg
//   frames.pvd + frames_NNNNNN.vtp  VTK frames every --frame-strain
//   summary.json          flat: strength_Pa (the stress's peak at any step), strength_records_Pa
//                         (the largest record), strain_at_peak, failure_strain, E_Pa or G_Pa (shear:
//                         sigma22_at_peak_Pa, pure_shear), ...,
//                         matrix_file, fibre_file, sigma0_Pa (materials.hpp)
//   checkpoint_start.bin, checkpoint.bin, arguments.txt   --checkpoint-every N / --resume DIR
//                         (checkpoint.hpp): a resumed run writes the same curve.csv and numbers
#include "checkpoint.hpp"
#include "cli.hpp"
#include "materials.hpp"
#include "pictures.hpp"
#include "run.hpp"

#include "crackle/damage.hpp"
#include "crackle/experiment/converged_settings.hpp"
#include "crackle/experiment/transverse_test.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/io/progress.hpp"
#include "crackle/io/run_folder.hpp"
#include "crackle/io/vtk.hpp"
#include "crackle/specimen/rve.hpp"

#include <memory>
#include <optional>

namespace examples {

struct TransverseCli {
    CommonOptions common;
    MaterialsOptions materials{};
    // Porosity: the packing's default (0.16, as make_rve, rve_study and the calibration samples);
    // see examples/biaxial_envelope.cpp's rve_spec for why not 0.17.
    double size_um = 63.0, vf = 0.6, porosity = crackle::specimen::PackingSpec{}.porosity, frame_strain = 1e-3, max_strain = 0.0;
    crackle::experiment::TransverseTest<crackle::specimen::RveModel> test{};
    CheckpointCli checkpoint{};
};

inline void add_transverse_options(CLI::App& app, TransverseCli& o) {
    auto& t = o.test;
    app.add_option("--size-um", o.size_um, "side of the square RVE (um); the paper's is 63")
        ->check(number_in(10.0, 200.0))->capture_default_str();
    app.add_option("--vf", o.vf, "fibre volume fraction")->check(number_in(0.0, 0.7, true))->capture_default_str();
    app.add_option("--porosity", o.porosity, "packing porosity (with --sigma0 0, 0.16 locks in a wall stress that breaks interfaces)")
        ->check(number_in(0.1, 0.3))->capture_default_str();
    app.add_option("--strain-per-transit", t.strain_per_transit,
                   "loading rate (once damage starts, with --fast-per-transit): strain per wave transit; 0: the test's "
                   "converged default, 1.11e-5 for both (docs/rve_experiments.md)")
        ->check(number_in(0.0, 1e-2))->capture_default_str();
    app.add_option("--fast-per-transit", t.adaptive.fast_per_transit,
                   "rate while the response is elastic (no damage yet); 0: constant rate")
        ->check(number_in(0.0, 1e-2))->capture_default_str();
    app.add_option("--dt-factor", t.dt_factor, "time step / critical (density scaling above 0.8); default: the test's "
                   "converged one, 0.8 compression (true masses), 1 shear")
        ->check(number_in(1e-3, 10.0));
    // At alpha = 1 local damping cancels the whole force and the step diverges: 0.95 at most.
    app.add_option("--damping", t.damping, "local damping alpha, in [0, 0.95]")->check(number_in(0.0, 0.95))->capture_default_str();
    app.add_flag("--hold", t.hold.enabled, "stop the boundary at each broken pair until the RVE is calm (experiment/damage_hold.hpp)");
    app.add_option("--calm-transits", t.hold.calm_transits, "with --hold: wave transits without a break before moving on")
        ->check(number_in(1e-3, 100.0))->capture_default_str();
    app.add_option("--maps-at", t.maps_at, "strains of the damage maps")->check(number_in(0.0, 0.5, true))
        ->capture_default_str();
    app.add_option("--frame-strain", o.frame_strain, "strain between VTK frames")->check(number_in(1e-5, 0.1))
        ->capture_default_str();
    app.add_option("--max-strain", o.max_strain, "give up here (0: 0.05 compression, 0.08 shear)")
        ->check(number_in(0.0, 0.5))->capture_default_str();
    add_materials_options(app, o.materials);
    add_common_options(app, o.common);
    add_checkpoint_options(app, o.checkpoint);
    app.get_option("--seed")->description("RVE number k: fibre layout and packing from seed k");
}

inline void write_damage_counts(const crackle::protocol::RecordTable& t, const crackle::experiment::CurveColumns& c,
                                const std::filesystem::path& path) {
    const std::vector<std::string> cols{c.strain, c.stress, "debonds", "matrix_tensile_cracks", "matrix_shear_cracks",
                                        "fibre_breaks"};
    crackle::io::CsvWriter csv(path, {"strain", "stress_Pa", "debonds", "matrix_tensile_cracks", "matrix_shear_cracks",
                                      "fibre_breaks"});
    std::vector<double> row(cols.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
        for (std::size_t k = 0; k < cols.size(); ++k) row[k] = t.at(i, cols[k]);
        csv.row(row);
    }
}

inline void run_transverse(const CLI::App& app, TransverseCli& o) {
    using namespace crackle;
    auto& t = o.test;
    const bool comp = t.kind == experiment::TransverseKind::compression;
    specimen::RveSpec spec;
    spec.box = o.size_um * 1e-6, spec.volume_fraction = o.vf, spec.seed = o.common.seed;
    spec.packing.porosity = o.porosity;
    spec.packing.threads = spec.bonding.threads = o.common.threads;
    apply_materials(o.materials, spec);  // before the run folder: a bad --parameters leaves no folder behind
    auto run = open_run_folder(o.common.out, app.get_name(), o.checkpoint, {{"--parameters", o.materials.dir()}});
    keep_resolved_defaults(app, {{"--strain-per-transit", t.loading_rate()}, {"--dt-factor", t.time_step_factor()}});
    t.checkpoint = checkpoint_options(o.checkpoint, run);
    if (!o.checkpoint.resume.empty() && !std::filesystem::exists(experiment::start_checkpoint(t.checkpoint.resume_from))) {
        fmt::print("{}: no checkpoint there yet (killed while preparing the RVE): the run starts again\n", o.checkpoint.resume);
        t.checkpoint.resume_from.clear();
    }
    fmt::print("RVE #{}: {:g} um, V_f {:g}, sigma0 {:g} Pa: packing, bonding...\n", o.common.seed, o.size_um, o.vf,
               o.materials.sigma0);
    auto rve = specimen::make_rve(spec);
    rve.model.set_threads(o.common.threads);

    t.max_strain = o.max_strain;
    const auto unchecked = experiment::outside_converged_settings(t);
    for (const auto& line : unchecked) fmt::print(stderr, "note: {}\n", line);
    t.csv = run.file("curve.csv");
    t.label = app.get_name();
    const double last = o.max_strain > 0 ? o.max_strain : comp ? 0.05 : 0.08;
    for (double e = o.frame_strain; e <= last; e += o.frame_strain) t.frames_at.push_back(e);
    io::PvdCollection pvd(run.file("frames.pvd"));
    std::size_t first = 0;
    const auto events = [&](const specimen::RveModel& m) {
        const auto& ev = m.events().events();
        return std::span<const PairEvent<2>>(ev.data() + first, ev.size() - first);
    };
    io::SvgOptions map;
    map.width_px = 1000;
    const auto write_map = [&](const std::string& name, const std::string& title, const specimen::RveModel& m) {
        map.title = title;
        write_damage_map(run.file(name), m, events(m), specimen::current_fibre_outlines(rve), all_steps, map);
    };
    t.on_start = [&](const specimen::RveModel& m) { first = m.events().size(), pvd.write_frame(particle_snapshot(m)); };
    t.on_frame = [&](const experiment::Trigger&, const specimen::RveModel& m) { pvd.write_frame(particle_snapshot(m)); };
    t.on_frame_restored = [&](const experiment::Trigger& tr) {  // frame k + 1 (0: on_start's) is on disk
        pvd.add(tr.time, run.file(fmt::format("frames_{:06}.vtp", pvd.size())));
    };
    t.on_map = [&](const experiment::Trigger& tr, const specimen::RveModel& m) {
        write_map(fmt::format("damage_map_{:.2f}pct.svg", 100 * tr.strain),
                  fmt::format("RVE #{} {}: damage at {:.2f} % strain", o.common.seed, to_string(t.kind), 100 * tr.at_strain), m);
    };
    std::unique_ptr<io::Progress> bar;
    t.on_progress = [&](const protocol::LoadProgress& p) {
        if (o.common.quiet) return;
        if (!bar) bar = std::make_unique<io::Progress>(std::string(app.get_name()), static_cast<long>(p.estimated_steps));
        bar->update(static_cast<long>(p.step), fmt::format("strain {:.4f} stress {:.1f} MPa", p.strain, p.stress * 1e-6));
    };
    const auto r = experiment::run_transverse_test(rve.model, t);
    bar.reset();
    if (r.resumed_from_step >= 0) fmt::print("resumed from the checkpoint at step {}\n", r.resumed_from_step);
    if (r.interrupted) {
        io::JsonSummary js;
        js.set("test", to_string(t.kind)).set("steps", r.steps);
        conclude(run, std::move(js), {interrupted_problem(rve.model.step_count(), run)});
    }
    write_map("damage_map_final.svg", fmt::format("RVE #{} {}: damage at the end", o.common.seed, to_string(t.kind)),
              rve.model);
    write_damage_counts(r.records, r.columns, run.file("damage_counts.csv"));

    const auto e = r.records.column(r.columns.strain), s = r.records.column(r.columns.stress);
    std::vector<double> ex, sy, px{r.curve.strain_at_peak}, py{r.curve.strength * 1e-6};
    for (std::size_t i = 0; i < e.size(); ++i) ex.push_back(100 * e[i]), sy.push_back(s[i] * 1e-6);
    px[0] *= 100;
    io::LinePlot plot;
    plot.title(fmt::format("RVE #{} ({:g} um, V_f {:g}): transverse {}", o.common.seed, o.size_um, o.vf, to_string(t.kind)))
        .xlabel(comp ? "platen strain (%)" : "edge shear strain (%)").ylabel(comp ? "stress (MPa)" : "shear stress (MPa)")
        .add_series("DEM", ex, sy, {.colour = "#0072b2"})
        .add_series(fmt::format("peak {:.1f} MPa", r.curve.strength * 1e-6), px, py,
                    {.colour = "#d55e00", .line_width = 0.0, .markers = true, .marker_radius = 5.0});
    save_plot(plot, run.file("curve.svg"));

    const double maxc = r.curve.strength > 0 ? r.curve.strength : 1.0;
    fmt::print("{} particles, {} steps, dt {:.3g} s, {:.1f} s wall: strength {:.2f} MPa at {:.4f}, failure at {:.4f}, "
               "{} {:.3g} GPa; {} debonds, {} matrix cracks, {} fibre breaks\n", r.particles, r.steps, r.dt,
               r.wall_seconds, maxc * 1e-6, r.curve.strain_at_peak, r.curve.failure_strain, comp ? "E" : "G",
               r.curve.modulus * 1e-9, r.at_end.debondings(), r.at_end.matrix_cracks(), r.at_end.fibre_breaks());
    if (!comp)
        fmt::print("sigma22 at the peak {:.2f} MPa ({})\n", r.sigma22_at_peak * 1e-6,
                   t.pure_shear ? "servoed to 0: pure shear" : "edges' x fixed");
    for (const auto& w : r.warnings) fmt::print(stderr, "warning: {}\n", w);
    io::JsonSummary js;
    js.set("test", to_string(t.kind)).set("strength_Pa", r.curve.strength).set("strain_at_peak", r.curve.strain_at_peak);
    js.set("strength_records_Pa", r.curve.record_strength);  // the largest record: strength_Pa before the peak was watched at every step
    js.set("failure_strain", r.curve.failure_strain).set(comp ? "E_Pa" : "G_Pa", r.curve.modulus);
    if (comp) js.set("nu", r.curve.poisson_ratio);
    else js.set("sigma22_at_peak_Pa", r.sigma22_at_peak).set("pure_shear", t.pure_shear);
    js.set("crack_angle_deg", r.band_at_peak.inclination_deg).set("crack_angle_end_deg", r.band_at_end.inclination_deg);
    js.set("debonds", r.at_end.debondings()).set("matrix_cracks", r.at_end.matrix_cracks());
    js.set("matrix_tensile_cracks", r.at_end[DamageType::matrix_crack_tension]);
    js.set("matrix_shear_cracks", r.at_end[DamageType::matrix_crack_shear]).set("fibre_breaks", r.at_end.fibre_breaks());
    js.set("particles", r.particles).set("fibres", rve.counts.fibres).set("steps", r.steps).set("dt_s", r.dt);
    js.set("dt_factor", t.time_step_factor()).set("strain_per_transit", t.loading_rate());
    js.set("fast_per_transit", t.adaptive.fast_per_transit).set("rate_switch_strain", r.rate_switch.strain);
    js.set("hold", t.hold.enabled).set("calm_transits", t.hold.calm_transits).set("holds", r.hold.holds);
    js.set("held_steps", r.hold.held_steps).set("forced_resumes", r.hold.forced_resumes);
    js.set("damping", t.damping).set("max_mass_factor", r.max_mass_factor).set("quasi_static", r.quasi_static);
    js.set("release_events", r.release_events).set("size_um", o.size_um).set("vf", o.vf).set("seed", o.common.seed);
    js.set("porosity", o.porosity).set("wall_s", r.wall_seconds).set("converged_settings", unchecked.empty());
    set_thread_summary(js, o.common.threads);
    js.set("resumed_from_step", r.resumed_from_step);
    set_materials_summary(js, spec, rve);
    // No crack band, or no switch of the rate (a constant rate), in every run.
    js.may_be_empty("crack_angle_deg").may_be_empty("crack_angle_end_deg").may_be_empty("rate_switch_strain");
    std::vector<std::string> problems;
    if (!r.target_reached) problems.push_back(fmt::format("stopped at the step limit after {} steps", r.steps));
    else if (!r.failed)
        problems.push_back(fmt::format("final failure (20 % below the peak) not reached by strain {:g}: raise "
                                       "--max-strain", last));
    conclude(run, std::move(js), problems);
    fmt::print("wrote {}\n", run.dir().string());
}

}  // namespace examples
