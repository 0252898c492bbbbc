#pragma once
// One runner for every loading path of a fibre RVE to final failure (loading_path.hpp), and the
// biaxial tests of the paper (5.1, Fig 17) on it: C1 tension, C2 shear, C3 compression, path A
// (shear to tau23, boundary forces held, then tension), path B (servo-held compression, then
// shear) and proportional loading (biaxial_paths.hpp; what each does and how its strength is
// defined: biaxial_options.hpp).
//
//   experiment::BiaxialTest t{.path = BiaxialPath::path_a, .target = 20e6};
//   auto r = experiment::run_biaxial_test(rve.model, t);   // r.peak.sigma22, r.peak.tau23, r.at_end, r.band
//   auto q = experiment::run_loading_path(rve.model, my_path(), t);  // any path; t's rate, step, servos
//
// The runner owns the boundary: the packing walls back away at the loading speed, are removed
// and the RVE is relaxed to rest first (wall_release.hpp). Rate as strain per wave transit over
// the loaded length (edge separation, or platen gap): c = sqrt(wave_modulus / rho), rho the mean
// density of the discs, each edge or platen moving at 0.5 x rate x length. dt = dt_factor x
// critical (density scaling above 0.8). Damage counts (at the peak, at the end, and per record:
// DamageColumns' columns) and the crack band cover the events since loading began; the band is
// fitted (measure/crack_angle.hpp) to the cracks (matrix cracks, debonds, fibre breaks; not
// interface yields) up to final failure, angles counterclockwise from +x (the sigma22 axis).
// Checkpoints (`checkpoint`) as the transverse test's: the state after the release once, the
// load test's every `every` steps (experiment/start_state.hpp); a resumed run ends as one never
// stopped. A stop request ends the run with `interrupted` and no strength. The records are read
// into the strength and the point by experiment/biaxial_reading.hpp.
#include "crackle/experiment/biaxial_options.hpp"
#include "crackle/experiment/biaxial_paths.hpp"
#include "crackle/experiment/biaxial_reading.hpp"
#include "crackle/experiment/crack_band.hpp"
#include "crackle/experiment/damage_columns.hpp"
#include "crackle/experiment/loading_path.hpp"
#include "crackle/experiment/path_rig.hpp"
#include "crackle/experiment/rve_test_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace crackle::experiment {

namespace detail {
inline protocol::LoadTestOptions path_load_options(const BiaxialTest& opt, const std::string& label,
                                                   const LoadingPath& path, double speed, double max_strain) {
    return {.label = label, .records_per_stage = opt.records, .step_limit = opt.step_limit, .csv = opt.csv,
            .on_progress = opt.on_progress, .checkpoint = load_checkpoint(opt.checkpoint),
            .settings = {{"strain_per_transit", opt.strain_per_transit},
                         {"dt_factor", opt.dt_factor},
                         {"boundary_velocity_m_s", speed},
                         {"target_Pa", path.target},
                         {"max_strain", max_strain},
                         {"final_drop", opt.final_drop},
                         {"damping", opt.damping}}};
}

// The rate from the loaded length, then the time step and the pace of records and ramps.
template <class M>
PathPace set_pace(M& model, const BiaxialTest& opt, BiaxialResult& r, double max_strain) {
    r.strain_rate = 2.0 * r.boundary_velocity / r.loaded_length;
    r.critical_dt = model.critical_time_step().dt;
    model.set_time_step(opt.dt_factor * r.critical_dt, {0.8, true});
    PathPace pace{.speed = r.boundary_velocity, .steps_per_strain = 1.0 / (r.strain_rate * model.dt()),
                  .arm_strain = std::min(opt.arm_transits * opt.strain_per_transit, 0.25 * max_strain),
                  .max_strain = max_strain};
    pace.record_every = std::max<std::int64_t>(1, static_cast<std::int64_t>(max_strain * pace.steps_per_strain / opt.records));
    pace.soft_start_steps =
        static_cast<std::int64_t>(opt.soft_start_transits * opt.strain_per_transit * pace.steps_per_strain);
    return pace;
}
}  // namespace detail

// Runs `path` on the model from the release of its packing walls to final failure. `opt` gives
// the rate, time step, damping, servo gains, records and output; its path, target,
// proportional_drive and pure_shear are the named paths' (biaxial_path), not read here.
template <class M>
BiaxialResult run_loading_path(M& model, const LoadingPath& path, const BiaxialTest& opt) {
    static_assert(M::dim == 2 && M::has_events, "run_loading_path: a 2D model that records pair events");
    static_assert(std::is_same_v<decltype(model.integrator().damping), damping::Local>,
                  "run_loading_path: the integrator's damping must be damping::Local");
    validate_loading(opt);
    validate(path);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string label = opt.label.empty() ? path.name : opt.label;
    const double max_strain = opt.max_strain > 0.0 ? opt.max_strain : path.max_strain;
    BiaxialResult r;
    r.name = path.name;
    r.particles = model.particles().size();
    const auto scale = rve_scale(model, opt.wave_modulus);
    r.mean_density = scale.mean_density, r.wave_speed = scale.wave_speed;
    const double v = r.boundary_velocity = 0.5 * opt.strain_per_transit * r.wave_speed;  // each edge or platen

    // Own the boundary: the packing walls back off at the loading speed until nothing touches
    // them: removed at once, the packing's locked-in stress (tens of MPa) is released as a wave
    // that breaks bonds and flings loose discs out of the box.
    model.integrator().damping = damping::Local(opt.damping);
    release_or_restore(model, opt.checkpoint, label, path.name,
                       {.speed = v, .per_transit = opt.strain_per_transit, .relax_ratio = opt.relax_ratio,
                        .relax_max_steps = opt.relax_max_steps},
                       r);
    PathRig<M> rig(model, path, opt, v, r.wave_speed);
    r.loaded_length = rig.loaded_length;
    const auto pace = detail::set_pace(model, opt, r, max_strain);
    rig.add_drives(path, pace);
    auto stages = rig.stages(path, pace, opt.final_drop);
    DamageColumns<M> damage(model);  // counts along the curve (Figs 21-22 per record), from the load's start
    const std::int64_t step0 = model.step_count();
    auto run = protocol::run_load_test(model, detail::path_load_options(opt, label, path, v, max_strain),
                                       rig.loadings(damage), stages);
    take_load_run(r, run);
    r.stages = std::move(run.stages);
    if (r.interrupted) return r;
    const auto last = rig.monitor(path.stages.back().watch);
    read_biaxial_stages(r, path, {.label = label, .strain_column = last.strain_column, .stress_column = last.stress_column,
                                  .strain_offset = rig.strain_offset(), .max_strain = max_strain,
                                  .final_drop = opt.final_drop, .held_tolerance = opt.held_tolerance, .step0 = step0});
    const auto mine = events_since(model, damage.first_event());
    r.at_peak = count_damage<M>(mine, r.peak_step);
    r.at_end = count_damage<M>(mine);
    const double band_width = opt.band_width > 0.0 ? opt.band_width : 2.0 * scale.mean_radius;
    const auto band = crack_band<M>(mine, all_steps, {.band_width = band_width}, false);
    r.band = band.band, r.band_events = band.events;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

// The named path of t (biaxial_path), run as any other.
template <class M>
BiaxialResult run_biaxial_test(M& model, const BiaxialTest& opt) {
    validate(opt);
    auto path = biaxial_path(opt);
    path.target = opt.target;  // what a resume checks, whatever the path makes of it
    auto r = run_loading_path(model, path, opt);
    r.path = opt.path;
    if (opt.path == BiaxialPath::proportional) r.drive = resolved_drive(opt.proportional_drive, opt.target);
    return r;
}

}  // namespace crackle::experiment
