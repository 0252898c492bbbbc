// A fragment flung far from the specimen (docs/reliability.md) no longer ends the run: past 8n + 64
// cells the cell list keeps only its occupied cells, and it lists exactly the pairs the dense
// grid lists.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <random>

using namespace crackle;

namespace {
constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4e9, ks = 0.8e9;

// Random discs in a box, some touching; radii 0.5-1 x radius.
std::pair<std::vector<Vec<2>>, std::vector<double>> random_discs(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec<2>> x;
    std::vector<double> r;
    const double side = std::sqrt(static_cast<double>(n)) * 1.6 * radius;
    for (std::size_t i = 0; i < n; ++i) {
        x.emplace_back(side * u(g), side * u(g));
        r.push_back(radius * (0.5 + 0.5 * u(g)));
    }
    return {x, r};
}
}  // namespace

TEST_CASE("flung: the sparse cells list the same pairs as the dense grid") {
    auto [x, r] = random_discs(400, 7);
    neighbour::CellList dense;
    std::vector<IndexPair> expected;
    dense.build(x, r, expected);
    CHECK_FALSE(dense.sparse());
    REQUIRE(expected.size() > 100);

    for (const double far : {1e-3, 1.0, 1e6, 1e12}) {  // 1e12 m is past the cell coordinate cap
        CAPTURE(far);
        auto xf = x;
        auto rf = r;
        xf.emplace_back(far, -far);  // a fragment far away, and a pair of them touching there
        xf.emplace_back(far + 1.5 * radius, -far);
        rf.push_back(radius);
        rf.push_back(radius);
        neighbour::CellList cl;
        std::vector<IndexPair> got;
        cl.build(xf, rf, got);
        CHECK(cl.sparse());
        auto want = expected;
        const auto a = static_cast<std::uint32_t>(x.size());
        want.emplace_back(a, a + 1);
        CHECK(got == want);
    }
}

TEST_CASE("flung: a particle thrown out of the specimen does not end the run") {
    using M = test::BondedContactModel<damping::None>;
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    auto make = [&](bool with_fragment) {
        auto m = std::make_unique<M>(law::LinearContact({kn, ks, 0.5}), law::ParallelBond(b));
        const auto lat = specimen::make_hex_lattice({6, 6, radius, rho, 0});
        for (const auto& p : lat.positions) m->add_particle({p, radius, rho});
        for (const auto& [i, j] : lat.neighbours) m->bond<law::ParallelBond>(i, j);
        m->use_critical_fraction(0.5);
        if (with_fragment) {
            // Flying off at 0.4 radius per step: past the dense grid's limit after a few hundred steps.
            const Vec<2> at{lat.width() + 4.0 * radius, lat.positions.back().y()};
            m->add_particle({at, radius, rho, 0, Vec<2>(0.4 * radius / m->dt(), 0.0)});
            m->use_critical_fraction(0.5);
        }
        return m;
    };
    auto ref = make(false);
    auto flung = make(true);
    const std::size_t n = ref->size();
    ref->run(3000);
    CHECK_NOTHROW(flung->run(3000));
    const auto& fx = flung->particles().position[n];
    CHECK(fx.x() > 1000.0 * radius);  // hundreds of specimen sizes away
    CHECK(flung->neighbour_search().sparse());
    // The specimen went on exactly as without the fragment (it never touched it).
    for (std::size_t i = 0; i < n; ++i) CHECK(flung->particles().position[i] == ref->particles().position[i]);
}
