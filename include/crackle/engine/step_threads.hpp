#pragma once
// How many threads each step of a model runs on: the count it was given (fixed) or, with
// ThreadUse::fastest, the governor's choice among that count, its halves and one, timed around
// each step (engine/thread_governor.hpp). The threaded step is bit-identical to the serial one,
// so the choice changes the run time, never a result.
#include "crackle/core/error.hpp"
#include "crackle/engine/thread_governor.hpp"

#include <chrono>

namespace crackle {

class StepThreads {
public:
    void set_count(int n) {
        if (n < 1) throw_invalid("threads", n, "must be >= 1");
        count_ = n;
    }
    void set_use(ThreadUse use, ThreadGovernorSettings settings = {}) {
        use_ = use;
        governor_ = ThreadGovernor(settings);
    }
    int count() const { return count_; }
    ThreadUse use() const { return use_; }
    const ThreadGovernor& governor() const { return governor_; }

    // Runs step_on(threads) for one step on the count this step gets.
    template <class StepOn>
    void run(StepOn&& step_on) {
        if (use_ != ThreadUse::fastest || count_ == 1) {
            step_on(count_);
            return;
        }
        const int t = governor_.threads_for_next_step(count_);
        const auto start = std::chrono::steady_clock::now();
        step_on(t);
        governor_.step_took(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }

private:
    int count_ = 1;
    ThreadUse use_ = default_thread_use();
    ThreadGovernor governor_;
};

}  // namespace crackle
