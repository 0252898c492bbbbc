#pragma once
// What run_load_test (load_test.hpp) keeps in a checkpoint besides the model: the options
// that ask for checkpoints, and the records and stage results as bytes (io/checkpoint.hpp).
#include "crackle/io/checkpoint.hpp"
#include "crackle/protocol/record_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace crackle::protocol {

// Checkpoints (io/checkpoint.hpp): every `every` steps of the model's step count, and a last
// one when *stop_flag turns non-zero (a signal handler sets it), after which the run returns
// with interrupted = true. resume_from continues a run from its checkpoint: the caller builds
// the scene and the loadings exactly as at the start, and the checkpoint replaces their state.
struct CheckpointOptions {
    std::int64_t every = 0;            // steps; 0: only on a stop request
    std::filesystem::path file{};      // written atomically; empty: no checkpoints
    std::filesystem::path resume_from{};  // empty: a fresh run
    const volatile std::sig_atomic_t* stop_flag = nullptr;
};

namespace detail {

template <class Out, class StageResult>
void put_stage(Out& out, const StageResult& r) {
    out.put(r.name), out.put(r.stop), out.put(r.target_reached), out.put(r.steps), out.put(r.estimated_steps);
    for (const std::size_t v : {r.first_record, r.last_record, r.peak_record}) out.put(static_cast<std::uint64_t>(v));
    out.put(r.peak_stress), out.put(r.step_peak_stress), out.put(r.step_peak_step), out.put(r.step_peak_strain);
}
template <class In, class StageResult>
void get_stage(In& in, StageResult& r) {
    in.get(r.name), in.get(r.stop), in.get(r.target_reached), in.get(r.steps), in.get(r.estimated_steps);
    for (std::size_t* v : {&r.first_record, &r.last_record, &r.peak_record})
        *v = static_cast<std::size_t>(in.template take<std::uint64_t>());
    in.get(r.peak_stress), in.get(r.step_peak_stress), in.get(r.step_peak_step), in.get(r.step_peak_strain);
}
template <class Out>
void put_records(Out& out, const RecordTable& t) {
    out.put(t.names());
    out.put(static_cast<std::uint64_t>(t.size()));
    for (std::size_t i = 0; i < t.size(); ++i) out.put(t.row(i));
}
template <class In>
void get_records(In& in, RecordTable& t) {
    const auto names = in.template take<std::vector<std::string>>();
    const auto rows = in.template take<std::uint64_t>();
    for (std::uint64_t i = 0; i < rows; ++i) {
        const auto values = in.template take<std::vector<double>>();
        if (values.size() != names.size())
            throw io::CheckpointError(fmt::format("{}: a record row of {} values under {} columns", in.source(),
                                                  values.size(), names.size()));
        auto row = t.new_row();
        for (std::size_t k = 0; k < values.size(); ++k) row.add(names[k], values[k]);
        t.append(std::move(row));
    }
}
// The run settings a checkpoint was written with against the ones of the run resuming it:
// the same names (in any order) and the same values, bit for bit (both are computed the
// same way from the same options), or `refuse` is called with what differs.
template <class In, class Settings, class Refuse>
void check_settings(In& in, const Settings& now, const Refuse& refuse) {
    const auto n = in.template take<std::uint64_t>();
    std::vector<std::string> names;
    for (std::uint64_t k = 0; k < n; ++k) {
        const auto name = in.template take<std::string>();
        const auto value = in.template take<double>();
        names.push_back(name);
        const auto it = std::find_if(now.begin(), now.end(), [&](const auto& s) { return s.name == name; });
        if (it == now.end()) refuse(fmt::format("it was written with setting {} = {}, which this run does not have", name, value));
        else if (!(it->value == value) && !(std::isnan(it->value) && std::isnan(value)))
            refuse(fmt::format("{} was {} when the run started and is {} now", name, value, it->value));
    }
    for (const auto& s : now)
        if (std::find(names.begin(), names.end(), s.name) == names.end())
            refuse(fmt::format("setting {} = {} is not in it (written by an older build?)", s.name, s.value));
}
}  // namespace detail
}  // namespace crackle::protocol
