#pragma once
// The thread tuning a program starts with, in one call, and its one opt-out. A reader can skip
// it: no result depends on it (the threaded step is bit-identical for any thread count), only
// the run time. Its two parts:
//  - the OpenMP wait policy for how busy the cores are (engine/wait_policy_start.hpp), fixed
//    before any thread exists by re-executing the program once: libgomp reads it only as it
//    loads, and its default collapses two threads on a busy machine (docs/reliability.md);
//  - the governor (engine/thread_governor.hpp): every model built afterwards steps on the
//    fastest of its thread count, its halves and one, re-timed as the machine's load changes.
// The opt-out: CRACKLE_THREAD_TUNING=off in the environment (or ThreadTuning::off): libgomp's
// policy as the environment sets it, and every step on the model's own count (ThreadUse::fixed),
// as library models, tests and benches run unless told.
//
//   int main() { crackle::start_thread_tuning(crackle::default_threads()); ... }   // examples' run_main
#include "crackle/engine/thread_governor.hpp"
#include "crackle/engine/threads.hpp"
#include "crackle/engine/wait_policy_start.hpp"

#include <cstdlib>
#include <string_view>

namespace crackle {

enum class ThreadTuning { on, off };

// off where CRACKLE_THREAD_TUNING is "off", "0" or "fixed"; on otherwise.
inline ThreadTuning thread_tuning_from_environment() {
    const char* env = std::getenv("CRACKLE_THREAD_TUNING");
    if (env == nullptr) return ThreadTuning::on;
    const std::string_view v(env);
    return v == "off" || v == "0" || v == "fixed" ? ThreadTuning::off : ThreadTuning::on;
}

// Call before any OpenMP region and before building models; `threads`: the most a model will use.
inline void start_thread_tuning(int threads, ThreadTuning tuning = thread_tuning_from_environment()) {
    if (tuning == ThreadTuning::off) {
        default_thread_use() = ThreadUse::fixed;
        return;
    }
    ensure_wait_policy(threads);
    default_thread_use() = ThreadUse::fastest;
}

}  // namespace crackle
