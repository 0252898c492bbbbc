#pragma once
// The OpenMP wait policy that keeps a two-thread step fast both on an idle machine and on a
// busy one (engine/wait_policy_start.hpp sets it before any thread exists;
// engine/thread_governor.hpp makes up for it going wrong later).
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace crackle {

// libgomp waits at each of a threaded step's barriers by spinning, then sleeping on a futex
// (GOMP_SPINCOUNT spins; OMP_WAIT_POLICY=passive: none). Which wins depends on the machine
// (docs/reliability.md, measured on the 2-core development VM, full composition):
//   idle:   short spins keep 2 threads at 1.5-1.8x one thread from 1,000 discs up; passive
//           pays a futex wake-up per barrier (tens of us here) and runs 2 threads at 0.15-1.05x
//           one thread (576 to 16,384 discs);
//   busy:   spinning threads wait for a descheduled partner; passive is the only policy whose
//           second thread never costs several times its worth.
// So: spin briefly when the cores the run will use are idle as it starts, else passive.
struct WaitPolicy {
    const char* variable;  // the environment variable to set
    const char* value;
};
inline WaitPolicy wait_policy_for(double busy_cores, int cores, int threads) {
    // 1e4 spins: 1e3 already gave 1.57x at 2,304 discs idle, 1e4 1.76x at 16,384
    if (threads <= 1 || busy_cores + threads <= cores + 0.5) return {"GOMP_SPINCOUNT", "10000"};
    return {"OMP_WAIT_POLICY", "passive"};
}

// Cores kept busy (by anything) over `window`, from /proc/stat; negative where it cannot be read.
inline double busy_cores(std::chrono::milliseconds window = std::chrono::milliseconds(100)) {
    const auto sample = [](double& busy, double& total) {
        std::ifstream in("/proc/stat");
        std::string line;
        if (!std::getline(in, line) || line.rfind("cpu ", 0) != 0) return false;
        std::istringstream s(line.substr(4));
        double v[10] = {};
        int n = 0;
        while (n < 10 && s >> v[n]) ++n;
        if (n < 4) return false;
        total = 0.0;
        for (int k = 0; k < n; ++k) total += v[k];
        const double idle = v[3] + (n > 4 ? v[4] : 0.0);  // idle + iowait
        busy = total - idle;
        return true;
    };
    double b0 = 0, t0 = 0, b1 = 0, t1 = 0;
    if (!sample(b0, t0)) return -1.0;
    std::this_thread::sleep_for(window);
    if (!sample(b1, t1) || !(t1 > t0)) return -1.0;
    const unsigned hw = std::thread::hardware_concurrency();
    return (b1 - b0) / (t1 - t0) * (hw > 0 ? hw : 1);
}

}  // namespace crackle
