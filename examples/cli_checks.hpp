#pragma once
// Number checks for the examples' CLI11 options. CLI11's own numeric validators print their
// bounds with %f ("not in range 0.000000 to 179769313486231570814527...") and turn 1e-9 into
// 0.000000; these say what is wrong in plain terms: "--velocity: value -1 is not a finite
// number > 0".
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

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

}  // namespace examples
