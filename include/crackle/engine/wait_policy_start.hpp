#pragma once
// Sets the OpenMP wait policy for the machine as a program starts: the examples' run_main and
// the benches call ensure_wait_policy before any thread exists.
#include "crackle/engine/wait_policy.hpp"

#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace crackle {

// libgomp reads OMP_WAIT_POLICY and GOMP_SPINCOUNT once, when it is loaded, and its default
// (300k spins) collapses two threads on a busy machine, while passive waiting (no spin) costs
// an idle machine most of its second thread (docs/reliability.md). So unless the user chose,
// this measures how busy the cores are for 0.1 s, sets the policy for a run of `threads`
// (wait_policy_for) and re-executes the program once; call it before any OpenMP region. The
// variable it sets is also the guard against a second exec (and child processes inherit it).
// Returns only when no re-exec was needed or it failed (the run then goes on as it is).
// The process's own command line (/proc/self/cmdline) is what gets re-executed, not an argv
// the caller may have rebuilt (a sweep case parses one without its hidden case flag).
inline void ensure_wait_policy(int threads) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    std::vector<std::string> words;
    for (std::string w; std::getline(in, w, '\0');) words.push_back(w);
    if (words.empty()) return;
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const double busy = busy_cores();
    const unsigned hw = std::thread::hardware_concurrency();
    const auto policy = busy < 0.0 ? WaitPolicy{"OMP_WAIT_POLICY", "passive"}
                                   : wait_policy_for(busy, hw > 0 ? static_cast<int>(hw) : 1, threads);
    if (setenv(policy.variable, policy.value, 1) != 0) return;
    execv("/proc/self/exe", argv.data());
}

// The policy this process runs with, for reports.
inline std::string wait_policy_in_effect() {
    if (const char* v = std::getenv("OMP_WAIT_POLICY")) return std::string("OMP_WAIT_POLICY=") + v;
    if (const char* v = std::getenv("GOMP_SPINCOUNT")) return std::string("GOMP_SPINCOUNT=") + v;
    return "libgomp's default (300k spins)";
}

}  // namespace crackle
