#pragma once
// The inclination of the dominant crack band from the positions of damage events (bond breaks,
// debonds), as read by eye off the paper's damage maps (the critical plane of Fig 12, about 53
// degrees at peak in compression; the fracture planes of Figs 19-20).
//
// Method (a Hough-style scan with a uniform-damage null model):
//  1. For each trial direction a of the band (0 to 180 degrees from the reference axis, step
//     coarse_step_deg), project every event onto the band's normal n(a). Slide a window of
//     width band_width (about one particle diameter) along the sorted projections; a window's
//     excess is the event weight inside it minus the weight expected there if the same events
//     were spread uniformly over the domain (a rectangle: the points' bounding box unless
//     given; the expected share of a strip is its area inside the rectangle over the
//     rectangle's area, exact). Events spread evenly would otherwise favour the diagonal, whose
//     central strips are longest.
//  2. The direction and window of the largest excess are the band. Refinement: the events
//     inside that strip are fitted with a line by weighted total least squares (the principal
//     axis of their second moments), the strip is re-centred on the fitted line and the fit
//     repeated (refine_passes times); the angle is that of the last fit.
//  3. score = excess / total weight on the final strip: about 0 for scattered damage, up to
//     1 - expected share when every event lies in one band. significance is the excess over
//     its standard deviation under the uniform null (sqrt(sum w^2 q(1-q)), q the expected share);
//     it is not corrected for the scan's many trials, so scattered damage reaches 3-5.
//
// Angles are counterclockwise from the reference axis (axis_deg from +x), folded into [0, 180):
// angle_deg is the band's direction, normal_deg its normal. Puck's fracture-plane angle theta
// is the plane's normal measured from the sigma22 axis: with axis_deg along sigma22, compare
// normal_deg with theta (mod 180).
//
//   measure::CrackAngleOptions o{.band_width = 2 * mean_radius};
//   auto band = measure::crack_angle(event_positions, {}, o);   // band.angle_deg, band.score
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/measure/strain.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace crackle::measure {

struct CrackAngleOptions {
    double band_width = 0.0;        // m, required: about one particle diameter
    double axis_deg = 0.0;          // reference axis, counterclockwise from +x
    double coarse_step_deg = 1.0;   // scan step of the band direction
    int refine_passes = 3;          // total-least-squares refits of the strip
    std::optional<Box<2>> domain = std::nullopt;  // where events could occur; default: the points' bounding box
};

struct CrackAngleResult {
    double angle_deg = 0.0;          // band direction from the axis, [0, 180)
    double normal_deg = 0.0;         // band normal from the axis, [0, 180)
    double score = 0.0;              // (weight in band - expected) / total weight
    double band_fraction = 0.0;      // weight in the band / total weight
    double expected_fraction = 0.0;  // the band's share under uniform damage
    double significance = 0.0;       // excess / its standard deviation under uniform damage
    double offset = 0.0;             // m: band centre line's distance from the domain centre along the normal
    std::size_t points = 0;          // events with weight > 0
};

namespace detail {
// The uniform null model: share of a rectangle (half sides hx, hy, centred at 0) lying in the
// strip lo < x.n < hi. The chord length along n is a trapezoid in the offset, breaking at the
// corners' projections, so its integral G is piecewise quadratic.
class StripShare {
public:
    StripShare(double hx, double hy, const Vec<2>& n) : area_(4.0 * hx * hy) {
        const double a = std::abs(hx * n.x()), b = std::abs(hy * n.y());
        s_ = {-(a + b), -std::abs(a - b), std::abs(a - b), a + b};
        lmax_ = 2.0 * area_ / ((s_[3] - s_[0]) + (s_[2] - s_[1]));
    }
    double operator()(double lo, double hi) const { return (G(hi) - G(lo)) / area_; }

private:
    double G(double s) const {
        if (s <= s_[0]) return 0.0;
        if (s <= s_[1]) return lmax_ * (s - s_[0]) * (s - s_[0]) / (2.0 * (s_[1] - s_[0]));
        if (s <= s_[2]) return lmax_ * (0.5 * (s_[1] - s_[0]) + (s - s_[1]));
        if (s < s_[3]) return area_ - lmax_ * (s_[3] - s) * (s_[3] - s) / (2.0 * (s_[3] - s_[2]));
        return area_;
    }
    double area_, lmax_;
    std::array<double, 4> s_;
};

struct Strip {
    double lo = 0.0, excess = -INFINITY, weight = 0.0, share = 0.0;
};

// The window [lo, lo + width] of largest excess over projections sorted ascending.
inline Strip best_strip(const std::vector<std::pair<double, double>>& proj, double width, double total,
                        const StripShare& share) {
    Strip best;
    double inside = 0.0;
    std::size_t j = 0;
    for (std::size_t i = 0; i < proj.size(); ++i) {
        while (j < proj.size() && proj[j].first <= proj[i].first + width) inside += proj[j++].second;
        const double q = share(proj[i].first, proj[i].first + width);
        if (inside - total * q > best.excess) best = {proj[i].first, inside - total * q, inside, q};
        inside -= proj[i].second;
    }
    return best;
}

inline double fold_180(double a) {
    double r = std::fmod(a, 180.0);
    return r < 0.0 ? r + 180.0 : r;
}

// The points with a weight > 0, and the weights' sum and sum of squares.
struct WeightedPoints {
    std::vector<Vec<2>> x;
    std::vector<double> w;
    double total = 0.0, total_sq = 0.0;
};

inline WeightedPoints weighted_points(std::span<const Vec<2>> points, std::span<const double> weights) {
    if (!weights.empty() && weights.size() != points.size())
        throw InvalidArgument(fmt::format("crack_angle: {} weights for {} points (give one per point, or none)",
                                          weights.size(), points.size()));
    WeightedPoints out;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].allFinite())
            throw InvalidArgument(fmt::format("crack_angle: point {} = ({}, {}) is not finite", i, points[i].x(),
                                              points[i].y()));
        const double wi = weights.empty() ? 1.0 : weights[i];
        if (!(wi >= 0.0) || !std::isfinite(wi))
            throw InvalidArgument(fmt::format("crack_angle: weight {} = {} must be a finite number >= 0", i, wi));
        if (wi == 0.0) continue;
        out.x.push_back(points[i]), out.w.push_back(wi);
        out.total += wi, out.total_sq += wi * wi;
    }
    return out;
}

// The domain the band is measured in: opt.domain, or the points' bounding box (widened by the
// band width where the points are collinear).
inline Box<2> crack_domain(const std::vector<Vec<2>>& x, const CrackAngleOptions& opt) {
    Box<2> box = opt.domain ? *opt.domain : bounding_box<2>(x);
    if (!(box.hi.array() > box.lo.array()).all() || !box.lo.allFinite() || !box.hi.allFinite()) {
        if (opt.domain)
            throw InvalidArgument(fmt::format("crack_angle: domain [{}, {}] x [{}, {}] has no area", box.lo.x(),
                                              box.hi.x(), box.lo.y(), box.hi.y()));
        box.lo.array() -= opt.band_width, box.hi.array() += opt.band_width;  // collinear events
    }
    return box;
}

// The band line: direction g (radians from +x) and offset of its normal from the centre.
struct BandLine {
    double g = 0.0, offset = 0.0;
};

// The coarse search: the best strip over directions coarse_step_deg apart.
inline BandLine coarse_band(const WeightedPoints& pts, const Vec<2>& centre, const Vec<2>& half,
                            const CrackAngleOptions& opt) {
    const auto& x = pts.x;
    std::vector<std::pair<double, double>> proj(x.size());
    auto strip_at = [&](double g) {
        const Vec<2> n(-std::sin(g), std::cos(g));
        for (std::size_t i = 0; i < x.size(); ++i) proj[i] = {(x[i] - centre).dot(n), pts.w[i]};
        std::sort(proj.begin(), proj.end());
        return best_strip(proj, opt.band_width, pts.total, StripShare(half.x(), half.y(), n));
    };
    const double deg = std::numbers::pi / 180.0, axis = opt.axis_deg * deg;
    const int steps = static_cast<int>(std::ceil(180.0 / opt.coarse_step_deg));
    double g_best = axis;
    Strip best;
    for (int k = 0; k < steps; ++k) {
        const double g = axis + std::numbers::pi * k / steps;
        const auto s = strip_at(g);
        if (s.excess > best.excess) best = s, g_best = g;
    }
    return {g_best, best.lo + 0.5 * opt.band_width};  // the strip's centre line
}

// Refinement passes: the principal axis of the points in the band, and the band through their mean.
inline BandLine refine_band(const WeightedPoints& pts, const Vec<2>& centre, BandLine line,
                            const CrackAngleOptions& opt) {
    const auto& x = pts.x;
    const auto& w = pts.w;
    for (int pass = 0; pass < opt.refine_passes; ++pass) {
        const Vec<2> n(-std::sin(line.g), std::cos(line.g));
        double sw = 0.0;
        Vec<2> mean = Vec<2>::Zero();
        for (std::size_t i = 0; i < x.size(); ++i)
            if (std::abs((x[i] - centre).dot(n) - line.offset) <= 0.5 * opt.band_width) sw += w[i], mean += w[i] * x[i];
        if (sw == 0.0) break;
        mean /= sw;
        double cxx = 0.0, cyy = 0.0, cxy = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (std::abs((x[i] - centre).dot(n) - line.offset) > 0.5 * opt.band_width) continue;
            const Vec<2> d = x[i] - mean;
            cxx += w[i] * d.x() * d.x(), cyy += w[i] * d.y() * d.y(), cxy += w[i] * d.x() * d.y();
        }
        if (cxx + cyy == 0.0) break;  // a single point: no direction to fit
        line.g = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
        line.offset = (mean - centre).dot(Vec<2>(-std::sin(line.g), std::cos(line.g)));
    }
    return line;
}
}  // namespace detail

// weights: empty (all 1) or one per point, finite and >= 0.
inline CrackAngleResult crack_angle(std::span<const Vec<2>> points, std::span<const double> weights,
                                    const CrackAngleOptions& opt) {
    require_positive("CrackAngleOptions.band_width", opt.band_width);
    require_finite("CrackAngleOptions.axis_deg", opt.axis_deg);
    require_in_range("CrackAngleOptions.coarse_step_deg", opt.coarse_step_deg, 0.01, 10.0);
    if (opt.refine_passes < 0) throw_invalid("CrackAngleOptions.refine_passes", opt.refine_passes, "must be >= 0");
    const auto pts = detail::weighted_points(points, weights);
    const auto& x = pts.x;
    CrackAngleResult r;
    r.points = x.size();
    if (x.empty()) return r;
    const Box<2> box = detail::crack_domain(x, opt);
    const Vec<2> centre = 0.5 * (box.lo + box.hi), half = 0.5 * box.extent();
    const auto line = detail::refine_band(pts, centre, detail::coarse_band(pts, centre, half, opt), opt);
    const double g_best = line.g, offset = line.offset, total = pts.total;

    // The final strip, centred on the band line.
    const Vec<2> n(-std::sin(g_best), std::cos(g_best));
    double inside = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
        if (std::abs((x[i] - centre).dot(n) - offset) <= 0.5 * opt.band_width) inside += pts.w[i];
    const double q = detail::StripShare(half.x(), half.y(), n)(offset - 0.5 * opt.band_width,
                                                               offset + 0.5 * opt.band_width);
    const double excess = inside - total * q;
    const double deg = std::numbers::pi / 180.0;
    r.angle_deg = detail::fold_180(g_best / deg - opt.axis_deg);
    r.normal_deg = detail::fold_180(r.angle_deg + 90.0);
    r.score = excess / total;
    r.band_fraction = inside / total;
    r.expected_fraction = q;
    const double sd = std::sqrt(pts.total_sq * q * (1.0 - q));
    r.significance = sd > 0.0 ? excess / sd : 0.0;
    r.offset = offset;
    return r;
}

}  // namespace crackle::measure
