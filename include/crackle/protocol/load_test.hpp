#pragma once
// One run loop for every load test. A test is a set of loadings (each drives part of the
// boundary and contributes named record columns) and a sequence of stages (each names the
// strain and stress its stop rule watches). The loop owns the record cadence, the CSV, the
// progress callback, the stop rules and the common columns (energies, broken pairs); the
// elastic-window fit runs on the records afterwards (load_test_common.hpp).
//
//   Platens<M> platens(model, {...});
//   Stage<M> s{.name = "compress", .monitor = platens.monitor(), .stop = {.target_strain = 0.02}};
//   auto r = run_load_test(model, options, {&platens}, {s});   // r.records, r.stages, r.warnings
//
// Stop rules, checked after every step: the monitor's strain reaches target_strain; its
// stress reaches target_stress; (at records) the stress has stayed below stop_fraction x
// its peak for post_peak_records records in a row; max_steps. The peak is watched at every
// step (StageResult::step_peak_*), not only at records. A stage with a strain target
// has its step count estimated up front and refused when the estimate exceeds
// options.step_limit; a stage without one runs at most max_steps (or step_limit) steps.
// Nothing is printed: progress goes to options.on_progress, problems to result.warnings.
// The parts (Loading, Monitor, StopRule, Stage, options, results): load_test_parts.hpp.
#include "crackle/core/error.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/protocol/load_test_parts.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace crackle::protocol {

namespace detail {
// Record columns the CSV may leave empty: kinetic over strain energy is infinite while nothing
// is strained yet (the first record of a run that starts moving). Any other non-finite record
// is refused by the writer (io/csv.hpp).
inline const std::vector<std::string> columns_that_may_be_empty{"kinetic_over_strain"};
// ceil(estimate) as int64, refused (with the estimate) beyond the limit or when not finite.
inline std::int64_t checked_steps(double estimate, double limit, std::string_view label, std::string_view stage) {
    if (!(estimate <= limit))
        throw InvalidArgument(fmt::format("{}: stage '{}' would need about {:.3g} steps to its target strain, over the "
                                          "limit of {:.3g} (options.step_limit): load faster, lower the target, or "
                                          "raise the limit",
                                          label, stage, estimate, limit));
    return static_cast<std::int64_t>(std::ceil(estimate - 1e-9));
}
template <class M>
std::size_t removals(const M& m) {
    if constexpr (M::has_events) return m.events().removals();
    else return 0;
}

}  // namespace detail

template <class M>
LoadTestResult run_load_test(M& model, const LoadTestOptions& opt, const std::vector<Loading<M>*>& loadings,
                             const std::vector<Stage<M>>& stages) {
    const auto t_start = std::chrono::steady_clock::now();
    if (stages.empty()) throw InvalidArgument(fmt::format("{}: a load test needs at least one stage", opt.label));
    if (opt.record_every < 0) throw_invalid("load test record_every", static_cast<double>(opt.record_every), "must be >= 0");
    if (opt.records_per_stage < 1)
        throw_invalid("load test records_per_stage", static_cast<double>(opt.records_per_stage), "must be >= 1");
    require_positive("load test step_limit", opt.step_limit);
    if (opt.step_limit > 9e18) throw_invalid("load test step_limit", opt.step_limit, "must fit int64 (<= 9e18)");
    for (const auto& s : stages) {
        if (!s.monitor.strain || !s.monitor.stress)
            throw InvalidArgument(fmt::format("{}: stage '{}' has no monitor strain or stress", opt.label, s.name));
        require_in_range(fmt::format("stage '{}' stop_fraction", s.name), s.stop.stop_fraction, 0.0, 1.0);
        if (s.stop.post_peak_records < 1) throw_invalid("stage post_peak_records", s.stop.post_peak_records, "must be >= 1");
        if (s.stop.max_steps < 0 || s.stop.record_every < 0)
            throw InvalidArgument(fmt::format("{}: stage '{}': max_steps and record_every must be >= 0", opt.label, s.name));
        if (std::isnan(s.stop.target_strain) || std::isnan(s.stop.target_stress))
            throw InvalidArgument(fmt::format("{}: stage '{}': a NaN target", opt.label, s.name));
    }
    if (!(model.dt() > 0.0))
        throw InvalidArgument(fmt::format("{}: no time step set; call set_time_step or use_critical_fraction after "
                                          "constructing the loadings (walls add stiffness)", opt.label));

    const auto& ck = opt.checkpoint;
    if (ck.every < 0) throw_invalid("checkpoint every (steps)", static_cast<double>(ck.every), "must be >= 0");
    if (ck.every > 0 && ck.file.empty())
        throw InvalidArgument(fmt::format("{}: checkpoint every {} steps, but no checkpoint file", opt.label, ck.every));

    // The step as the options set it, before a resume restores the checkpoint's: another dt
    // factor or another stiffness behind the critical step shows here.
    auto settings = opt.settings;
    settings.push_back({"dt_s", model.dt()});

    LoadTestResult res;
    auto& table = res.records;
    const bool staged = stages.size() > 1;
    std::optional<io::CsvWriter> csv;
    std::int64_t step0 = model.step_count();
    double time0 = model.time();
    std::uint64_t removals0 = detail::removals(model);
    std::size_t stage_index = 0;
    // Where the loop stands in a stage: with the model and the records, what a checkpoint holds.
    struct Position {
        std::int64_t s = 0, every = 0, limit = 0, shown = 0;
        int below = 0;
        StageResult sr;
    } at;
    auto save = [&] {
        io::ByteWriter out;
        out.tag("load_test/3");  // 2: stage results carry the per-step peak; 3: run settings
        out.put(opt.label);
        out.put(static_cast<std::uint64_t>(settings.size()));
        for (const auto& s : settings) out.put(s.name), out.put(s.value);
        out.put(static_cast<std::uint64_t>(stages.size()));
        for (const auto& st : stages) out.put(st.name);
        out.put(step0), out.put(time0), out.put(removals0), out.put(static_cast<std::uint64_t>(stage_index));
        out.put(at.s), out.put(at.every), out.put(at.limit), out.put(at.shown), out.put(at.below);
        detail::put_stage(out, at.sr);
        out.put(res.steps), out.put(res.complete), out.put(res.warnings);
        out.put(static_cast<std::uint64_t>(res.stages.size()));
        for (const auto& r : res.stages) detail::put_stage(out, r);
        detail::put_records(out, table);
        for (const auto* l : loadings) out.put(l->saved_state());
        model.save_state(out);
        io::write_checkpoint(ck.file, out);
        ++res.checkpoints_written;
    };
    bool resuming = false;
    if (!ck.resume_from.empty()) {
        auto in = io::read_checkpoint(ck.resume_from);
        const auto refuse = [&](std::string_view what) {
            throw io::CheckpointError(
                fmt::format("{}: {}; resume with the options the run started with", in.source(), what));
        };
        in.expect_tag("load_test/3");
        if (const auto l = in.take<std::string>(); l != opt.label) refuse(fmt::format("written by load test '{}'", l));
        detail::check_settings(in, settings, refuse);
        if (in.take<std::uint64_t>() != stages.size()) refuse("another number of stages");
        for (const auto& st : stages)
            if (in.take<std::string>() != st.name) refuse(fmt::format("stage '{}' is not where it was", st.name));
        in.get(step0), in.get(time0), in.get(removals0);
        stage_index = static_cast<std::size_t>(in.take<std::uint64_t>());
        if (stage_index >= stages.size()) refuse("its stage index is out of range");
        in.get(at.s), in.get(at.every), in.get(at.limit), in.get(at.shown), in.get(at.below);
        detail::get_stage(in, at.sr);
        in.get(res.steps), in.get(res.complete), in.get(res.warnings);
        res.stages.resize(static_cast<std::size_t>(in.take<std::uint64_t>()));
        for (auto& r : res.stages) detail::get_stage(in, r);
        detail::get_records(in, table);
        for (auto* l : loadings) l->restore_saved_state(in.take<std::vector<double>>());
        model.restore_state(in);
        in.expect_end();
        if (table.empty() || at.every < 1) refuse("no records or no record cadence in it");
        if (!opt.csv.empty()) {  // the file may hold rows past the checkpoint: write it again
            csv.emplace(opt.csv, table.names(), detail::columns_that_may_be_empty);
            for (std::size_t i = 0; i < table.size(); ++i) csv->row(std::span<const double>(table.row(i)));
        }
        res.resumed_from_step = model.step_count();
        resuming = true;
    }
    auto take = [&] {
        auto row = table.new_row();
        row.add("step", static_cast<double>(model.step_count() - step0));
        row.add("time_s", model.time() - time0);
        if (staged) row.add("stage", static_cast<double>(stage_index));
        for (const auto* l : loadings) l->columns(model, row);
        const double ke = measure::kinetic_energy(model), se = measure::strain_energy(model);
        row.add("kinetic_J", ke);
        row.add("strain_J", se);
        row.add("kinetic_over_strain", se > 0.0 ? ke / se : (ke > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
        row.add("broken_pairs", static_cast<double>(detail::removals(model) - removals0));
        const bool first = table.empty();
        table.append(std::move(row));
        if (first && !opt.csv.empty()) csv.emplace(opt.csv, table.names(), detail::columns_that_may_be_empty);
        if (csv) csv->row(std::span<const double>(table.back()));
    };

    if (!resuming) res.complete = true;
    for (; stage_index < stages.size(); ++stage_index) {
        const auto& st = stages[stage_index];
        const auto& rule = st.stop;
        const bool resumed_here = std::exchange(resuming, false);  // its begin already ran
        const bool has_strain_target = std::isfinite(rule.target_strain);
        const bool has_stress_target = std::isfinite(rule.target_stress);
        if (!resumed_here) {
            if (st.begin) st.begin(model);
            at = Position{};
            at.sr.name = st.name;
            if (has_strain_target && st.monitor.steps_to)
                at.sr.estimated_steps = detail::checked_steps(st.monitor.steps_to(rule.target_strain, model.dt()),
                                                              opt.step_limit, opt.label, st.name);
            at.every = rule.record_every > 0 ? rule.record_every
                       : opt.record_every > 0 ? opt.record_every
                       : at.sr.estimated_steps > 0 ? std::max<std::int64_t>(1, at.sr.estimated_steps / opt.records_per_stage)
                                                   : 0;
            if (at.every == 0)
                throw InvalidArgument(fmt::format("{}: stage '{}' has no strain target to pace its records by; set "
                                                  "stop.record_every or options.record_every", opt.label, st.name));
            at.limit = rule.max_steps > 0 ? rule.max_steps
                       : has_strain_target ? std::numeric_limits<std::int64_t>::max()
                                           : static_cast<std::int64_t>(opt.step_limit);
            at.shown = std::min(at.sr.estimated_steps > 0 ? at.sr.estimated_steps : at.limit, at.limit);
        }
        auto& sr = at.sr;
        auto& s = at.s;
        auto& below = at.below;
        const std::int64_t every = at.every, limit = at.limit;

        LoadProgress lp;
        lp.label = opt.label;
        lp.stage = st.name;
        lp.estimated_steps = at.shown;
        auto report = [&](std::int64_t step, bool finished, StopReason why) {
            if (!opt.on_progress) return;
            lp.step = step;
            lp.strain = st.monitor.strain();
            lp.stress = st.monitor.stress();
            lp.energy_ratio = table.at(table.size() - 1, "kinetic_over_strain");
            lp.broken_pairs = static_cast<std::size_t>(table.at(table.size() - 1, "broken_pairs"));
            lp.finished = finished;
            lp.stop = why;
            opt.on_progress(lp);
        };

        auto watch_step = [&](double v) {  // every step: the strength is the largest stress carried
            if (v > sr.step_peak_stress)
                sr.step_peak_stress = v, sr.step_peak_step = model.step_count() - step0,
                sr.step_peak_strain = st.monitor.strain();
        };
        // At a record: its peak, and the post-peak count against it. (Below the record peak is
        // below the per-step one too; the stop stays where it was before the per-step watch.)
        auto watch = [&](double v) {
            const std::size_t row = table.size() - 1;
            if (row == sr.first_record || v > sr.peak_stress) sr.peak_stress = v, sr.peak_record = row;
            below = (rule.stop_fraction > 0.0 && sr.peak_stress > 0.0 && v < rule.stop_fraction * sr.peak_stress)
                        ? below + 1 : 0;
        };
        if (!resumed_here) {
            if (stage_index == 0) take();
            sr.first_record = table.size() - 1;
            const double v = st.monitor.stress();
            watch_step(v), watch(v);
        }
        bool interrupted = false;
        for (;;) {
            for (auto* l : loadings) l->before_step(model);
            model.step();
            ++s;
            const double v = st.monitor.stress();
            watch_step(v);
            const bool at_target = has_strain_target && st.monitor.strain() >= rule.target_strain;
            const bool at_stress = has_stress_target && v >= rule.target_stress;
            const bool at_limit = s >= limit;
            if (s % every == 0 || at_target || at_stress || at_limit) {
                take();
                watch(v);
                report(s, false, StopReason::max_steps);
            }
            if (below >= rule.post_peak_records) { sr.stop = StopReason::post_peak; break; }
            if (at_target) { sr.stop = StopReason::target_strain; break; }
            if (at_stress) { sr.stop = StopReason::target_stress; break; }
            if (at_limit) { sr.stop = StopReason::max_steps; break; }
            if (ck.stop_flag != nullptr && *ck.stop_flag != 0) { interrupted = true; break; }
            if (ck.every > 0 && model.step_count() % ck.every == 0) save();
        }
        if (interrupted) {
            if (!ck.file.empty()) save();
            sr.stop = StopReason::max_steps;
            res.interrupted = true;
            res.warnings.push_back(fmt::format("[{}] stage '{}' interrupted after {} steps (model step {}){}", opt.label,
                                               st.name, s, model.step_count(),
                                               ck.file.empty() ? std::string()
                                                               : fmt::format("; state saved in {}", ck.file.string())));
        }
        report(s, true, sr.stop);
        sr.steps = s;
        sr.last_record = table.size() - 1;
        sr.target_reached = sr.stop != StopReason::max_steps;
        if (!sr.target_reached) {
            res.complete = false;
            if (!interrupted)
                res.warnings.push_back(fmt::format("[{}] stage '{}' stopped at its step limit ({} steps) before "
                                                   "reaching its target", opt.label, st.name, s));
        }
        res.steps += s;
        res.stages.push_back(sr);
        if (interrupted) break;
    }
    res.simulated_time = model.time() - time0;
    res.dt = model.dt();
    res.critical_dt = model.time_step_report().critical;
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return res;
}

}  // namespace crackle::protocol
