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
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "crackle/core/error.hpp"

namespace examples {

// A number as a user writes one in decimal ("1e-5", "-3", "+0.5", "inf", "nan"), the whole text:
// nothing after it, and no hexadecimal ("0x10", which strtod reads as 16).
inline std::optional<double> parse_decimal(std::string_view v) {
    if (!v.empty() && v.front() == '+') v.remove_prefix(1);
    if (v.empty() || v.front() == '+') return std::nullopt;
    double x = 0.0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x, std::chars_format::general);
    if (end != v.data() + v.size()) return std::nullopt;
    if (ec == std::errc::result_out_of_range) return std::nullopt;  // 1e400, 1e-400: not what was typed
    return ec == std::errc() ? std::optional<double>(x) : std::nullopt;
}

// A whole number in decimal: an optional sign (none when !allow_minus), digits, no leading zero
// ("010", which CLI11 reads as octal 8), no "0x".
inline bool is_decimal_integer(std::string_view v, bool allow_minus) {
    if (!v.empty() && (v.front() == '+' || (allow_minus && v.front() == '-'))) v.remove_prefix(1);
    if (v.empty() || (v.size() > 1 && v.front() == '0')) return false;
    return std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Every numeric option of `app` (and of its subcommands) takes plain decimal text only: CLI11 on
// its own reads "0x10" as 16, "010" as 8 and "1e3" as an integer 1000. Called before parsing
// (parse_command_line), so no program can forget one.
inline void check_numbers_strictly(CLI::App& app) {
    for (CLI::Option* o : app.get_options()) {
        const std::string full = o->get_type_name();
        const std::string type = full.substr(0, full.find_first_of(": "));
        if (type == "FLOAT")
            o->check(CLI::Validator([](std::string& v) {
                         return parse_decimal(v) ? std::string{} : fmt::format("value {} is not a decimal number", v);
                     }, ""));
        else if (type == "INT" || type == "UINT")
            o->check(CLI::Validator([minus = type == "INT"](std::string& v) {
                         return is_decimal_integer(v, minus)
                                    ? std::string{}
                                    : fmt::format("value {} is not a whole number{}", v, minus ? "" : " >= 0");
                     }, ""));
    }
    for (CLI::App* sub : app.get_subcommands({})) check_numbers_strictly(*sub);
}

// The exit code of a command line CLI11 refused: 0 for --help (printed), else 1 with
// "<program>: error: <what>" (CLI11's own codes, 100 and up, are not the documented 1).
inline int command_line_exit(CLI::App& app, const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    const std::string name = app.get_name().empty() ? "example" : app.get_name();
    fmt::print(stderr, "{}: error: {}\nRun with --help for more information.\n", name, e.what());
    return 1;
}

// A finite number x with lo < x (lo_open) or lo <= x, and x <= hi.
inline CLI::Validator number_in(double lo, double hi = INFINITY, bool lo_open = false) {
    const std::string range = std::isinf(hi) ? fmt::format("{} {:g}", lo_open ? ">" : ">=", lo)
                                             : fmt::format("in {}{:g}, {:g}]", lo_open ? "(" : "[", lo, hi);
    return CLI::Validator(
        [=](std::string& v) -> std::string {
            const auto p = parse_decimal(v);
            const double x = p.value_or(NAN);
            const bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi;
            return ok ? std::string{} : fmt::format("value {} is not a finite number {}", v, range);
        },
        range);
}

inline CLI::Validator positive() { return number_in(0.0, INFINITY, true); }

// Most stress (Pa) installed on a packing before bonding (--sigma0): 100 MPa, above the calibrated
// bonds' strength (74 MPa); beyond it the wall servo's step is unstable before anything is bonded.
inline constexpr double max_installed_stress = 1e8;

// Refuses seeds first .. first + count - 1 that pass 2^64 - 1 (they would wrap round to 0, or
// leave no case at all), naming both options.
inline void check_seed_range(std::uint64_t first, std::uint64_t count) {
    if (count > 0 && first > std::numeric_limits<std::uint64_t>::max() - (count - 1))
        throw crackle::InvalidArgument(fmt::format("--seed {} with --seeds {}: the last RVE number would pass {}; give "
                                                   "a smaller --seed", first, count,
                                                   std::numeric_limits<std::uint64_t>::max()));
}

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
