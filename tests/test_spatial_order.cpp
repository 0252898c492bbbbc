// Particles renumbered along a space-filling curve (specimen/spatial_order.hpp): the Morton key
// by hand, the same discs in a new order, neighbours near in index, an RVE built with it.
#include "crackle/specimen/bonding.hpp"
#include "crackle/specimen/rve.hpp"
#include "crackle/specimen/spatial_order.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <tuple>
#include <vector>

using namespace crackle;
using namespace crackle::specimen;

TEST_CASE("spatial order: the Morton key interleaves the grid cells, x on the even bits") {
    CHECK(morton_key(0.0, 0.0, 1.0, 2.0) == 0u);
    CHECK(morton_key(1.0, 0.0, 1.0, 2.0) == 0x55555555u);  // x cell 65535, y cell 0
    CHECK(morton_key(0.0, 2.0, 1.0, 2.0) == 0xAAAAAAAAu);
    CHECK(morton_key(1.0, 2.0, 1.0, 2.0) == 0xFFFFFFFFu);
    // cell 1 in x is bit 0, cell 1 in y bit 1, cell 2 in x bit 2 (a 2^16 grid: cell = floor(f x 65535))
    CHECK(morton_key(1.5 / 65535, 0.0, 1.0, 1.0) == 1u);
    CHECK(morton_key(0.0, 1.5 / 65535, 1.0, 1.0) == 2u);
    CHECK(morton_key(2.5 / 65535, 0.0, 1.0, 1.0) == 4u);
    CHECK(morton_key(-1.0, 5.0, 1.0, 1.0) == 0xAAAAAAAAu);  // clamped to the box
}

TEST_CASE("spatial order: the same discs, numbered along the curve, with neighbours near in index") {
    PackingSpec spec;
    spec.width = 12e-6;
    spec.seed = 2;
    auto p = pack_radius_expansion(spec);
    for (std::size_t i = 0; i < p.phase.size(); ++i) p.phase[i] = static_cast<std::uint16_t>(i % 3);
    const auto q = spatially_ordered(p);
    REQUIRE(q.size() == p.size());
    CHECK(q.width == p.width);
    CHECK(q.height == p.height);
    CHECK(q.seed == p.seed);
    CHECK(q.steps == p.steps);
    // A permutation: every (x, y, r, phase) once.
    using Disc = std::tuple<double, double, double, std::uint16_t>;
    std::vector<Disc> a, b;
    for (std::size_t i = 0; i < p.size(); ++i) {
        a.emplace_back(p.position[i].x(), p.position[i].y(), p.radius[i], p.phase[i]);
        b.emplace_back(q.position[i].x(), q.position[i].y(), q.radius[i], q.phase[i]);
    }
    CHECK(a != b);  // the placement order is not the curve's
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
    for (std::size_t i = 1; i < q.size(); ++i)
        CHECK(morton_key(q.position[i - 1].x(), q.position[i - 1].y(), q.width, q.height) <=
              morton_key(q.position[i].x(), q.position[i].y(), q.width, q.height));
    // What it is for: the pairs to bond join particles near in index. Measured on this
    // 12 um packing (533 discs): the mean |i - j| falls from 178 (a third of N) to 16.
    const auto mean_index_distance = [](const Packing& pk) {
        const auto pairs = bond_pairs(pk, BondingSpec{});
        double sum = 0.0;
        for (const auto& [i, j] : pairs) sum += std::abs(static_cast<double>(i) - static_cast<double>(j));
        return std::make_pair(sum / static_cast<double>(pairs.size()), pairs.size());
    };
    const auto [before, n_before] = mean_index_distance(p);
    const auto [after, n_after] = mean_index_distance(q);
    MESSAGE("mean |i - j| of the bonded pairs: " << before << " in placement order, " << after << " along the curve ("
                                                  << p.size() << " discs)");
    CHECK(n_after == n_before);  // the same contact network
    CHECK(before > 0.2 * static_cast<double>(p.size()));
    CHECK(after < 0.1 * static_cast<double>(p.size()));
    // Ordering an ordered packing changes nothing.
    const auto again = spatially_ordered(q);
    CHECK(again.position == q.position);
    CHECK(again.radius == q.radius);
}

TEST_CASE("spatial order: an RVE built with it has the same discs and phases, numbered along the curve") {
    RveSpec spec;
    spec.box = 15e-6;
    spec.seed = 1;
    const auto plain = make_rve(spec);
    spec.spatial_order = true;
    const auto ordered = make_rve(spec);
    REQUIRE(ordered.packing.size() == plain.packing.size());
    CHECK(ordered.counts.fibre_particles == plain.counts.fibre_particles);
    CHECK(ordered.counts.fibres == plain.counts.fibres);
    // Rve::packing keeps the positions before presettling: a permutation of the plain RVE's.
    using Disc = std::tuple<double, double, std::uint16_t>;
    std::vector<Disc> a, b;
    for (std::size_t i = 0; i < plain.packing.size(); ++i) {
        a.emplace_back(plain.packing.position[i].x(), plain.packing.position[i].y(), plain.packing.phase[i]);
        b.emplace_back(ordered.packing.position[i].x(), ordered.packing.position[i].y(), ordered.packing.phase[i]);
    }
    CHECK(a != b);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
    const auto& p = ordered.packing;
    bool ascending = true;
    for (std::size_t i = 1; i < p.size(); ++i)
        ascending = ascending && morton_key(p.position[i - 1].x(), p.position[i - 1].y(), p.width, p.height) <=
                                     morton_key(p.position[i].x(), p.position[i].y(), p.width, p.height);
    CHECK(ascending);
    // The bonded network is the same up to the few pairs sigma_0 settles differently.
    const double bonds_plain = static_cast<double>(plain.counts.matrix_bonds + plain.counts.fibre_bonds);
    const double bonds_ordered = static_cast<double>(ordered.counts.matrix_bonds + ordered.counts.fibre_bonds);
    MESSAGE("bonds " << bonds_plain << " in placement order, " << bonds_ordered << " along the curve; interface pairs "
                     << plain.counts.interface_pairs << ", " << ordered.counts.interface_pairs);
    CHECK(std::abs(bonds_ordered / bonds_plain - 1.0) < 0.01);
}
