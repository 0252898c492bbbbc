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

// Refuses options and stages that cannot run, by name, before anything moves.
template <class M>
void validate_load_test(const M& model, const LoadTestOptions& opt, const std::vector<Stage<M>>& stages) {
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
}

namespace detail {
// One run of the loop: the state a checkpoint holds (with the model and the records), and the
// steps of a stage: begin, step until a stop rule, finish.
template <class M>
class LoadTestRun {
public:
    LoadTestRun(M& model, const LoadTestOptions& opt, const std::vector<Loading<M>*>& loadings,
                const std::vector<Stage<M>>& stages)
        : model_(model), opt_(opt), ck_(opt.checkpoint), loadings_(loadings), stages_(stages),
          staged_(stages.size() > 1), step0_(model.step_count()), time0_(model.time()), removals0_(removals(model)) {
        // The step as the options set it, before a resume restores the checkpoint's: another dt
        // factor or another stiffness behind the critical step shows here.
        settings_.push_back({"dt_s", model.dt()});
    }

    LoadTestResult run() {
        bool resuming = false;
        if (!ck_.resume_from.empty()) resume(), resuming = true;
        if (!resuming) res_.complete = true;
        for (; stage_index_ < stages_.size(); ++stage_index_) {
            const bool resumed_here = std::exchange(resuming, false);  // its begin already ran
            if (!resumed_here) begin_stage();
            if (run_stage(resumed_here)) break;
        }
        res_.simulated_time = model_.time() - time0_;
        res_.dt = model_.dt();
        res_.critical_dt = model_.time_step_report().critical;
        return std::move(res_);
    }

private:
    // Where the loop stands in a stage: with the model and the records, what a checkpoint holds.
    struct Position {
        std::int64_t s = 0, every = 0, limit = 0, shown = 0;
        int below = 0;
        StageResult sr;
    };

    void save() {
        io::ByteWriter out;
        out.tag("load_test/4");  // 2: stage results carry the per-step peak; 3: run settings; 4: loadings' named states
        out.put(opt_.label);
        out.put(static_cast<std::uint64_t>(settings_.size()));
        for (const auto& s : settings_) out.put(s.name), out.put(s.value);
        out.put(static_cast<std::uint64_t>(stages_.size()));
        for (const auto& st : stages_) out.put(st.name);
        out.put(step0_), out.put(time0_), out.put(removals0_), out.put(static_cast<std::uint64_t>(stage_index_));
        out.put(at_.s), out.put(at_.every), out.put(at_.limit), out.put(at_.shown), out.put(at_.below);
        put_stage(out, at_.sr);
        out.put(res_.steps), out.put(res_.complete), out.put(res_.warnings);
        out.put(static_cast<std::uint64_t>(res_.stages.size()));
        for (const auto& r : res_.stages) put_stage(out, r);
        put_records(out, res_.records);
        for (const auto* l : loadings_) out.tag("loading"), l->save_state(out);
        model_.save_state(out);
        io::write_checkpoint(ck_.file, out);
        ++res_.checkpoints_written;
    }

    void resume() {
        auto in = io::read_checkpoint(ck_.resume_from);
        const auto refuse = [&](std::string_view what) {
            throw io::CheckpointError(fmt::format("{}: {}; resume with the options the run started with", in.source(), what));
        };
        in.expect_tag("load_test/4");
        if (const auto l = in.take<std::string>(); l != opt_.label) refuse(fmt::format("written by load test '{}'", l));
        check_settings(in, settings_, refuse);
        if (in.take<std::uint64_t>() != stages_.size()) refuse("another number of stages");
        for (const auto& st : stages_)
            if (in.take<std::string>() != st.name) refuse(fmt::format("stage '{}' is not where it was", st.name));
        in.get(step0_), in.get(time0_), in.get(removals0_);
        stage_index_ = static_cast<std::size_t>(in.take<std::uint64_t>());
        if (stage_index_ >= stages_.size()) refuse("its stage index is out of range");
        in.get(at_.s), in.get(at_.every), in.get(at_.limit), in.get(at_.shown), in.get(at_.below);
        get_stage(in, at_.sr);
        in.get(res_.steps), in.get(res_.complete), in.get(res_.warnings);
        res_.stages.resize(static_cast<std::size_t>(in.take<std::uint64_t>()));
        for (auto& r : res_.stages) get_stage(in, r);
        get_records(in, res_.records);
        for (auto* l : loadings_) in.expect_tag("loading"), l->restore_state(in);
        model_.restore_state(in);
        in.expect_end();
        if (res_.records.empty() || at_.every < 1) refuse("no records or no record cadence in it");
        if (!opt_.csv.empty()) {  // the file may hold rows past the checkpoint: write it again
            csv_.emplace(opt_.csv, res_.records.names(), columns_that_may_be_empty);
            for (std::size_t i = 0; i < res_.records.size(); ++i) csv_->row(std::span<const double>(res_.records.row(i)));
        }
        res_.resumed_from_step = model_.step_count();
    }

    void take() {
        auto& table = res_.records;
        auto row = table.new_row();
        row.add("step", static_cast<double>(model_.step_count() - step0_));
        row.add("time_s", model_.time() - time0_);
        if (staged_) row.add("stage", static_cast<double>(stage_index_));
        for (const auto* l : loadings_) l->columns(model_, row);
        const double ke = measure::kinetic_energy(model_), se = measure::strain_energy(model_);
        row.add("kinetic_J", ke);
        row.add("strain_J", se);
        row.add("kinetic_over_strain", se > 0.0 ? ke / se : (ke > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
        row.add("broken_pairs", static_cast<double>(removals(model_) - removals0_));
        const bool first = table.empty();
        table.append(std::move(row));
        if (first && !opt_.csv.empty()) csv_.emplace(opt_.csv, table.names(), columns_that_may_be_empty);
        if (csv_) csv_->row(std::span<const double>(table.back()));
    }

    // A stage's begin, its step estimate, record cadence and step limit.
    void begin_stage() {
        const auto& st = stages_[stage_index_];
        const auto& rule = st.stop;
        const bool has_strain_target = std::isfinite(rule.target_strain);
        if (st.begin) st.begin(model_);
        at_ = Position{};
        at_.sr.name = st.name;
        if (has_strain_target && st.monitor.steps_to)
            at_.sr.estimated_steps = checked_steps(st.monitor.steps_to(rule.target_strain, model_.dt()), opt_.step_limit,
                                                   opt_.label, st.name);
        at_.every = rule.record_every > 0 ? rule.record_every
                    : opt_.record_every > 0 ? opt_.record_every
                    : at_.sr.estimated_steps > 0 ? std::max<std::int64_t>(1, at_.sr.estimated_steps / opt_.records_per_stage)
                                                 : 0;
        if (at_.every == 0)
            throw InvalidArgument(fmt::format("{}: stage '{}' has no strain target to pace its records by; set "
                                              "stop.record_every or options.record_every", opt_.label, st.name));
        at_.limit = rule.max_steps > 0 ? rule.max_steps
                    : has_strain_target ? std::numeric_limits<std::int64_t>::max()
                                        : static_cast<std::int64_t>(opt_.step_limit);
        at_.shown = std::min(at_.sr.estimated_steps > 0 ? at_.sr.estimated_steps : at_.limit, at_.limit);
    }

    void report(const Stage<M>& st, bool finished, StopReason why) const {
        if (!opt_.on_progress) return;
        LoadProgress lp;
        lp.label = opt_.label;
        lp.stage = st.name;
        lp.estimated_steps = at_.shown;
        lp.step = at_.s;
        lp.strain = st.monitor.strain();
        lp.stress = st.monitor.stress();
        const auto& table = res_.records;
        lp.energy_ratio = table.at(table.size() - 1, "kinetic_over_strain");
        lp.broken_pairs = static_cast<std::size_t>(table.at(table.size() - 1, "broken_pairs"));
        lp.finished = finished;
        lp.stop = why;
        opt_.on_progress(lp);
    }

    void watch_step(const Stage<M>& st, double v) {  // every step: the strength is the largest stress carried
        auto& sr = at_.sr;
        if (v > sr.step_peak_stress)
            sr.step_peak_stress = v, sr.step_peak_step = model_.step_count() - step0_,
            sr.step_peak_strain = st.monitor.strain();
    }
    // At a record: its peak, and the post-peak count against it. (Below the record peak is
    // below the per-step one too; the stop stays where it was before the per-step watch.)
    void watch_record(const StopRule& rule, double v) {
        auto& sr = at_.sr;
        const std::size_t row = res_.records.size() - 1;
        if (row == sr.first_record || v > sr.peak_stress) sr.peak_stress = v, sr.peak_record = row;
        at_.below = (rule.stop_fraction > 0.0 && sr.peak_stress > 0.0 && v < rule.stop_fraction * sr.peak_stress)
                        ? at_.below + 1 : 0;
    }

    // Steps the stage until a stop rule or a stop request; true when the run was interrupted.
    bool run_stage(bool resumed_here) {
        const auto& st = stages_[stage_index_];
        const auto& rule = st.stop;
        const bool has_strain_target = std::isfinite(rule.target_strain);
        const bool has_stress_target = std::isfinite(rule.target_stress);
        auto& sr = at_.sr;
        if (!resumed_here) {
            if (stage_index_ == 0) take();
            sr.first_record = res_.records.size() - 1;
            const double v = st.monitor.stress();
            watch_step(st, v), watch_record(rule, v);
        }
        bool interrupted = false;
        for (;;) {
            for (auto* l : loadings_) l->before_step(model_);
            model_.step();
            ++at_.s;
            const double v = st.monitor.stress();
            watch_step(st, v);
            const bool at_target = has_strain_target && st.monitor.strain() >= rule.target_strain;
            const bool at_stress = has_stress_target && v >= rule.target_stress;
            const bool at_limit = at_.s >= at_.limit;
            if (at_.s % at_.every == 0 || at_target || at_stress || at_limit) {
                take();
                watch_record(rule, v);
                report(st, false, StopReason::max_steps);
            }
            if (at_.below >= rule.post_peak_records) { sr.stop = StopReason::post_peak; break; }
            if (at_target) { sr.stop = StopReason::target_strain; break; }
            if (at_stress) { sr.stop = StopReason::target_stress; break; }
            if (at_limit) { sr.stop = StopReason::max_steps; break; }
            if (ck_.stop_flag != nullptr && *ck_.stop_flag != 0) { interrupted = true; break; }
            if (ck_.every > 0 && model_.step_count() % ck_.every == 0) save();
        }
        finish_stage(st, interrupted);
        return interrupted;
    }

    void finish_stage(const Stage<M>& st, bool interrupted) {
        auto& sr = at_.sr;
        const std::int64_t s = at_.s;
        if (interrupted) {
            if (!ck_.file.empty()) save();
            sr.stop = StopReason::max_steps;
            res_.interrupted = true;
            res_.warnings.push_back(fmt::format("[{}] stage '{}' interrupted after {} steps (model step {}){}", opt_.label,
                                                st.name, s, model_.step_count(),
                                                ck_.file.empty() ? std::string()
                                                                 : fmt::format("; state saved in {}", ck_.file.string())));
        }
        report(st, true, sr.stop);
        sr.steps = s;
        sr.last_record = res_.records.size() - 1;
        sr.target_reached = sr.stop != StopReason::max_steps;
        if (!sr.target_reached) {
            res_.complete = false;
            if (!interrupted)
                res_.warnings.push_back(fmt::format("[{}] stage '{}' stopped at its step limit ({} steps) before "
                                                    "reaching its target", opt_.label, st.name, s));
        }
        res_.steps += s;
        res_.stages.push_back(sr);
    }

    M& model_;
    const LoadTestOptions& opt_;
    const CheckpointOptions& ck_;
    const std::vector<Loading<M>*>& loadings_;
    const std::vector<Stage<M>>& stages_;
    std::vector<RunSetting> settings_ = opt_.settings;
    const bool staged_;
    std::int64_t step0_;
    double time0_;
    std::uint64_t removals0_;
    std::size_t stage_index_ = 0;
    Position at_;
    LoadTestResult res_;
    std::optional<io::CsvWriter> csv_;
};
}  // namespace detail

template <class M>
LoadTestResult run_load_test(M& model, const LoadTestOptions& opt, const std::vector<Loading<M>*>& loadings,
                             const std::vector<Stage<M>>& stages) {
    const auto t_start = std::chrono::steady_clock::now();
    validate_load_test(model, opt, stages);
    auto res = detail::LoadTestRun<M>(model, opt, loadings, stages).run();
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return res;
}

}  // namespace crackle::protocol
