#pragma once
// The examples' command line: number checks, the options every example shares, and the
// up-front refusal of runs too short to measure anything or too long to finish.
//
// Number checks for CLI11 options. CLI11's own numeric validators print their
// bounds with %f ("not in range 0.000000 to 179769313486231570814527...") and turn 1e-9 into
// 0.000000; these say what is wrong in plain terms: "--velocity: value -1 is not a finite
// number > 0".
#include "crackle/engine/thread_governor.hpp"
#include "crackle/engine/threads.hpp"
#include "crackle/io/json.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <thread>

#include "crackle/core/error.hpp"

namespace examples {

// A finite number x with lo < x (lo_open) or lo <= x, and x <= hi.
inline CLI::Validator number_in(double lo, double hi = INFINITY, bool lo_open = false) {
    const std::string range = std::isinf(hi) ? fmt::format("{} {:g}", lo_open ? ">" : ">=", lo)
                                             : fmt::format("in {}{:g}, {:g}]", lo_open ? "(" : "[", lo, hi);
    return CLI::Validator(
        [=](std::string& v) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            const bool ok = end != v.c_str() && *end == '\0' && std::isfinite(x) && (lo_open ? x > lo : x >= lo) &&
                            x <= hi;
            return ok ? std::string{} : fmt::format("value {} is not a finite number {}", v, range);
        },
        range);
}

inline CLI::Validator positive() { return number_in(0.0, INFINITY, true); }

// A whole number >= 0 (seeds): CLI11 itself would wrap -1 round to 2^64 - 1.
inline CLI::Validator unsigned_integer() {
    return CLI::Validator(
        [](std::string& v) {
            std::uint64_t x = 0;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
            return ec == std::errc() && end == v.data() + v.size()
                       ? std::string{}
                       : fmt::format("value {} is not an unsigned 64-bit integer", v);
        },
        "UINT");
}

struct CommonOptions {
    std::string out;
    int threads = crackle::default_threads();  // OMP_NUM_THREADS, else all cores
    std::uint64_t seed = 1;
    bool quiet = false;
};

// How the run used threads, for its summary: the count it was given and whether each step ran on
// all of them (fixed) or on as many as timed fastest (--thread-use).
inline crackle::io::JsonSummary& set_thread_summary(crackle::io::JsonSummary& js, int threads) {
    return js.set("threads", threads)
        .set("thread_use", crackle::default_thread_use() == crackle::ThreadUse::fixed ? "fixed" : "fastest");
}

// --out, --threads, --quiet and (with_seed) --seed, the same in every example.
inline void add_common_options(CLI::App& app, CommonOptions& o, bool with_seed = true) {
    app.add_option("--out", o.out, "output folder (an earlier run's folder there moves to <out>.previous)")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "threads for the step loops (default: OMP_NUM_THREADS, else all cores)")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    // run_main starts every program on ThreadUse::fastest; only a change is applied here.
    app.add_option_function<std::string>(
           "--thread-use",
           [](const std::string& v) {
               crackle::default_thread_use() = v == "fixed" ? crackle::ThreadUse::fixed : crackle::ThreadUse::fastest;
           },
           "fastest: each step on as many of the threads as currently time fastest, re-timed every few seconds "
           "(results do not change); fixed: always all of them")
        ->check(CLI::IsMember({"fastest", "fixed"}))
        ->default_str("fastest");
    if (with_seed)
        app.add_option("--seed", o.seed, "random seed")->check(unsigned_integer())->capture_default_str();
    app.add_flag("--quiet", o.quiet, "no progress lines");
}

// Most steps a run may be asked for: beyond it the run is refused before it starts, not left
// to run for days (1e8 steps of a small specimen is about an hour).
inline constexpr double max_run_steps = 1e8;

// Refuses a run whose estimated step count is not finite, below min_steps (too few records to
// measure anything) or above max_run_steps; `cause` names the options and values behind the
// estimate, `advice` what to change. Returns the estimate as a whole number.
inline std::int64_t checked_step_estimate(double estimate, double min_steps, std::string_view cause,
                                          std::string_view advice) {
    if (!std::isfinite(estimate) || estimate > max_run_steps)
        throw crackle::InvalidArgument(fmt::format("{}: the run would take {:.3g} steps, over the limit of {:.3g}; {}",
                                                   cause, estimate, max_run_steps, advice));
    if (estimate < min_steps)
        throw crackle::InvalidArgument(fmt::format("{}: the run would take only {:.3g} steps, fewer than the {:g} it "
                                                   "needs to measure anything; {}",
                                                   cause, estimate, min_steps, advice));
    return static_cast<std::int64_t>(std::ceil(estimate));
}

}  // namespace examples
