// Radius-expansion packing (paper 3.1, Eq 21) and bonding: porosity, equilibrium, radius
// distribution, contacts, reproducibility, a specimen at rest after bonding, and bad input.
#include "test_messages.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/specimen/bonding.hpp"

#include <doctest/doctest.h>

#include <bit>
#include <numbers>
#include <cmath>
#include <cstdint>
#include <string>

using namespace crackle;
using crackle::test::contains;
using crackle::test::message_of;
using namespace crackle::specimen;

namespace {

PackingSpec small(double side_um = 12.0, std::uint64_t seed = 1) {
    PackingSpec s;
    s.width = side_um * 1e-6;
    s.seed = seed;
    return s;
}

// One packing per seed, shared by the test cases (each takes about 0.2 s).
const Packing& packing(std::uint64_t seed = 1) {
    static const Packing p1 = pack_radius_expansion(small(12.0, 1));
    static const Packing p2 = pack_radius_expansion(small(12.0, 2));
    return seed == 1 ? p1 : p2;
}
}  // namespace

TEST_CASE("packing: Eq 21 lands on the requested porosity, in equilibrium") {
    const auto spec = small();
    const Packing& p = packing();
    // N from the target and the mean disc area of U[0.2, 0.332] um: (1 - n) L^2 / (pi E[r^2]).
    const double a = spec.min_radius, b = spec.max_radius;
    const double n_expected = (1.0 - 0.16) * 144e-12 / (std::numbers::pi * (a * a + a * b + b * b) / 3.0);
    CHECK(std::abs(static_cast<double>(p.size()) - n_expected) <= 0.5);
    // The last multiplier is computed from the current porosity, so the target is met to rounding.
    CHECK(std::abs(porosity(p) - 0.16) < 1e-12);
    // Overlaps are small: counting each lens once changes the porosity by < 0.01.
    const auto c = contact_stats(p);
    CHECK(c.overlap_corrected_porosity > 0.16);
    CHECK(c.overlap_corrected_porosity < 0.17);
    CHECK(c.max_overlap < 0.1);
    CHECK(p.unbalanced_force_ratio < spec.equilibrium_ratio);
    CHECK(p.steps < spec.max_steps);
    // Radii: U[a, b] as drawn, times the small correction of the last Eq 21 step that makes the
    // drawn radii fill the box exactly.
    CHECK(std::abs(p.radius_correction - 1.0) < 0.01);
    for (std::size_t i = 0; i < p.size(); ++i) {
        CHECK(p.radius[i] >= a * p.radius_correction * (1 - 1e-12));
        CHECK(p.radius[i] <= b * p.radius_correction * (1 + 1e-12));
        CHECK(p.position[i].x() > 0.0);
        CHECK(p.position[i].x() < p.width);
        CHECK(p.position[i].y() > 0.0);
        CHECK(p.position[i].y() < p.height);
    }
    // Frictionless-then-frictional random packings of discs: about 4 contacts per particle.
    CHECK(c.coordination > 3.4);
    CHECK(c.coordination < 4.6);
    CHECK(c.rattlers < p.size() / 10);
}

TEST_CASE("packing: other porosities are met as well") {
    for (double n : {0.13, 0.2, 0.3}) {
        auto s = small(10.0);
        s.porosity = n;
        const auto p = pack_radius_expansion(s);
        CHECK(std::abs(porosity(p) - n) < 1e-12);
        CHECK(p.unbalanced_force_ratio < s.equilibrium_ratio);
    }
}

TEST_CASE("packing: radii are uniform over [0.2, 0.332] um (Fig 4b)") {
    const auto p = pack_radius_expansion(small(20.0));
    const auto h = radius_histogram(p, 6, 0.2e-6, 0.332e-6);
    REQUIRE(h.size() == 6);
    std::size_t total = 0;
    for (const auto& bin : h) total += bin.count;
    CHECK(total == p.size());
    const double mean = static_cast<double>(total) / 6.0;  // about 250, s.d. about 15
    for (const auto& bin : h) CHECK(std::abs(static_cast<double>(bin.count) - mean) < 0.25 * mean);
    CHECK(h.front().lo == doctest::Approx(0.2e-6));
    CHECK(h.back().hi == doctest::Approx(0.332e-6));
}

TEST_CASE("packing: reproducible from the seed, different for another seed") {
    const Packing& p = packing(1);
    const Packing again = pack_radius_expansion(small(12.0, 1));
    REQUIRE(again.size() == p.size());
    bool same = again.steps == p.steps;
    for (std::size_t i = 0; i < p.size(); ++i)
        same = same && std::bit_cast<std::uint64_t>(again.position[i].x()) == std::bit_cast<std::uint64_t>(p.position[i].x()) &&
               std::bit_cast<std::uint64_t>(again.position[i].y()) == std::bit_cast<std::uint64_t>(p.position[i].y()) &&
               std::bit_cast<std::uint64_t>(again.radius[i]) == std::bit_cast<std::uint64_t>(p.radius[i]);
    CHECK(same);
    const Packing& other = packing(2);
    CHECK((other.size() != p.size() || (other.position[0] - p.position[0]).norm() > 0.0));
}

TEST_CASE("bonding: every particle bonded, contacts and near contacts only") {
    const Packing& p = packing();
    BondingSpec s;
    std::size_t extra = 0;
    const auto pairs = bond_pairs(p, s, &extra);
    std::vector<int> z(p.size(), 0);
    std::size_t near = 0;
    for (const auto& [i, j] : pairs) {
        ++z[i], ++z[j];
        const double gap = (p.position[j] - p.position[i]).norm() - p.radius[i] - p.radius[j];
        near += gap < s.gap_ratio * std::min(p.radius[i], p.radius[j]);
    }
    CHECK(near + extra == pairs.size());
    CHECK(extra < p.size() / 10);  // rattlers and particles with one contact only
    for (int v : z) CHECK(v >= s.min_bonds);
    // Every contact of the packing is bonded.
    CHECK(contact_stats(p).contacts <= near);
}

TEST_CASE("bonding: the unloaded bonded specimen is at rest (walls kept and walls removed)") {
    const Packing& p = packing();
    for (bool walls : {true, false}) {
        CAPTURE(walls);
        BondingSpec s;
        s.keep_walls = walls;
        BondingReport r;
        auto m = make_matrix_specimen(p, {}, s, &r);
        CHECK(r.unbonded == 0);
        CHECK(r.bonds == m.pair_set<law::ParallelBond>().size());
        CHECK(r.unbalanced_force_ratio < 1e-3);
        // Between walls the bonds start and stay unloaded: nothing breaks. Without them the
        // bonds take up the locked-in contact forces (35 MPa of wall stress in a 12 um box) and
        // the odd one may break while relaxing, never afterwards.
        const std::size_t broken = m.events().size();
        if (walls) CHECK(broken == 0);
        else CHECK(broken < r.bonds / 100);
        // It stays at rest: no further breaks, the ratio stays small, nothing drifts.
        const auto x0 = m.particles().position;
        m.run(500);
        CHECK(m.events().size() == broken);
        CHECK(measure::unbalanced_force_ratio(m) < 2e-3);
        double drift = 0.0;
        for (std::size_t i = 0; i < x0.size(); ++i) drift = std::max(drift, (m.particles().position[i] - x0[i]).norm());
        CHECK(drift < 1e-3 * 0.2e-6);
    }
}

TEST_CASE("packing: bad input gives a clear error, not an endless loop") {
    auto porosity_error = [](double n) {
        auto s = small();
        s.porosity = n;
        return message_of([&] { pack_radius_expansion(s); });
    };
    for (double n : {0.0, 0.05, 0.45, 1.0, -0.1, std::nan("")}) {
        const auto msg = porosity_error(n);
        CAPTURE(msg);
        CHECK(contains(msg, "invalid porosity"));
    }
    auto s = small(2.0);  // 2 um box: 3 largest particles across
    CHECK_THROWS_AS(pack_radius_expansion(s), InvalidArgument);
    CHECK(contains(message_of([&] { pack_radius_expansion(s); }), "too small"));
    s = small();
    s.max_radius = 0.1e-6;  // below min_radius
    CHECK(contains(message_of([&] { pack_radius_expansion(s); }), "max_radius"));
    s = small();
    s.expansion = 1.0;  // placing discs at full size would need 84 % of the box: RSA cannot
    CHECK(contains(message_of([&] { pack_radius_expansion(s); }), "expansion"));
    s = small();
    s.max_steps = 10;
    CHECK_THROWS_AS(pack_radius_expansion(s), IterationLimitError);
    CHECK(contains(message_of([&] { pack_radius_expansion(s); }), "max_steps = 10"));
    s = small();
    s.max_placement_tries = 1;
    s.expansion = 1.4;  // 43 % of the box covered by placed discs: one try each cannot do it
    CHECK(contains(message_of([&] { pack_radius_expansion(s); }), "max_placement_tries = 1"));
    BondingSpec b;
    b.relax_max_steps = 0;
    b.keep_walls = false;
    CHECK(contains(message_of([&] { make_matrix_specimen(packing(), {}, b); }), "relax_max_steps = 0"));
    b = {};
    b.gap_ratio = -1.0;
    CHECK(contains(message_of([&] { bond_pairs(packing(), b); }), "gap_ratio"));
}
