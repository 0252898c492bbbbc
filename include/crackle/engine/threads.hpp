#pragma once
// How many threads a run uses by default, and the OpenMP wait policy that keeps a
// two-thread step fast on a busy machine.
#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <string_view>
#include <thread>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crackle {

// OMP_NUM_THREADS if it is a whole number >= 1 (alone or the first of a list, "4,2"), else the
// hardware's cores; at least 1. "2x" or "0" count as unset, not as 2 or 0.
inline int default_threads() {
    if (const char* env = std::getenv("OMP_NUM_THREADS")) {
        int n = 0;
        const std::string_view v(env);
        const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
        if (ec == std::errc() && n >= 1 && n <= 4096 && (end == v.data() + v.size() || *end == ',')) return n;
    }
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace crackle
