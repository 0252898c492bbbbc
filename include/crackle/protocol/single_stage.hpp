#pragma once
// What a one-stage load test (uniaxial compression, direct shear) does around the pipeline:
// its options become LoadTestOptions and one Stage, the options every such test has are
// checked alike, the elastic window is fitted, and the part of the result they all report
// (stop, counts, times, window, warnings) is filled in one place.
//
// The options are read by field name (record_every, target_strain, window_lo, ...), so each
// test keeps its own flat options aggregate and its callers' designated initialisers.
#include "crackle/core/error.hpp"
#include "crackle/io/json.hpp"
#include "crackle/protocol/load_test.hpp"
#include "crackle/protocol/load_test_common.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace crackle::protocol {

// The common part of a one-stage test's result.
struct SingleStageReport {
    ElasticWindowBasis window_basis = ElasticWindowBasis::automatic;  // the one used
    double window_strain_lo = 0.0, window_strain_hi = 0.0;            // strains of the records used
    std::size_t window_records = 0;
    double max_energy_ratio = std::numeric_limits<double>::quiet_NaN();  // in the window
    double quasi_static_threshold = 0.0;
    bool quasi_static = false;  // false: loaded too fast (or no window to judge it by)
    StopReason stop = StopReason::target_strain;
    std::int64_t steps = 0;
    double simulated_time = 0.0;  // s
    double wall_seconds = 0.0;    // s of computer time in run()
    double dt = 0.0;              // s, at the end of the run
    double critical_dt = 0.0;     // s, of the unscaled masses
    std::size_t particles = 0, interior_particles = 0, broken_pairs = 0;
    std::vector<std::string> warnings;  // loaded too fast, no window, stopped at max_steps
    bool target_reached = false;        // false: stopped by max_steps
    std::int64_t resumed_from_step = -1;  // -1: a fresh run (load_test.hpp)
    bool interrupted = false;             // stopped by a signal; its checkpoint holds the state
};

// The columns every record of the pipeline has (load_test.hpp); a test's record adds its own.
struct LoadRecord {
    std::int64_t step = 0;         // steps since the test started
    double time = 0.0;             // s since the test started
    double kinetic_energy = 0.0;   // J (per unit thickness in 2D)
    double strain_energy = 0.0;    // J, pairs and wall contacts
    double energy_ratio = 0.0;     // kinetic / strain (infinity while nothing is strained)
    std::size_t broken_pairs = 0;  // pairs removed since the start
    double fit_residual = 0.0;     // m, rms misfit of the interior affine fit (non-affine motion)
};

// A test's own record fields and the columns they come from.
template <class Record>
using RecordColumn = std::pair<const char*, double Record::*>;

// Every row of the table as a Record: the common columns, then the test's own.
template <class Record>
std::vector<Record> read_records(const RecordTable& t, std::initializer_list<RecordColumn<Record>> own) {
    std::vector<Record> out(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
        auto& r = out[i];
        r.step = static_cast<std::int64_t>(t.at(i, "step"));
        r.time = t.at(i, "time_s");
        r.kinetic_energy = t.at(i, "kinetic_J");
        r.strain_energy = t.at(i, "strain_J");
        r.energy_ratio = t.at(i, "kinetic_over_strain");
        r.broken_pairs = static_cast<std::size_t>(t.at(i, "broken_pairs"));
        r.fit_residual = t.at(i, "fit_residual_m");
        for (const auto& [column, field] : own) r.*field = t.at(i, column);
    }
    return out;
}

// The checks every one-stage test's options need; `what` prefixes the parameter names.
template <class Opt>
void validate_single_stage(const Opt& o, std::string_view what) {
    auto name = [&](std::string_view field) { return fmt::format("{} {}", what, field); };
    if (!(o.target_strain > 0.0 && o.target_strain < 1.0))
        throw_invalid(name("target_strain"), o.target_strain, "must lie in (0, 1)");
    require_in_range(name("stop_fraction"), o.stop_fraction, 0.0, 1.0);
    if (o.post_peak_records < 1) throw_invalid(name("post_peak_records"), o.post_peak_records, "must be >= 1");
    validate(ElasticWindow{o.window_lo, o.window_hi, o.window_basis}, what);
    if (o.record_every < 0) throw_invalid(name("record_every"), static_cast<double>(o.record_every), "must be >= 0");
    if (o.max_steps < 0) throw_invalid(name("max_steps"), static_cast<double>(o.max_steps), "must be >= 0");
    require_positive(name("quasi_static_threshold"), o.quasi_static_threshold);
}

// One run of the pipeline and its elastic window.
struct SingleStageRun {
    LoadTestResult load_test;
    WindowSelection window;
    const StageResult& stage() const { return load_test.stages.front(); }
    const RecordTable& records() const { return load_test.records; }
};

// Runs `loading` as one stage named `stage` to the options' stop rules, then selects the
// elastic window of stress against `strain_column` (the monitor's columns name the stress).
template <class M, class Opt>
SingleStageRun run_single_stage(M& model, Loading<M>& loading, Monitor monitor, const Opt& o, std::string stage,
                                std::string_view strain_column) {
    LoadTestOptions lo;
    lo.label = o.label;
    lo.record_every = o.record_every;
    lo.step_limit = o.step_limit;
    lo.csv = o.csv;
    if (o.progress) lo.on_progress = o.on_progress;
    if constexpr (requires { o.checkpoint; }) lo.checkpoint = o.checkpoint;
    lo.settings = {{"target_strain", o.target_strain}, {"stop_fraction", o.stop_fraction}};
    if constexpr (requires { o.wall_velocity; }) lo.settings.push_back({"wall_velocity_m_s", o.wall_velocity});
    if constexpr (requires { o.boundary_velocity; }) lo.settings.push_back({"boundary_velocity_m_s", o.boundary_velocity});
    if constexpr (requires { o.shear_rate; }) lo.settings.push_back({"shear_rate_per_s", o.shear_rate});
    const std::string stress_column = monitor.stress_column;
    Stage<M> st{std::move(stage), std::move(monitor),
                {.target_strain = o.target_strain, .stop_fraction = o.stop_fraction,
                 .post_peak_records = o.post_peak_records, .max_steps = o.max_steps}};
    SingleStageRun run{run_load_test(model, lo, {&loading}, {st}), {}};
    const auto& sr = run.stage();
    run.window = select_window(run.records(), sr.first_record, sr.peak_record, strain_column, stress_column,
                               "kinetic_over_strain", ElasticWindow{o.window_lo, o.window_hi, o.window_basis}, sr.stop,
                               o.quasi_static_threshold);
    return run;
}

// Fills the common part from the run. `no_modulus` ends the warning for a window of fewer
// than two records ("no G"); `with_inertia` the one for a run loaded too fast ("G includes
// inertia. Lower the shear rate (...).").
inline void fill_report(SingleStageReport& r, SingleStageRun& run, double quasi_static_threshold,
                        std::string_view label, std::string_view no_modulus, std::string_view with_inertia) {
    const auto& sr = run.stage();
    auto& lt = run.load_test;
    r.stop = sr.stop;
    r.target_reached = sr.target_reached;
    r.warnings = std::move(lt.warnings);
    r.steps = sr.steps;
    r.resumed_from_step = lt.resumed_from_step;
    r.interrupted = lt.interrupted;
    r.simulated_time = lt.simulated_time;
    r.dt = lt.dt;
    r.critical_dt = lt.critical_dt;
    r.wall_seconds = lt.wall_seconds;
    const auto& w = run.window;
    r.window_basis = w.basis;
    r.window_strain_lo = w.strain_lo;
    r.window_strain_hi = w.strain_hi;
    r.window_records = w.rows.size();
    r.max_energy_ratio = w.max_energy_ratio;
    r.quasi_static_threshold = quasi_static_threshold;
    r.quasi_static = w.quasi_static;
    if (r.window_records < 2)
        r.warnings.push_back(fmt::format("[{}] only {} record(s) in the elastic window: {}", label, r.window_records,
                                         no_modulus));
    else if (!r.quasi_static)
        r.warnings.push_back(fmt::format("[{}] loaded too fast: kinetic/strain energy ratio reached {:.3g} in the "
                                         "elastic window (threshold {:.3g}); {}",
                                         label, r.max_energy_ratio, r.quasi_static_threshold, with_inertia));
}

// The common part into a flat summary.json.
inline void add_to_summary(io::JsonSummary& s, const SingleStageReport& r) {
    s.set("window_basis", to_string(r.window_basis))
        .set("window_strain_lo", r.window_strain_lo)
        .set("window_strain_hi", r.window_strain_hi)
        .set("window_records", r.window_records)
        .set("max_energy_ratio", r.max_energy_ratio)
        .set("quasi_static_threshold", r.quasi_static_threshold)
        .set("quasi_static", r.quasi_static ? 1 : 0)
        .set("stop_reason", to_string(r.stop))
        .set("steps", r.steps)
        .set("resumed_from_step", r.resumed_from_step)
        .set("simulated_time_s", r.simulated_time)
        .set("wall_s", r.wall_seconds)
        .set("dt_s", r.dt)
        .set("critical_dt_s", r.critical_dt)
        .set("particles", r.particles)
        .set("interior_particles", r.interior_particles)
        .set("broken_pairs", r.broken_pairs)
        .set("target_reached", r.target_reached ? 1 : 0)
        .set("warnings", r.warnings.size());
}

}  // namespace crackle::protocol
