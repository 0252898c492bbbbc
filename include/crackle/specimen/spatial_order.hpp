#pragma once
// A packing's particles renumbered along a space-filling curve (Morton / Z order of the centres
// on a 2^16 grid of the box). Radius expansion leaves particles in the random order they were
// placed, so a particle's neighbours lie anywhere in memory and each thread's share of the step
// (index ranges) is scattered over the whole box. In curve order neighbours are near in memory
// and a thread's particles form compact patches. Measured (docs/benchmarks.md, 63 um matrix
// calibration sample, idle cores): bonding and relaxing a specimen 5.10 -> 4.09 s on one thread
// and 6.45 -> 2.52 s on two. The packing is the same set of discs; only their numbering moves,
// so results differ from the unordered packing's by summation order (last bits, and whatever a
// cascade of breaks makes of them), never by physics.
#include "crackle/specimen/packing.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace crackle::specimen {

namespace detail {
// The 16 low bits of v spread to the even bits of the result.
constexpr std::uint32_t spread_bits(std::uint32_t v) {
    v &= 0xFFFFu;
    v = (v | (v << 8)) & 0x00FF00FFu;
    v = (v | (v << 4)) & 0x0F0F0F0Fu;
    v = (v | (v << 2)) & 0x33333333u;
    v = (v | (v << 1)) & 0x55555555u;
    return v;
}
// Cell of coordinate u in [0, extent] on a 2^16 grid (outside values are clamped).
inline std::uint32_t grid_cell(double u, double extent) {
    const double f = std::clamp(u / extent, 0.0, 1.0);
    return static_cast<std::uint32_t>(f * 65535.0);
}
}  // namespace detail

// Morton key of (x, y) in a box of width W and height H: x bits even, y bits odd.
inline std::uint32_t morton_key(double x, double y, double W, double H) {
    return detail::spread_bits(detail::grid_cell(x, W)) | (detail::spread_bits(detail::grid_cell(y, H)) << 1);
}

// The order of p's particles along the curve: order[k] is the old index of the new particle k
// (ties keep their old order, so the result is deterministic).
inline std::vector<std::size_t> spatial_order(const Packing& p) {
    std::vector<std::uint32_t> key(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) key[i] = morton_key(p.position[i].x(), p.position[i].y(), p.width, p.height);
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    return order;
}

// p with its particles renumbered along the curve (positions, radii and phases move together).
inline Packing spatially_ordered(const Packing& p) {
    const auto order = spatial_order(p);
    Packing q = p;  // box, seed and how it was made
    for (std::size_t k = 0; k < order.size(); ++k) {
        q.position[k] = p.position[order[k]];
        q.radius[k] = p.radius[order[k]];
        if (!p.phase.empty()) q.phase[k] = p.phase[order[k]];
    }
    return q;
}

}  // namespace crackle::specimen
