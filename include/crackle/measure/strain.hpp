#pragma once
// Strain from particle displacements: the least-squares affine fit u(x) = H (x - x̄) + c of
// the displacement field over a chosen set of particles, usually those of the interior, a
// margin away from every boundary. That is how a specimen's strain is measured without the
// compliance of the platens (wall overlaps, the disturbed first rows) entering it.
//
//   auto ids = measure::interior_particles(x0, margin);          // once, from the start state
//   auto fit = measure::affine_fit(x0, model.particles().position, ids);
//   fit.strain                                                   // sym(H), tension positive
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace crackle::measure {

template <int D>
using Tensor = Eigen::Matrix<double, D, D>;  // a second-order tensor

template <int D>
struct AffineFit {
    Tensor<D> gradient = Tensor<D>::Zero();  // H = du/dx
    Tensor<D> strain = Tensor<D>::Zero();    // small strain sym(H), tension positive
    Tensor<D> rotation = Tensor<D>::Zero();  // skew(H): the rigid rotation (small angles)
    Vec<D> centroid = Vec<D>::Zero();  // x̄ of the reference positions
    Vec<D> translation = Vec<D>::Zero();  // c: the mean displacement
    double rms_residual = 0.0;         // m: root mean square of u - (H (x - x̄) + c)
    std::size_t count = 0;             // particles in the fit
};

// Axis-aligned box of particle centres.
template <int D>
struct Box {
    Vec<D> lo = Vec<D>::Constant(std::numeric_limits<double>::infinity());
    Vec<D> hi = Vec<D>::Constant(-std::numeric_limits<double>::infinity());
    Vec<D> extent() const { return hi - lo; }
    bool contains(const Vec<D>& x) const { return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all(); }
};

template <int D>
Box<D> bounding_box(std::span<const Vec<D>> x) {
    Box<D> b;
    for (const auto& p : x) {
        b.lo = b.lo.cwiseMin(p);
        b.hi = b.hi.cwiseMax(p);
    }
    return b;
}

// The box shrunk by `margin` (m) on every side.
template <int D>
Box<D> shrink(Box<D> b, double margin) {
    b.lo.array() += margin;
    b.hi.array() -= margin;
    return b;
}

// Indices of the particles whose centres lie inside `box`, ascending.
template <int D>
std::vector<std::uint32_t> particles_in(std::span<const Vec<D>> x, const Box<D>& box) {
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < x.size(); ++i)
        if (box.contains(x[i])) ids.push_back(static_cast<std::uint32_t>(i));
    return ids;
}

// Interior particles: centres inside the bounding box of all centres shrunk on each side
// by `margin_fraction` of the box's extent along that axis (0.2 keeps the central 60 %
// of each dimension). Throws InvalidArgument if the fraction is outside [0, 0.5) or
// fewer than D + 1 particles remain (too few to fit a gradient).
template <int D>
std::vector<std::uint32_t> interior_particles(std::span<const Vec<D>> x, double margin_fraction) {
    if (!(margin_fraction >= 0.0 && margin_fraction < 0.5))
        throw_invalid("interior margin fraction", margin_fraction, "must lie in [0, 0.5)");
    Box<D> b = bounding_box(x);
    const Vec<D> m = margin_fraction * b.extent();
    b.lo += m;
    b.hi -= m;
    auto ids = particles_in(x, b);
    if (ids.size() < static_cast<std::size_t>(D + 1))
        throw InvalidArgument(fmt::format("interior_particles: only {} of {} particles lie inside a margin of {} of the "
                                          "specimen's size; need at least {} (use a smaller margin)",
                                          ids.size(), x.size(), margin_fraction, D + 1));
    return ids;
}
template <int D>
std::vector<std::uint32_t> interior_particles(const std::vector<Vec<D>>& x, double margin_fraction) {
    return interior_particles<D>(std::span<const Vec<D>>(x), margin_fraction);
}

// Least-squares fit of displacements u_i over the particles `ids` (all when empty):
//   H = [sum (u_i - ū)(x_i - x̄)^T] [sum (x_i - x̄)(x_i - x̄)^T]^-1,  c = ū.
// An affine displacement field is recovered exactly (to rounding). Throws InvalidArgument
// when the reference points do not span D dimensions (fewer than D + 1, or collinear).
template <int D>
AffineFit<D> affine_fit_displacements(std::span<const Vec<D>> reference, std::span<const Vec<D>> displacement,
                                      std::span<const std::uint32_t> ids = {}) {
    if (reference.size() != displacement.size())
        throw InvalidArgument(fmt::format("affine_fit: {} reference positions but {} displacements", reference.size(),
                                          displacement.size()));
    const std::size_t n = ids.empty() ? reference.size() : ids.size();
    auto index = [&](std::size_t k) -> std::size_t { return ids.empty() ? k : ids[k]; };
    for (const auto i : ids)
        if (i >= reference.size())
            throw InvalidArgument(fmt::format("affine_fit: particle index {} of {} particles", i, reference.size()));
    if (n < static_cast<std::size_t>(D + 1))
        throw InvalidArgument(fmt::format("affine_fit: {} particles cannot determine a {}D gradient (need {})", n, D,
                                          D + 1));
    AffineFit<D> f;
    f.count = n;
    for (std::size_t k = 0; k < n; ++k) {
        f.centroid += reference[index(k)];
        f.translation += displacement[index(k)];
    }
    f.centroid /= static_cast<double>(n);
    f.translation /= static_cast<double>(n);
    Tensor<D> xx = Tensor<D>::Zero(), ux = Tensor<D>::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        const Vec<D> dx = reference[index(k)] - f.centroid;
        const Vec<D> du = displacement[index(k)] - f.translation;
        xx += dx * dx.transpose();
        ux += du * dx.transpose();
    }
    // Conditioning relative to the spread: collinear (2D) or coplanar (3D) points fail here.
    const double scale = xx.trace();
    if (!(scale > 0.0) || std::abs(xx.determinant()) <= 1e-12 * std::pow(scale / D, D))
        throw InvalidArgument(fmt::format("affine_fit: the {} reference positions do not span {} dimensions", n, D));
    f.gradient = ux * xx.inverse();
    f.strain = 0.5 * (f.gradient + f.gradient.transpose());
    f.rotation = 0.5 * (f.gradient - f.gradient.transpose());
    double r2 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec<D> dx = reference[index(k)] - f.centroid;
        r2 += (displacement[index(k)] - f.translation - f.gradient * dx).squaredNorm();
    }
    f.rms_residual = std::sqrt(r2 / static_cast<double>(n));
    return f;
}

// The same from reference and current positions (u = current - reference).
template <int D>
AffineFit<D> affine_fit(std::span<const Vec<D>> reference, std::span<const Vec<D>> current,
                        std::span<const std::uint32_t> ids = {}) {
    if (reference.size() != current.size())
        throw InvalidArgument(fmt::format("affine_fit: {} reference positions but {} current positions",
                                          reference.size(), current.size()));
    std::vector<Vec<D>> u(reference.size());
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = current[i] - reference[i];
    return affine_fit_displacements<D>(reference, u, ids);
}
template <int D>
AffineFit<D> affine_fit(const std::vector<Vec<D>>& reference, const std::vector<Vec<D>>& current,
                        const std::vector<std::uint32_t>& ids = {}) {
    return affine_fit<D>(std::span<const Vec<D>>(reference), std::span<const Vec<D>>(current),
                         std::span<const std::uint32_t>(ids));
}

}  // namespace crackle::measure
