#pragma once
// Small text helpers shared by the XML writers (vtk, svg, plot): escaping, and compact
// fixed-resolution numbers so pictures of many particles stay small.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <string_view>

namespace crackle::io {

// Escapes the five XML special characters; valid in both text and attribute values.
inline std::string xml_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

namespace detail {

// Appends v with at most `decimals` decimals, trailing zeros dropped ("12.5", "3", never "-0").
inline void append_fixed(fmt::memory_buffer& out, double v, int decimals) {
    const std::size_t start = out.size();
    fmt::format_to(std::back_inserter(out), "{:.{}f}", v, decimals);
    std::size_t end = out.size();
    if (decimals > 0) {
        while (out[end - 1] == '0') --end;
        if (out[end - 1] == '.') --end;
    }
    out.resize(end);
    if (end - start == 2 && out[start] == '-' && out[start + 1] == '0') {
        out[start] = '0';
        out.resize(start + 1);
    }
}

inline std::string fixed(double v, int decimals) {
    fmt::memory_buffer b;
    append_fixed(b, v, decimals);
    return fmt::to_string(b);
}

// Decimals that resolve about 1/10^significant of `extent`: coordinates in a picture need a
// resolution relative to the picture, not to their own magnitude.
inline int decimals_for_extent(double extent, int significant = 4) {
    if (!(extent > 0.0) || !std::isfinite(extent)) return 3;
    const int d = significant - static_cast<int>(std::floor(std::log10(extent)));
    return std::clamp(d, 0, 12);
}

// 1, 2 or 5 times a power of ten, close to x: for scale bars and axis ticks.
inline double nice_number(double x) {
    if (!(x > 0.0) || !std::isfinite(x)) return 1.0;
    const double mag = std::pow(10.0, std::floor(std::log10(x)));
    const double f = x / mag;
    return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

}  // namespace detail
}  // namespace crackle::io
