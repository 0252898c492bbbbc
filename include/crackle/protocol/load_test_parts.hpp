#pragma once
// What a load test is made of and what it returns: loadings (drive the boundary, add record
// columns), stages with their monitor and stop rule, options, progress reports and results.
// The loop that runs them is protocol/load_test.hpp.
#include "crackle/io/checkpoint.hpp"
#include "crackle/protocol/load_test_common.hpp"
#include "crackle/protocol/load_test_state.hpp"
#include "crackle/protocol/record_table.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::protocol {

// A boundary condition or a probe: drives (before each step) and reports (at each record).
template <class M>
class Loading {
public:
    virtual ~Loading() = default;
    virtual void before_step(M&) {}
    virtual void columns(const M& model, RecordRow& row) const = 0;
    // What the loading changes as it runs (not what its constructor derives from the scene),
    // for checkpoints: a named struct of its own, written and read whole (the load test frames
    // each loading's part, so one that reads more or less than it wrote is caught); nothing
    // when it changes nothing.
    virtual void save_state(io::ByteWriter&) const {}
    virtual void restore_state(io::ByteReader&) {}

protected:
    Loading() = default;
    Loading(const Loading&) = default;
    Loading& operator=(const Loading&) = default;
};

// What a stage's stop rule reads: a control strain and stress (each cheap enough to evaluate
// every step), the columns that hold them, and the step estimate to a strain target.
struct Monitor {
    std::function<double()> strain;
    std::function<double()> stress;
    std::function<double(double target_strain, double dt)> steps_to;  // may be empty: no estimate
    std::string strain_column, stress_column;
};

struct StopRule {
    double target_strain = std::numeric_limits<double>::infinity();  // of the monitor; inf: none
    double target_stress = std::numeric_limits<double>::infinity();  // of the monitor; inf: none
    double stop_fraction = 0.0;  // stop below this x peak stress ...; 0 never
    int post_peak_records = 3;   // ... for this many records in a row
    std::int64_t max_steps = 0;  // 0: the estimate to target_strain, or options.step_limit
    std::int64_t record_every = 0;  // 0: options.record_every, else about options.records_per_stage
};

template <class M>
struct Stage {
    std::string name;
    Monitor monitor;
    StopRule stop;
    std::function<void(M&)> begin{};  // changes the drives at the start (e.g. hold forces, start shearing)
};

struct LoadProgress {
    std::string_view label, stage;
    std::int64_t step = 0;             // in this stage
    std::int64_t estimated_steps = 0;  // of this stage; 0 unknown
    double strain = 0.0, stress = 0.0, energy_ratio = 0.0;
    std::size_t broken_pairs = 0;
    bool finished = false;  // the stage's last report
    StopReason stop = StopReason::max_steps;  // when finished
};
using ProgressCallback = std::function<void(const LoadProgress&)>;

// A number that defines a run beyond the model's state (the loading rate, the time step's
// factor, the stop targets). Each checkpoint keeps them, and a resume whose numbers differ is
// refused: a build with other defaults must not continue an old run at a new rate. The load
// test adds dt_s, the step the model has before the checkpoint's is restored.
struct RunSetting {
    std::string name;
    double value = 0.0;
};

struct LoadTestOptions {
    std::string label = "load_test";
    std::int64_t record_every = 0;        // steps between records; 0: per stage, see StopRule
    std::int64_t records_per_stage = 400;  // records aimed at up to a stage's strain target
    double step_limit = 1e9;               // largest step count a stage may need or run
    std::filesystem::path csv{};           // written as the run goes; empty: no file
    ProgressCallback on_progress{};
    CheckpointOptions checkpoint{};
    std::vector<RunSetting> settings{};  // checked on resume, see RunSetting
};

struct StageResult {
    std::string name;
    StopReason stop = StopReason::max_steps;
    bool target_reached = false;  // false: stopped by the step limit
    std::int64_t steps = 0, estimated_steps = 0;
    std::size_t first_record = 0, last_record = 0, peak_record = 0;  // rows of the table
    double peak_stress = 0.0;  // of the monitor, the largest on a record
    // The largest monitor stress at any step of the stage, records or not (>= peak_stress), with
    // the step (as the "step" column: since the test began) and the monitor's strain there.
    // Records are paced for the curve (a 63 um shear stage: 0.016 % strain apart), and the
    // boundary stress of a cracking RVE rises and falls within far less: the largest record
    // missed the peak by 4 % on a 30 um RVE in shear.
    double step_peak_stress = -std::numeric_limits<double>::infinity();
    std::int64_t step_peak_step = 0;
    double step_peak_strain = 0.0;
};

struct LoadTestResult {
    RecordTable records;  // columns: step, time_s, [stage], each loading's, kinetic_J, strain_J, kinetic_over_strain, broken_pairs
    std::vector<StageResult> stages;
    std::vector<std::string> warnings;
    bool complete = false;  // every stage reached its target
    std::int64_t steps = 0;
    double simulated_time = 0.0, wall_seconds = 0.0, dt = 0.0, critical_dt = 0.0;
    std::int64_t resumed_from_step = -1;  // the model's step count at the checkpoint resumed from; -1: fresh
    std::int64_t checkpoints_written = 0;
    bool interrupted = false;  // stopped by a stop request; the last checkpoint holds the state
};

}  // namespace crackle::protocol
