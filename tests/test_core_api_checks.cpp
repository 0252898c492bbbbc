// Checks at the Model API (docs/reliability.md): every number that enters is finite and consistent,
// out-of-range reads are refused, instabilities name step, particle and quantity; and the
// component pieces (refresh_params, bond index rule, default_threads) do what they say.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <limits>

using namespace crackle;
using doctest::Contains;

namespace {

constexpr double r0 = 1.0e-3, rho = 2500.0;
const double qnan = std::numeric_limits<double>::quiet_NaN();

law::BondMaterial material() {
    law::BondMaterial b;
    b.normal_stiffness_per_area = 1.0e12;
    return b;
}

test::BondModel<> chain(int n) {
    test::BondModel<> m{law::ParallelBond(material())};
    for (int i = 0; i < n; ++i) m.add_particle({{2.0 * r0 * i, 0.0}, r0, rho, 0});
    for (int i = 0; i + 1 < n; ++i) m.bond<law::ParallelBond>(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1));
    return m;
}

}  // namespace

TEST_CASE("api: a NaN position is refused as such, never taken for coinciding particles") {
    auto m = chain(2);
    CHECK_THROWS_WITH_AS(m.add_particle({{qnan, 0.0}, r0, rho, 0}), Contains("particle position = nan"), InvalidArgument);
    m.add_particle({{0.0, 5.0 * r0}, r0, rho, 0});
    m.particles().position[2] = {qnan, 0.0};
    CHECK_THROWS_WITH_AS(m.bond<law::ParallelBond>(0, 2), Contains("particle 2 has a non-finite position"), InvalidArgument);
}

TEST_CASE("api: walls with a NaN point or normal are refused") {
    CHECK_THROWS_WITH_AS(make_wall<2>("w", {qnan, 0.0}, {0.0, 1.0}, 1e6), Contains("wall 'w' point = nan"), InvalidArgument);
    CHECK_THROWS_WITH_AS(make_wall<2>("w", {0.0, 0.0}, {qnan, 1.0}, 1e6), Contains("wall 'w' normal = nan"), InvalidArgument);
    auto m = chain(2);
    auto w = make_wall<2>("floor", {0.0, -2.0 * r0}, {0.0, 1.0}, 1e6);
    w.point.y() = qnan;  // changed by hand after make_wall
    CHECK_THROWS_WITH_AS(m.add_wall(w), Contains("wall 'floor' point = nan"), InvalidArgument);
}

TEST_CASE("api: an infinite mass is refused at add_particle") {
    test::BondModel<> m{law::ParallelBond(material())};
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, 1.0, 1e308, 0}), Contains("particle density = 1e+308"),
                         InvalidArgument);
    CHECK(m.size() == 0);
}

TEST_CASE("api: masses stay consistent with their inverses") {
    auto m = chain(3);
    m.set_time_step(0.1 * m.critical_time_step().dt);
    CHECK_THROWS_WITH_AS(m.particles().set_mass(1, -1.0), Contains("particle mass = -1"), InvalidArgument);
    m.particles().set_mass(1, 2.0 * m.particles().mass[1]);
    CHECK(m.particles().inv_mass[1] == 1.0 / m.particles().mass[1]);
    CHECK(m.particles().inv_inertia[1] == doctest::Approx(1.0 / m.particles().inertia[1]));
    // Written by hand, the inverse goes stale: refused at the next rebuild or time-step set.
    m.particles().mass[2] = -1.0;
    CHECK_THROWS_WITH_AS(m.rebuild(), Contains("particle 2: mass = -1"), InvalidArgument);
    m.particles().mass[2] = 3.0;
    CHECK_THROWS_WITH_AS(m.critical_time_step(), Contains("particle 2: inverse mass"), InvalidArgument);
}

TEST_CASE("api: pair_force is bounds-checked") {
    auto m = chain(3);
    CHECK_NOTHROW(m.pair_force<law::ParallelBond>(1));
    CHECK_THROWS_WITH_AS(m.pair_force<law::ParallelBond>(2), Contains("pair index 2 out of range (2 pairs)"),
                         InvalidArgument);
}

TEST_CASE("api: the instability check covers positions and forces, naming step, particle, quantity") {
    for (int threads : {1, 2}) {
        auto m = chain(3);
        m.set_threads(threads);
        m.set_time_step(0.1 * m.critical_time_step().dt);
        m.run(3);
        m.particles().position[1] = {qnan, 0.0};  // its bond forces turn NaN too: the cause is named
        try {
            m.step();
            FAIL("no InstabilityError");
        } catch (const InstabilityError& e) {
            CHECK(e.step() == 3);
            CHECK(e.particle() == 1);
            CHECK(e.quantity() == "position");
        }
        auto f = chain(3);
        f.set_threads(threads);
        f.set_time_step(0.1 * f.critical_time_step().dt);
        f.particles().external_force[2] = {std::numeric_limits<double>::infinity(), 0.0};
        CHECK_THROWS_WITH_AS(f.step(), Contains("step 0: particle 2 has position = inf"), InstabilityError);
    }
}

TEST_CASE("api: refresh_params remakes every pair's Params from the current material") {
    auto m = chain(3);
    const double kn0 = m.pair_set<law::ParallelBond>().params[0].kn_area;
    auto b = material();
    b.normal_stiffness_per_area *= 2.0;
    m.law<law::ParallelBond>().set_material(0, 0, b);
    CHECK(m.pair_set<law::ParallelBond>().params[0].kn_area == kn0);  // not until refreshed
    m.particles().position[2].x() += 0.1 * r0;                     // rest length is the one at creation
    m.refresh_params<law::ParallelBond>();
    const auto& p = m.pair_set<law::ParallelBond>().params[1];
    CHECK(m.pair_set<law::ParallelBond>().params[0].kn_area == doctest::Approx(2.0 * kn0).epsilon(1e-14));
    CHECK(p.kn_area == doctest::Approx(2.0 * kn0).epsilon(1e-14));
    CHECK(p.rest_distance == 2.0 * r0);
}

TEST_CASE("api: bond indices are valid until compaction; find(i, j) looks a bond up again") {
    auto m = chain(20);
    auto& set = m.pair_set<law::ParallelBond>();
    const std::size_t k = 10;
    const auto i = set.first[k], j = set.second[k];
    for (std::size_t q = 0; q < 5; ++q) set.mark_removed(q);  // 5 of 19 removed: > 1/8, compacts
    CHECK(set.find(i, j) == k);
    m.rebuild();
    CHECK(set.size() == 14);
    CHECK(set.first[k] == 15);  // the old index now names another bond
    REQUIRE(set.find(j, i).has_value());
    CHECK(*set.find(j, i) == k - 5);
    CHECK_FALSE(set.find(0, 1).has_value());  // removed
}

TEST_CASE("api: default_threads follows OMP_NUM_THREADS, else the hardware") {
    const char* old = std::getenv("OMP_NUM_THREADS");
    const std::string saved = old ? old : "";
    setenv("OMP_NUM_THREADS", "3", 1);
    CHECK(default_threads() == 3);
    setenv("OMP_NUM_THREADS", "4,2", 1);  // nested levels: the outer one
    CHECK(default_threads() == 4);
    unsetenv("OMP_NUM_THREADS");
    const int hardware = default_threads();
    CHECK(hardware >= 1);
    for (const char* bad : {"garbage", "2x", "0", "-3", "", "99999"}) {
        CAPTURE(bad);
        setenv("OMP_NUM_THREADS", bad, 1);
        CHECK(default_threads() == hardware);  // not a count: as if unset
    }
    if (old) setenv("OMP_NUM_THREADS", saved.c_str(), 1);
    test::BondModel<> m{law::ParallelBond(material())};
    CHECK(m.threads() == 1);  // a Model keeps one thread unless told
}
