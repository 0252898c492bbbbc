#pragma once
// What every RVE test to failure shares (the transverse tests, the loading paths), written
// once: the scale that sets its rate (mean density and wave speed of the discs), the packing
// walls' release or its restored start state, the load test's outcome, the damage since the
// load began, and the numbers all of them report (RveTestRun, the base of their results).
#include "crackle/damage.hpp"
#include "crackle/experiment/start_state.hpp"
#include "crackle/experiment/wall_release.hpp"
#include "crackle/protocol/load_test_parts.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string_view>
#include <utility>
#include <string>
#include <vector>

namespace crackle::experiment {

// Of the nominal discs (masses before any density scaling): rho, c = sqrt(E_ref / rho), and
// the radius of the mean disc area (the default crack band width is two of them).
struct RveScale {
    double mean_density = 0.0, wave_speed = 0.0, mean_radius = 0.0;
};

template <class M>
RveScale rve_scale(const M& model, double wave_modulus) {
    const auto& p = model.particles();
    double mass = 0.0, area = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) mass += p.mass[i], area += std::numbers::pi * p.radius[i] * p.radius[i];
    RveScale s;
    s.mean_density = mass / (area * Ball<2>::thickness);
    s.wave_speed = std::sqrt(wave_modulus / s.mean_density);
    s.mean_radius = area > 0 ? std::sqrt(area / (std::numbers::pi * static_cast<double>(p.size()))) : 0.0;
    return s;
}

// The numbers every RVE test reports beside its own.
struct RveTestRun {
    protocol::RecordTable records;  // the load test's, with each loading's columns
    std::vector<std::string> warnings;
    DamageCounts at_peak, at_end;   // since the load began
    std::size_t removed_walls = 0, particles = 0;
    long release_steps = 0, relax_steps = 0;
    std::size_t release_events = 0;  // pair events while the packing walls were released (not counted)
    double mean_density = 0.0, wave_speed = 0.0, loaded_length = 0.0;
    double strain_rate = 0.0, boundary_velocity = 0.0;  // 1/s; m/s of each platen or edge
    double dt = 0.0, critical_dt = 0.0, wall_seconds = 0.0;
    std::int64_t steps = 0, peak_step = 0;  // peak_step: the model's step at the strength
    bool interrupted = false;               // stopped by checkpoint.stop_flag: records so far, no strength
    std::int64_t resumed_from_step = -1;    // the model step the load resumed from; -1: not resumed
};

// The packing walls released (or the released state restored from the start checkpoint), the
// report in r.
template <class M>
void release_or_restore(M& model, const protocol::CheckpointOptions& ck, const std::string& label,
                        std::string_view kind, const WallRelease& release, RveTestRun& r) {
    const auto prep = prepare_or_restore(model, ck, label, kind, [&] { return release_packing_walls(model, release, label); });
    r.removed_walls = prep.walls, r.release_events = prep.events;
    r.release_steps = prep.release_steps, r.relax_steps = prep.relax_steps;
    r.warnings = prep.warnings;
}

// The load test's outcome into r: its records, warnings, steps and time step.
inline void take_load_run(RveTestRun& r, protocol::LoadTestResult& run) {
    r.records = std::move(run.records);
    r.warnings.insert(r.warnings.end(), run.warnings.begin(), run.warnings.end());
    r.steps = run.steps;
    r.dt = run.dt;
    r.resumed_from_step = run.resumed_from_step;
    r.interrupted = run.interrupted;
}

// The model's events from `first` on (those of the load).
template <class M>
std::span<const PairEvent<2>> events_since(const M& model, std::size_t first) {
    const auto& ev = model.events().events();
    return {ev.data() + first, ev.size() - first};
}

}  // namespace crackle::experiment
