#pragma once
// Biaxial tests of a fibre RVE to final failure (paper 5.1, Fig 17): C1 tension, C2 shear, C3
// compression, path A (shear to tau23, boundary forces held, then tension), path B (servo-held
// compression, then shear) and proportional loading; see biaxial_options.hpp for what each
// path does and how its strength is defined.
//
//   experiment::BiaxialTest<...> t{.path = BiaxialPath::path_a, .target = 20e6};
//   auto r = experiment::run_biaxial_test(rve.model, t);   // r.peak.sigma22, r.peak.tau23, r.at_end, r.band
//
// The runner owns the boundary: the packing walls are removed and the RVE relaxed to rest
// first. Rate as strain per wave transit over the loaded length (edge separation, or platen
// gap): c = sqrt(wave_modulus / rho), rho the mean density of the discs, each edge or platen
// moving at 0.5 x rate x length. dt = dt_factor x critical (density scaling above 0.8).
// Damage counts (at the peak, at the end, and per record: DamageColumns' columns) and the crack
// band cover the events since loading began; the band is fitted
// (measure/crack_angle.hpp) to the cracks (matrix cracks, debonds, fibre breaks; not interface
// yields) up to final failure, angles counterclockwise from +x (the sigma22 axis).
// Checkpoints (`checkpoint`) as the transverse test's: the state after the release once, the
// load test's every `every` steps (experiment/start_state.hpp); a resumed run ends as one never
// stopped. A stop request ends the run with `interrupted` and no strength. The records are read
// into the strength and the point by experiment/biaxial_reading.hpp.
#include "crackle/experiment/biaxial_loadings.hpp"
#include "crackle/experiment/crack_band.hpp"
#include "crackle/experiment/damage_columns.hpp"
#include "crackle/experiment/biaxial_options.hpp"
#include "crackle/experiment/biaxial_reading.hpp"
#include "crackle/experiment/start_state.hpp"
#include "crackle/protocol/loading/edges.hpp"
#include "crackle/protocol/loading/platens.hpp"
#include "crackle/protocol/loading/servo_platens.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <memory>
#include <numbers>

namespace crackle::experiment {

namespace detail {
inline double default_max_strain(BiaxialPath p) {
    using enum BiaxialPath;
    return p == tension || p == path_a || p == proportional || p == path_b ? 0.03 : p == compression ? 0.06 : 0.08;
}
// The last load's strain origin, set as its ramp begins; a loading only to be kept in
// checkpoints (a resumed run does not begin that stage again).
template <class M>
class StrainOrigin : public protocol::Loading<M> {
public:
    std::shared_ptr<double> value = std::make_shared<double>(0.0);
    void columns(const M&, protocol::RecordRow&) const override {}
    std::vector<double> saved_state() const override { return {*value}; }
    void restore_saved_state(const std::vector<double>& v) override {
        if (v.size() != 1) throw InvalidArgument(fmt::format("strain origin: checkpoint state of {} values, not 1", v.size()));
        *value = v[0];
    }
};
}  // namespace detail

template <class M>
BiaxialResult run_biaxial_test(M& model, const BiaxialTest& opt) {
    static_assert(M::dim == 2 && M::has_events, "run_biaxial_test: a 2D model that records pair events");
    static_assert(std::is_same_v<decltype(model.integrator().damping), damping::Local>,
                  "run_biaxial_test: the integrator's damping must be damping::Local");
    using enum BiaxialPath;
    validate(opt);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string label = opt.label.empty() ? std::string(to_string(opt.path)) : opt.label;
    const double max_strain = opt.max_strain > 0.0 ? opt.max_strain : detail::default_max_strain(opt.path);
    BiaxialResult r;
    r.path = opt.path;
    if (opt.path == proportional) r.drive = resolved_drive(opt.proportional_drive, opt.target);
    const bool shear_driven = opt.path == proportional && r.drive == ProportionalDrive::shear;
    const auto& p = model.particles();
    r.particles = p.size();
    const std::size_t events_before = model.events().size();

    double mass = 0.0, area = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) mass += p.mass[i], area += std::numbers::pi * p.radius[i] * p.radius[i];
    r.wave_speed = std::sqrt(opt.wave_modulus / (mass / (area * Ball<2>::thickness)));
    const double mean_radius = std::sqrt(area / (std::numbers::pi * static_cast<double>(p.size())));
    const double v = r.boundary_velocity = 0.5 * opt.strain_per_transit * r.wave_speed;  // each edge or platen

    // Own the boundary: the packing walls would confine the RVE. They back off at the loading
    // speed until nothing touches them: removed at once, the packing's locked-in stress (tens
    // of MPa) is released as a wave that breaks bonds and flings loose discs out of the box.
    model.integrator().damping = damping::Local(opt.damping);
    const auto prep = prepare_or_restore(model, opt.checkpoint, label, to_string(opt.path), [&] {
        Preparation out;
        const std::size_t walls = model.walls().size();
        if (walls > 0) {
            model.use_critical_fraction(0.8);
            for (std::size_t k = 0; k < model.walls().size(); ++k) model.wall(k).velocity = -v * model.walls()[k].normal;
            auto touching = [&] {
                std::size_t n = 0;
                for (const auto& w : model.walls()) n += w.contacts;
                return n;
            };
            long backed = 0;
            do model.step(), ++backed;
            while (touching() > 0 && backed < 10 * opt.relax_max_steps);
            if (touching() > 0)
                out.warnings.push_back(fmt::format("[{}] the packing walls still touched the RVE after backing off {} "
                                                   "steps", label, backed));
            while (!model.walls().empty()) model.remove_wall(model.walls().size() - 1);
            double ratio = 0.0;
            specimen::cycle_until(model, opt.relax_ratio, opt.relax_max_steps, 100, &ratio);
            if (!(ratio < opt.relax_ratio))
                out.warnings.push_back(fmt::format("[{}] the RVE was not at rest {} steps after its {} packing walls "
                                                   "were removed (unbalanced-force ratio {:.3g})",
                                                   label, opt.relax_max_steps, walls, ratio));
        }
        out.numbers = {static_cast<double>(walls), static_cast<double>(model.events().size() - events_before)};
        return out;
    });
    if (prep.numbers.size() != 2)
        throw io::CheckpointError(fmt::format("{}: the start state reports {} numbers, not 2", label, prep.numbers.size()));
    r.removed_walls = static_cast<std::size_t>(prep.numbers[0]);
    r.release_events = static_cast<std::size_t>(prep.numbers[1]);
    r.warnings = prep.warnings;

    protocol::Edges<M> edges(model);
    const bool platens_on_x = opt.path == compression || opt.path == path_b;
    double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;  // the platens' gap, before they exist
    for (std::size_t i = 0; i < p.size(); ++i)
        xlo = std::min(xlo, p.position[i].x() - p.radius[i]), xhi = std::max(xhi, p.position[i].x() + p.radius[i]);
    r.loaded_length = platens_on_x ? xhi - xlo : edges.separation();
    r.strain_rate = 2.0 * v / r.loaded_length;
    std::unique_ptr<protocol::Platens<M>> platens;  // a ServoPlatens for path_b
    if (opt.path == compression)
        platens = std::make_unique<protocol::Platens<M>>(model, protocol::PlatenOptions{.axis = 0, .wall_velocity = 0.0});
    if (opt.path == path_b)
        platens = std::make_unique<protocol::ServoPlatens<M>>(
            model, protocol::PlatenOptions{.axis = 0, .label = "servo"},
            protocol::ServoOptions{.target_stress = opt.target, .alpha = opt.servo_alpha,
                                   .max_speed = opt.servo_speed_factor * v});
    auto sigma22 = [&]() { return platens_on_x ? -platens->stress() : edges.normal_stress(); };
    auto tau23 = [&]() { return edges.shear_stress(); };
    StressColumns<M> stress_columns(sigma22, tau23);
    std::unique_ptr<EdgeServo<M>> ray_servo;  // proportional: the stress not driven follows the ray
    if (opt.path == proportional && shear_driven)
        ray_servo = std::make_unique<RayNormalServo<M>>(edges, sigma22, opt.target, opt.servo_alpha,
                                                        opt.ratio_servo_speed_factor * v);
    else if (opt.path == proportional)
        ray_servo = std::make_unique<RatioServo<M>>(edges, sigma22, opt.target, opt.servo_alpha,
                                                    opt.ratio_servo_speed_factor * v);

    // Pure shear (C2): sigma22 held at 0 by the edges' normal speed. Path A's shear stage keeps
    // the normal fixed: its held forces are taken from the pairs at one step, and a servo still
    // moving the edges then left them 13 % off their target on the test lattice (5 % fixed).
    const bool servo_normal = opt.pure_shear && opt.path == shear;
    NormalServo<M> normal_servo(edges, 0.0, opt.wave_modulus, opt.normal_servo_transits * r.loaded_length / r.wave_speed,
                                opt.servo_speed_factor * v);
    auto hold_edges_normal = [&] {
        if (servo_normal) normal_servo.start();
        else edges.drive_normal(0.0);
    };

    r.critical_dt = model.critical_time_step().dt;
    model.set_time_step(opt.dt_factor * r.critical_dt, {0.8, true});
    const double steps_per_strain = 1.0 / (r.strain_rate * model.dt());
    const auto pace = std::max<std::int64_t>(1, static_cast<std::int64_t>(max_strain * steps_per_strain / opt.records));

    // The last stage: the stress whose peak is the strength rises on its monitor.
    const double sign = opt.path == proportional && opt.target < 0.0 ? -1.0 : 1.0;  // of the normal drive
    protocol::Monitor last = opt.path == shear || opt.path == path_b || shear_driven ? edges.shear_monitor()
                             : opt.path == compression           ? platens->monitor()
                                                                 : edges.normal_monitor(sign);
    if (opt.path == compression) last.strain_column = "platen_strain";  // the monitor's own strain, not the interior fit's
    if (opt.path == compression)
        last.steps_to = [steps_per_strain](double target, double) { return target * steps_per_strain; };
    // The last load runs as two stages of one drive: a ramp over arm_transits wave transits
    // (the start-up wave would trip the drop rule at a tiny peak), then on to final failure.
    // The stop rules read strains from the start of that load.
    detail::StrainOrigin<M> origin;
    auto offset = origin.value;
    protocol::Monitor rel = last;
    rel.strain = [raw = last.strain, offset] { return raw() - *offset; };
    rel.steps_to = [steps_per_strain](double target, double) { return target * steps_per_strain; };
    const double arm = std::min(opt.arm_transits * opt.strain_per_transit, 0.25 * max_strain);
    std::vector<protocol::Stage<M>> stages;
    if (opt.path == path_a) {
        protocol::StopRule to_tau{.target_strain = detail::default_max_strain(shear), .target_stress = opt.target};
        // Estimated at the drive's full speed: the edges' own estimate reads their speed when
        // the stage begins, which the soft start has just set to v / ramp (at 63 um and 3.33e-5
        // per transit that refused the stage as needing 1e10 steps, and paced its records ramp x too sparse).
        protocol::Monitor shear_monitor = edges.shear_monitor();
        shear_monitor.steps_to = [steps_per_strain](double target, double) { return target * steps_per_strain; };
        stages.push_back({"shear", shear_monitor, to_tau, [&](M&) { edges.drive_shear(v); }});
    }
    if (opt.path == path_b) {
        protocol::StopRule to_sigma{.target_stress = opt.target,
                                    .max_steps = static_cast<std::int64_t>(2.0 * max_strain * steps_per_strain) + 1,
                                    .record_every = pace};
        stages.push_back({"compress", platens->monitor(), to_sigma, {}});
    }
    // One soft-started drive per stage that starts one; the shear of path_a's first stage too.
    const auto soft = static_cast<std::int64_t>(opt.soft_start_transits * opt.strain_per_transit * steps_per_strain);
    std::function<void(double)> drive_last;
    switch (opt.path) {
        // The edges' normal is driven while they shear (paper 4.3): free, the edge couple would
        // turn the RVE instead of shearing it. Path B leaves it free: its platens hold x.
        case shear: drive_last = [&](double s) { edges.drive_shear(s), hold_edges_normal(); }; break;
        case path_b: drive_last = [&](double s) { edges.drive_shear(s); }; break;
        case compression: drive_last = [&](double s) { platens->set_wall_speed(s); }; break;
        default: drive_last = [&](double s) { edges.drive_normal(sign * s); }; break;
    }
    if (shear_driven) drive_last = [&](double s) { edges.drive_shear(s); };  // the ray servo moves the normal
    SoftStart<M> start_last(drive_last, v, soft), start_shear([&](double s) { edges.drive_shear(s), hold_edges_normal(); }, v, soft);
    if (opt.path == path_a) stages.front().begin = [&](M&) { start_shear.start(); };
    stages.push_back({"ramp", rel, {.target_strain = arm, .record_every = pace}, [&, offset, raw = last.strain](M&) {
                          *offset = raw();
                          if (opt.path == path_a) edges.hold_shear();
                          if (ray_servo) ray_servo->start();
                          start_last.start();
                      }});
    stages.push_back({to_string(opt.path), rel,
                      {.target_strain = max_strain, .stop_fraction = 1.0 - opt.final_drop,
                       // held forces fling the freed edge discs once the RVE has parted: stop at once
                       .post_peak_records = opt.path == path_a ? 1 : 3, .record_every = pace},
                      {}});

    std::vector<protocol::Loading<M>*> loadings{&start_shear, &start_last, &normal_servo, &edges};
    if (platens) loadings.push_back(platens.get());
    if (ray_servo) loadings.push_back(ray_servo.get());
    loadings.push_back(&stress_columns);
    loadings.push_back(&origin);
    DamageColumns<M> damage(model);  // counts along the curve (Figs 21-22 per record), from the load's start
    loadings.push_back(&damage);
    protocol::LoadTestOptions lo{.label = label, .records_per_stage = opt.records, .step_limit = opt.step_limit,
                                 .csv = opt.csv, .on_progress = opt.on_progress,
                                 .checkpoint = load_checkpoint(opt.checkpoint),
                                 .settings = {{"strain_per_transit", opt.strain_per_transit},
                                              {"dt_factor", opt.dt_factor},
                                              {"boundary_velocity_m_s", r.boundary_velocity},
                                              {"target_Pa", opt.target},
                                              {"max_strain", max_strain},
                                              {"final_drop", opt.final_drop},
                                              {"damping", opt.damping}}};
    const std::int64_t step0 = model.step_count();
    const std::size_t event0 = model.events().size();
    auto run = protocol::run_load_test(model, lo, loadings, stages);

    r.records = std::move(run.records);
    r.stages = std::move(run.stages);
    r.warnings.insert(r.warnings.end(), run.warnings.begin(), run.warnings.end());
    r.steps = run.steps;
    r.dt = run.dt;
    r.resumed_from_step = run.resumed_from_step;
    r.interrupted = run.interrupted;
    if (r.interrupted) return r;
    read_biaxial_stages(r, opt, {.label = label, .sign = sign, .shear_driven = shear_driven,
                                 .strain_column = last.strain_column, .stress_column = last.stress_column,
                                 .strain_offset = *offset, .max_strain = max_strain, .step0 = step0});

    const auto& ev = model.events().events();
    const std::span<const PairEvent<2>> mine(ev.data() + event0, ev.size() - event0);
    r.at_peak = count_damage<M>(mine, r.peak_step);
    r.at_end = count_damage<M>(mine);
    const auto cracks = crack_positions<M>(mine);
    r.band_events = cracks.size();
    if (cracks.size() >= 3)
        r.band = measure::crack_angle(cracks, {}, {.band_width = opt.band_width > 0.0 ? opt.band_width : 2.0 * mean_radius});
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

}  // namespace crackle::experiment
