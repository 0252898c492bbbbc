#pragma once
// Pieces every quasi-static load test shares: which records form the elastic window, why
// a run stopped, and the least-squares line that turns records into a modulus.
#include "crackle/core/error.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <limits>
#include <span>

namespace crackle::protocol {

// Which records form the elastic window [lo, hi].
enum class ElasticWindowBasis : std::uint8_t {
    automatic,    // peak_stress if the run stopped after the peak, else max_strain
    peak_stress,  // records before the peak whose stress lies in [lo, hi] x peak stress
    max_strain,   // records before the peak whose axial strain lies in [lo, hi] x largest axial strain
};

enum class StopReason : std::uint8_t { target_strain, post_peak, max_steps };

constexpr const char* to_string(StopReason s) {
    switch (s) {
        case StopReason::target_strain: return "target_strain";
        case StopReason::post_peak: return "post_peak";
        case StopReason::max_steps: return "max_steps";
    }
    return "?";
}
constexpr const char* to_string(ElasticWindowBasis b) {
    switch (b) {
        case ElasticWindowBasis::automatic: return "automatic";
        case ElasticWindowBasis::peak_stress: return "peak_stress";
        case ElasticWindowBasis::max_strain: return "max_strain";
    }
    return "?";
}

struct LinearFit {
    double slope = std::numeric_limits<double>::quiet_NaN();
    double intercept = std::numeric_limits<double>::quiet_NaN();
    double r2 = std::numeric_limits<double>::quiet_NaN();
    std::size_t count = 0;
};

// Least squares y = slope x + intercept; NaN with fewer than two distinct x.
inline LinearFit fit_line(std::span<const double> x, std::span<const double> y) {
    LinearFit f;
    if (x.size() != y.size())
        throw InvalidArgument(fmt::format("fit_line: {} x values but {} y values", x.size(), y.size()));
    f.count = x.size();
    if (x.size() < 2) return f;
    const double n = static_cast<double>(x.size());
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
    mx /= n, my /= n;
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
        syy += (y[i] - my) * (y[i] - my);
    }
    if (!(sxx > 0.0)) return f;
    f.slope = sxy / sxx;
    f.intercept = my - f.slope * mx;
    f.r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : 1.0;
    return f;
}

}  // namespace crackle::protocol
