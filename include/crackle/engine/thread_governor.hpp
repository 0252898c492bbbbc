#pragma once
// How many of a model's threads its steps use, chosen while the run goes on by timing them.
//
// libgomp fixes its wait policy when it is loaded (engine/wait_policy.hpp), so a policy chosen
// at start can be wrong later: a run that chose spinning on idle cores collapses when the
// machine fills up (2 threads at 0.25 x one thread, docs/reliability.md), and a run that chose
// passive at a busy instant pays a futex wake-up per barrier on idle cores (0.5 x one thread,
// docs/benchmarks.md, "Two threads"). The threaded step is bit-identical to the serial one
// (tests/test_core_lattice.cpp), so the count can change at any step without changing a
// result: the governor times short windows of steps on each candidate count (the maximum,
// halved down to one), keeps the fastest, re-times after a hold that starts at
// `first_hold_s` and doubles up to `hold_s` while the choice stays the same (so a choice
// spoilt by a moment's noise is not kept for long), and at once when the chosen count's steps
// get much slower than when it was chosen.
#include "crackle/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace crackle {

// fixed: every step on the model's thread count (tests, benches, reproducible timings).
// fastest: the governor's choice among the model's count, its halves and one.
enum class ThreadUse { fixed, fastest };

// The process-wide default a new Model starts with: fixed, unless a program (the examples'
// run_main) says otherwise before it builds its models.
inline ThreadUse& default_thread_use() {
    static ThreadUse use = ThreadUse::fixed;
    return use;
}

struct ThreadGovernorSettings {
    double window_s = 0.05;      // a candidate's timing window: at least this long ...
    std::int64_t window_steps = 8;  // ... and this many steps (after one untimed step)
    double first_hold_s = 0.25;  // the first hold, and the hold after the choice changed ...
    double hold_s = 5.0;         // ... doubling up to this one while it stays the same
    double slowdown = 1.3;       // re-time at once when a held window is this much slower per step
    double prefer_fewer = 1.05;  // more threads must be this much faster to be chosen
};

class ThreadGovernor {
public:
    explicit ThreadGovernor(ThreadGovernorSettings s = {}) : settings_(s) {
        require_non_negative("thread governor window_s", s.window_s);
        if (s.window_steps < 1) throw_invalid("thread governor window_steps", static_cast<double>(s.window_steps), "must be >= 1");
        require_non_negative("thread governor first_hold_s", s.first_hold_s);
        require_non_negative("thread governor hold_s", s.hold_s);
        if (!(s.slowdown >= 1.0) || !std::isfinite(s.slowdown)) throw_invalid("thread governor slowdown", s.slowdown, "must be a finite number >= 1");
        if (!(s.prefer_fewer >= 1.0) || !std::isfinite(s.prefer_fewer))
            throw_invalid("thread governor prefer_fewer", s.prefer_fewer, "must be a finite number >= 1");
    }

    // The count to use for the next step, out of `max_threads`.
    int threads_for_next_step(int max_threads) {
        if (max_threads != max_threads_) start(max_threads);
        return phase_ == Phase::timing ? candidates_[candidate_] : chosen_;
    }
    // The step just taken (with the count returned before it) took `seconds` of wall time.
    void step_took(double seconds) {
        if (max_threads_ <= 1) return;
        if (skip_next_) {  // the first step on a new count pays for starting it
            skip_next_ = false;
            return;
        }
        window_time_ += seconds;
        ++window_steps_;
        if (window_time_ < settings_.window_s || window_steps_ < settings_.window_steps) return;
        const double per_step = window_time_ / static_cast<double>(window_steps_);
        held_time_ += window_time_;
        window_time_ = 0.0;
        window_steps_ = 0;
        if (phase_ == Phase::timing) return timed(per_step);
        if (per_step > settings_.slowdown * chosen_per_step_ || held_time_ >= hold_) retime();
    }

    int chosen() const { return chosen_; }
    // Decisions so far (a count chosen after timing the candidates), for reports.
    std::int64_t decisions() const { return decisions_; }
    // Seconds per step each candidate took in the last timing (largest count first).
    const std::vector<double>& last_timing() const { return per_step_; }
    const std::vector<int>& candidates() const { return candidates_; }

private:
    enum class Phase { timing, holding };

    void start(int max_threads) {
        max_threads_ = max_threads;
        candidates_.clear();
        for (int t = max_threads; t > 1; t /= 2) candidates_.push_back(t);
        candidates_.push_back(1);
        chosen_ = max_threads;
        retime();
    }
    void retime() {
        phase_ = Phase::timing;
        candidate_ = 0;
        per_step_.assign(candidates_.size(), 0.0);
        begin_window();
    }
    void begin_window() {
        window_time_ = 0.0;
        window_steps_ = 0;
        held_time_ = 0.0;
        skip_next_ = true;
    }
    void timed(double per_step) {
        per_step_[candidate_] = per_step;
        if (++candidate_ < candidates_.size()) return begin_window();
        // The fewest threads within prefer_fewer of the fastest.
        const double best = *std::min_element(per_step_.begin(), per_step_.end());
        std::size_t pick = candidates_.size() - 1;
        while (per_step_[pick] > settings_.prefer_fewer * best) --pick;
        const bool same = candidates_[pick] == candidates_.back();  // the last timed count runs on
        hold_ = decisions_ > 0 && candidates_[pick] == chosen_ ? std::min(2.0 * hold_, settings_.hold_s)
                                                               : std::min(settings_.first_hold_s, settings_.hold_s);
        chosen_ = candidates_[pick];
        chosen_per_step_ = per_step_[pick];
        ++decisions_;
        phase_ = Phase::holding;
        begin_window();
        skip_next_ = !same;
    }

    ThreadGovernorSettings settings_;
    std::vector<int> candidates_;     // largest first, 1 last
    std::vector<double> per_step_;
    std::size_t candidate_ = 0;
    int max_threads_ = 0;
    int chosen_ = 1;
    double chosen_per_step_ = 0.0;
    double hold_ = 0.0;
    double window_time_ = 0.0;
    double held_time_ = 0.0;
    std::int64_t window_steps_ = 0;
    std::int64_t decisions_ = 0;
    bool skip_next_ = true;
    Phase phase_ = Phase::timing;
};

}  // namespace crackle
