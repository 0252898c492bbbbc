#pragma once
// Transverse compression and transverse shear of a fibre RVE to final failure (paper 4.2-4.3,
// Figs 10-16), one runner for both:
//  - compression: two frictionless platens along y (Platens), lateral sides free;
//  - shear: the particles of the left and right edges driven tangentially (along y) at constant
//    velocity, in opposite directions, top and bottom free. Their x is velocity-driven, never
//    free (paper 4.3: with x free the block rotates rigidly and G reads ~8x low): with
//    `pure_shear` (default) at the speed that keeps sigma22 at 0 (NormalServo, as the
//    envelope's C2), else held fixed - the paper's boundary, where the shear band's dilatancy
//    is confined and loads sigma22 in compression (30 um RVE #1: docs/rve_experiments.md).
//    sigma22 is the sigma22_Pa column (= edge_normal_stress_Pa) and the result's sigma22_at_peak.
// The RVE's packing walls (make_rve keeps them) would confine it: they back away slowly until
// they touch nothing, are removed, and the RVE is relaxed to rest before loading; the result
// says how many were removed and how many damage events the release caused (see
// docs/rve_experiments.md: at the packing's default porosity the locked-in stress is ~60 MPa).
//
// Loading rate as strain per wave transit: c = sqrt(wave_modulus / rho), rho the particles'
// mean density (nominal masses over disc area), transit time L / c over the loaded length L
// (platen gap; edge separation), strain rate = strain_per_transit / (L / c); each platen or
// edge moves at rate x L / 2; with `adaptive` set it starts faster and drops to this rate at the
// first damage (experiment/rate_control.hpp). Time step dt = dt_factor x critical; above 0.8 x critical the
// masses of the limiting particles are scaled up to fit (density scaling, quasi-static only).
//
// Each record carries the loading's columns and the damage counts since the start
// (DamageColumns). The run stops when the stress has stayed final_drop below its peak for
// three records (final failure), or at max_strain (not failed: a warning, complete = false).
// Crack bands (measure/crack_angle.hpp) from the crack events (matrix cracks, debonds, fibre
// breaks; not yields) up to the peak and up to the end. Angle convention: compression:
// `inclination_deg` is the band's angle to the plane normal to the loading axis, which is the
// band normal's angle from the loading axis, folded into [0, 90] (the paper's 53 deg, Eq 26's
// 45 + phi/2 = 56.5 deg); shear: the band direction counterclockwise from +x, in [0, 180).
// Checkpoints (`checkpoint`): the state after the release is kept once, the load test's every
// `every` steps (experiment/start_state.hpp); a resumed run ends with the same records and
// numbers as one never stopped. A stop request ends the run with `interrupted` and no metrics.
#include "crackle/damage.hpp"
#include "crackle/experiment/biaxial_loadings.hpp"
#include "crackle/experiment/crack_band.hpp"
#include "crackle/experiment/curve_metrics.hpp"
#include "crackle/experiment/damage_hold.hpp"
#include "crackle/experiment/damage_columns.hpp"
#include "crackle/experiment/rate_control.hpp"
#include "crackle/experiment/rve_test_run.hpp"
#include "crackle/experiment/start_state.hpp"
#include "crackle/experiment/wall_release.hpp"
#include "crackle/experiment/strain_triggers.hpp"
#include "crackle/protocol/load_test.hpp"
#include "crackle/protocol/loading/edges.hpp"
#include "crackle/protocol/loading/platens.hpp"

#include <fmt/format.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace crackle::experiment {

enum class TransverseKind : std::uint8_t { compression, shear };
constexpr const char* to_string(TransverseKind k) { return k == TransverseKind::compression ? "compression" : "shear"; }

// The loading each kind converges at (docs/rve_experiments.md, sessions 7 and 14).
// Compression: 1.11e-5 per transit on true masses (dt 0.8 x critical, the largest step without
// density scaling). At 63 um the scaled masses of dt 1 read high as the rate falls (RVE #1: 88.81
// against 85.12 MPa at 1.11e-5) and the old 3.33e-5 at dt 1 read 2.1-8.1 % above 1.11e-5 on true
// masses (RVEs #1-#4); 30 um RVE #1 reads 0.58 % above 3x slower at half the step.
// Shear: 1.11e-5 at dt 1 (30 um RVE #1, strength watched at every step: 1.1 % below 3x slower;
// the step moves it 0.1 %; 63 um RVE #1 reads 7.63 MPa with scaled masses and 7.626 on true ones).
constexpr double default_strain_per_transit(TransverseKind) { return 1.11e-5; }
constexpr double default_dt_factor(TransverseKind k) { return k == TransverseKind::shear ? 1.0 : 0.8; }

template <class M>
struct TransverseTest {
    using Callback = typename StrainTriggers<M>::Callback;
    TransverseKind kind = TransverseKind::compression;
    double strain_per_transit = 0.0;   // 0: default_strain_per_transit(kind)
    double loading_rate() const { return strain_per_transit > 0.0 ? strain_per_transit : default_strain_per_transit(kind); }
    AdaptiveRate adaptive{};           // fast while elastic (experiment/rate_control.hpp); off by default
    DamageHoldOptions hold{};          // stop the boundary while pairs break (experiment/damage_hold.hpp)
    double dt_factor = 0.0;            // dt = dt_factor x critical (density scaling above 0.8); 0: default_dt_factor(kind)
    double time_step_factor() const { return dt_factor > 0.0 ? dt_factor : default_dt_factor(kind); }
    double damping = 0.7;              // local damping alpha
    double wave_modulus = 16e9;        // Pa, E_ref of the wave speed (about the lamina's E2)
    double final_drop = 0.2;           // final failure: this far below the peak
    double arm_strain = 2e-3;          // no failure is detected before this strain
    double max_strain = 0.0;           // give up here; 0: 0.05 compression, 0.08 shear
    std::vector<double> maps_at{};     // strains at which on_map is called (once each)
    std::vector<double> frames_at{};   // strains at which on_frame is called
    Callback on_map{}, on_frame{};
    std::function<void(const M&)> on_start{};  // after the packing walls are gone, before the load
    protocol::ElasticWindow window{0.05, 0.3};  // of the peak stress, for E or G
    double quasi_static_threshold = 1e-2;       // kinetic / strain energy allowed in the window
    double release_per_transit = 1e-4;          // packing walls back away at this rate (same c)
    double relax_ratio = 1e-3;                  // after the walls are removed
    long relax_max_steps = 20000;
    std::int64_t records = 600;  // up to the default max_strain: the same strain step at any max_strain
    double step_limit = 5e8;
    double band_width = 0.0;                    // m, of the crack band; 0: two mean radii
    std::filesystem::path csv{};                // the record table as it is written
    std::string label{};                        // default: the kind
    protocol::ProgressCallback on_progress{};
    // Shear: sigma22 servoed to 0 by the edges' normal speed (pure shear); false: x fixed.
    bool pure_shear = true;
    double normal_servo_transits = 0.5;  // the servo's time constant in wave transits (as biaxial's)
    protocol::CheckpointOptions checkpoint{};  // empty file: none
    typename StrainTriggers<M>::Restored on_frame_restored{};  // resume: each frame the run had written
};

// The shared numbers (records, warnings, damage counts, the release, the rate and the time
// step): RveTestRun (rve_test_run.hpp).
struct TransverseResult : RveTestRun {
    TransverseKind kind = TransverseKind::compression;
    CurveColumns columns;
    CurveMetrics curve;  // strength, strain_at_peak, failure_strain, modulus (E or G)
    bool failed = false;          // final failure reached
    bool target_reached = false;  // stopped by failure or max_strain, not the step limit
    bool complete = false;        // failed and target_reached
    bool quasi_static = false;    // kinetic energy small in the modulus window
    CrackBand band_at_peak, band_at_end;
    std::vector<Trigger> maps;
    std::size_t first_event = 0;  // the model's first event of the test (events before: assembly, release)
    double transit_time = 0.0;
    double fast_velocity = 0.0;   // m/s while elastic; 0: constant rate
    RateSwitch rate_switch;
    DamageHoldState hold;
    double max_mass_factor = 1.0;
    bool density_scaled = false;
    double sigma22_at_peak = 0.0;  // Pa, shear: the edges' normal stress at the peak record (tension +)
};

namespace detail {
inline void validate(const auto& o) {
    require_non_negative("strain_per_transit (0: the kind's default)", o.strain_per_transit);
    if (o.dt_factor != 0.0) require_in_range("dt_factor (0: the kind's default)", o.dt_factor, 1e-3, 10.0);
    require_in_range("damping", o.damping, 0.0, 1.0);
    require_positive("wave_modulus (Pa)", o.wave_modulus);
    require_positive("release_per_transit", o.release_per_transit);
    validate(o.adaptive);
    validate(o.hold);
    if (o.hold.enabled && o.adaptive.enabled(o.loading_rate()))
        throw InvalidArgument("transverse test: the adaptive rate and the damage hold are exclusive; set one");
    require_in_range("final_drop", o.final_drop, 1e-3, 0.999);
    require_non_negative("arm_strain", o.arm_strain);
    require_non_negative("max_strain", o.max_strain);
    require_non_negative("band_width (m)", o.band_width);
    require_positive("normal_servo_transits", o.normal_servo_transits);
    if (o.records < 10) throw_invalid("records", static_cast<double>(o.records), "must be >= 10");
    protocol::validate(o.window, "transverse test");
}

}  // namespace detail

namespace detail {
// The boundary of one transverse test and the probes on it; built once the release is done.
template <class M>
struct TransverseRig {
    std::unique_ptr<protocol::Platens<M>> platens;  // compression
    std::unique_ptr<protocol::Edges<M>> edges;      // shear
    std::unique_ptr<NormalServo<M>> servo;          // shear with pure_shear
    std::unique_ptr<StressColumns<M>> stress_columns;
    protocol::Monitor monitor;

    void set_speed(double v) {
        if (platens) platens->set_wall_speed(v);
        else edges->drive_shear(v);
    }
};

template <class M>
void build_boundary(M& model, const TransverseTest<M>& opt, TransverseResult& r, TransverseRig<M>& rig) {
    if (opt.kind == TransverseKind::compression) {
        protocol::PlatenOptions po;
        po.axis = 1;
        po.wall_velocity = 0.0;  // set once the gap is known
        po.label = "platens";
        rig.platens = std::make_unique<protocol::Platens<M>>(model, po);
        r.loaded_length = rig.platens->initial_gap();
    } else {
        rig.edges = std::make_unique<protocol::Edges<M>>(model);
        r.loaded_length = rig.edges->separation();
        rig.edges->drive_normal(0.0);  // never free; the servo takes it over when pure_shear
    }
    r.transit_time = r.loaded_length / r.wave_speed;
    r.strain_rate = opt.loading_rate() / r.transit_time;
    r.boundary_velocity = 0.5 * r.strain_rate * r.loaded_length;
    const bool adaptive = opt.adaptive.enabled(opt.loading_rate());
    if (adaptive) r.fast_velocity = r.boundary_velocity * opt.adaptive.fast_per_transit / opt.loading_rate();
    rig.set_speed(r.boundary_velocity);
    // Shear: the sigma22 and tau23 columns, and the normal servo, capped at twice the fastest
    // drive (biaxial's servo_speed_factor default).
    if (rig.edges) {
        rig.stress_columns = std::make_unique<StressColumns<M>>([&e = *rig.edges] { return e.normal_stress(); },
                                                                [&e = *rig.edges] { return e.shear_stress(); });
        if (opt.pure_shear) {
            rig.servo = std::make_unique<NormalServo<M>>(*rig.edges, 0.0, opt.wave_modulus,
                                                         opt.normal_servo_transits * r.transit_time,
                                                         2.0 * std::max(r.boundary_velocity, r.fast_velocity));
            rig.servo->start();
        }
    }
    rig.monitor = rig.platens ? rig.platens->monitor() : rig.edges->shear_monitor();
    // Records and the step estimate are paced at the speed the run starts with (the fast one
    // when adaptive: records then come denser in strain once the rate drops).
    const double length = r.loaded_length, v = adaptive ? r.fast_velocity : r.boundary_velocity;
    rig.monitor.steps_to = [length, v](double target, double dt) { return target * length / (2.0 * v * dt); };
    r.columns = rig.platens ? CurveColumns{"platen_strain", "stress_Pa", "axial_strain", "lateral_strain"}
                            : CurveColumns{"edge_shear_strain", "edge_shear_stress_Pa", "edge_shear_strain"};
}

template <class M>
protocol::LoadTestOptions transverse_load_options(const TransverseTest<M>& opt, const std::string& label,
                                                  const TransverseResult& r, double max_strain,
                                                  const protocol::Monitor& monitor) {
    protocol::LoadTestOptions lo;
    lo.label = label;
    const double default_max_strain = opt.kind == TransverseKind::compression ? 0.05 : 0.08;
    lo.records_per_stage = std::max<std::int64_t>(10, std::llround(static_cast<double>(opt.records) * max_strain / default_max_strain));
    lo.step_limit = opt.step_limit;
    lo.csv = opt.csv;
    // Progress shows the boundary's stress, not the stop rule's (zero before arm_strain).
    if (opt.on_progress)
        lo.on_progress = [&monitor, cb = opt.on_progress](const protocol::LoadProgress& p) {
            auto shown = p;
            shown.stress = monitor.stress();
            cb(shown);
        };
    lo.checkpoint = load_checkpoint(opt.checkpoint);
    lo.settings = {{"strain_per_transit", opt.loading_rate()},
                   {"dt_factor", opt.time_step_factor()},
                   {"boundary_velocity_m_s", r.boundary_velocity},
                   {"max_strain", max_strain},
                   {"final_drop", opt.final_drop},
                   {"damping", opt.damping}};
    return lo;
}

// The curve's metrics, the peak, the damage and the crack bands, from the finished load.
template <class M>
void read_transverse(const M& model, const TransverseTest<M>& opt, const std::string& label,
                     const protocol::StageResult& stage, std::size_t first_event, double arm, double max_strain,
                     double band_width, std::int64_t step0, TransverseResult& r) {
    const bool comp = opt.kind == TransverseKind::compression;
    r.density_scaled = model.time_step_report().density_scaled;
    r.max_mass_factor = model.time_step_report().max_mass_factor;
    const StepPeak watched{stage.step_peak_stress, static_cast<double>(stage.step_peak_step), stage.step_peak_strain};
    r.curve = curve_metrics(r.records, r.columns, opt.final_drop, opt.window, opt.quasi_static_threshold, arm, &watched);
    r.failed = r.curve.failed;
    r.complete = r.failed && r.target_reached;
    r.quasi_static = r.curve.window.quasi_static;
    if (!r.failed)
        r.warnings.push_back(fmt::format("[{}] final failure ({} % below the peak) not reached by strain {}", label,
                                         100.0 * opt.final_drop, max_strain));
    if (!r.quasi_static)
        r.warnings.push_back(fmt::format("[{}] the modulus window is not quasi-static (kinetic/strain energy up to {:.3g} "
                                         "> {:.3g}, {} records): load slower", label, r.curve.window.max_energy_ratio,
                                         opt.quasi_static_threshold, r.curve.window.rows.size()));
    r.peak_step = step0 + static_cast<std::int64_t>(r.curve.strength == watched.stress
                                                        ? watched.step : r.records.at(r.curve.peak_record, "step"));
    if (!comp) r.sigma22_at_peak = r.records.at(r.curve.peak_record, "sigma22_Pa");
    const auto mine = events_since(model, first_event);
    r.at_peak = count_damage<M>(mine, r.peak_step);
    r.at_end = count_damage<M>(mine);
    measure::CrackAngleOptions co;
    co.band_width = band_width;
    r.band_at_peak = crack_band<M>(mine, r.peak_step, co, comp);
    r.band_at_end = crack_band<M>(mine, all_steps, co, comp);
    r.first_event = first_event;
}
}  // namespace detail

template <class M>
TransverseResult run_transverse_test(M& model, const TransverseTest<M>& opt) {
    static_assert(M::dim == 2, "run_transverse_test: 2D RVEs");
    static_assert(std::is_same_v<decltype(model.integrator().damping), damping::Local>,
                  "run_transverse_test: the integrator's damping must be damping::Local");
    detail::validate(opt);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string label = opt.label.empty() ? std::string(to_string(opt.kind)) : opt.label;
    const double max_strain = opt.max_strain > 0.0 ? opt.max_strain : opt.kind == TransverseKind::compression ? 0.05 : 0.08;
    TransverseResult r;
    r.kind = opt.kind;
    r.particles = model.particles().size();
    const auto scale = rve_scale(model, opt.wave_modulus);
    r.mean_density = scale.mean_density, r.wave_speed = scale.wave_speed;

    // Own the boundary: the packing walls back away slowly until free, go, and the RVE rests.
    model.integrator().damping = damping::Local(opt.damping);
    release_or_restore(model, opt.checkpoint, label, to_string(opt.kind),
                       {.speed = 0.5 * opt.release_per_transit * r.wave_speed, .per_transit = opt.release_per_transit,
                        .relax_ratio = opt.relax_ratio, .relax_max_steps = opt.relax_max_steps},
                       r);
    detail::TransverseRig<M> rig;
    detail::build_boundary(model, opt, r, rig);
    const auto& monitor = rig.monitor;
    r.critical_dt = model.critical_time_step().dt;
    model.set_time_step(opt.time_step_factor() * r.critical_dt, {0.8, true});

    DamageColumns<M> damage(model);
    StrainTriggers<M> maps(opt.maps_at, monitor.strain, opt.on_map, "maps_at strain");
    StrainTriggers<M> frames(opt.frames_at, monitor.strain, opt.on_frame, "frames_at strain", opt.on_frame_restored);
    std::vector<protocol::Loading<M>*> loadings{
        rig.platens ? static_cast<protocol::Loading<M>*>(rig.platens.get()) : rig.edges.get(), &damage, &maps, &frames};
    if (rig.servo) loadings.push_back(rig.servo.get());
    if (rig.stress_columns) loadings.push_back(rig.stress_columns.get());
    const double arm = std::min(opt.arm_strain, 0.5 * max_strain);
    auto set_speed = [&rig](double v) { rig.set_speed(v); };
    std::unique_ptr<RateControl<M>> rate;
    if (opt.adaptive.enabled(opt.loading_rate())) {
        rate = std::make_unique<RateControl<M>>(model, opt.adaptive, r.boundary_velocity, r.fast_velocity, set_speed,
                                                monitor.strain, arm);
        loadings.push_back(rate.get());
    }
    std::unique_ptr<DamageHold<M>> hold;
    if (opt.hold.enabled) {
        hold = std::make_unique<DamageHold<M>>(model, opt.hold, r.boundary_velocity, r.transit_time / model.dt(), set_speed);
        loadings.push_back(hold.get());
    }
    if (opt.on_start) opt.on_start(model);
    // The stop rule sees no stress before arm_strain: the reaction spike of the boundary's
    // sudden start would otherwise pass for a peak that the curve then "drops" from.
    auto stop_monitor = monitor;
    stop_monitor.stress = [m = monitor, arm] { return m.strain() < arm ? 0.0 : m.stress(); };
    protocol::Stage<M> st{.name = to_string(opt.kind), .monitor = stop_monitor,
                          .stop = {.target_strain = max_strain, .stop_fraction = 1.0 - opt.final_drop}};
    const std::int64_t step0 = model.step_count();
    auto run = protocol::run_load_test(model, detail::transverse_load_options(opt, label, r, max_strain, monitor),
                                       loadings, {st});
    take_load_run(r, run);
    r.target_reached = run.complete;
    if (r.interrupted) return r;
    detail::read_transverse(model, opt, label, run.stages.back(), damage.first_event(), arm, max_strain,
                            opt.band_width > 0.0 ? opt.band_width : 2.0 * scale.mean_radius, step0, r);
    r.maps = maps.triggers();
    if (rate) r.rate_switch = rate->state();
    if (hold) {
        r.hold = hold->state();
        if (r.hold.forced_resumes > 0)
            r.warnings.push_back(fmt::format("[{}] {} of {} damage holds ended by max_hold_transits ({}) while pairs "
                                             "still broke: not quasi-static there", label, r.hold.forced_resumes,
                                             r.hold.holds, opt.hold.max_hold_transits));
    }
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

}  // namespace crackle::experiment
