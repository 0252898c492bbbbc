// Bad input is refused with crackle::InvalidArgument naming the parameter and its value;
// a run that goes wrong throws crackle::InstabilityError naming step, particle and quantity.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <limits>

using namespace crackle;
using doctest::Contains;

namespace {

constexpr double r0 = 1.0e-3, rho = 2500.0;

law::BondMaterial material() {
    law::BondMaterial b;
    b.normal_stiffness_per_area = 1.0e12;
    return b;
}

test::BondModel<> pair_model() {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
    m.bond<law::ParallelBond>(0, 1);
    return m;
}

}  // namespace

TEST_CASE("errors: particle radius, density, position, velocity") {
    test::BondModel<> m{law::ParallelBond(material())};
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, 0.0, rho, 0}), Contains("particle radius = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, -2.5, rho, 0}), Contains("particle radius = -2.5"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, std::numeric_limits<double>::infinity(), rho, 0}),
                         Contains("particle radius = inf"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, r0, 0.0, 0}), Contains("particle density = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, r0, -7.0, 0}), Contains("particle density = -7"), InvalidArgument);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH_AS(m.add_particle({{nan, 0.0}, r0, rho, 0}), Contains("particle position = nan"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, nan}, r0, rho, 0}), Contains("particle position = nan"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, 0.0}, r0, rho, 0, {nan, 0.0}}), Contains("particle velocity = nan"),
                         InvalidArgument);
    // Nothing half-added.
    CHECK(m.size() == 0);
    CHECK(m.particles().mass.empty());
}

TEST_CASE("errors: time step") {
    auto m = pair_model();
    const double crit = m.critical_time_step().dt;
    CHECK_THROWS_WITH_AS(m.step(), Contains("no time step"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(0.0), Contains("time step dt = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(-1.0e-9), Contains("time step dt = -1e-09"), InvalidArgument);
    // Above safety x critical: the message gives dt, the factor, the critical step and the
    // particle that limits it.
    const std::string dt_text = fmt::format("{:.4g}", 3.0 * crit);
    CHECK_THROWS_WITH_AS(m.set_time_step(3.0 * crit), Contains(("time step dt = " + dt_text).c_str()), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(3.0 * crit), Contains(fmt::format("critical step {:.4g}", crit).c_str()),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(3.0 * crit), Contains("limited by particle 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(0.5 * crit, {1.5, false}), Contains("safety factor = 1.5"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(0.5 * crit, {0.0, false}), Contains("safety factor = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.use_critical_fraction(0.0), Contains("fraction of the critical time step = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.use_critical_fraction(1.2), Contains("fraction of the critical time step = 1.2"),
                         InvalidArgument);
    // Nothing connected: there is no critical step to take a fraction of.
    test::BondModel<> lone{law::ParallelBond(material())};
    lone.add_particle({{0.0, 0.0}, r0, rho, 0});
    CHECK_THROWS_WITH_AS(lone.use_critical_fraction(0.5), Contains("no critical step"), InvalidArgument);
}

TEST_CASE("errors: walls") {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.5 * r0}, r0, rho, 0});
    m.add_particle({{3.0 * r0, -0.5 * r0}, r0, rho, 0});
    // A floor through y = 0 facing +y: particle 1's centre lies behind it.
    CHECK_THROWS_WITH_AS(m.add_wall(make_wall<2>("floor", {0.0, 0.0}, {0.0, 1.0}, 1.0e6)),
                         Contains("wall 'floor': particle 1 lies behind it (signed distance -0.0005 m)"),
                         InvalidArgument);
    CHECK(m.walls().empty());
    CHECK_THROWS_WITH_AS(make_wall<2>("w", {0.0, 0.0}, {0.0, 0.0}, 1.0e6), Contains("wall 'w': normal has zero length"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(make_wall<2>("w", {0.0, 0.0}, {0.0, 1.0}, -3.0), Contains("wall 'w' stiffness = -3"),
                         InvalidArgument);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(make_wall<2>("w", {0.0, 0.0}, {nan, 1.0}, 1.0e6), InvalidArgument);
}

TEST_CASE("errors: a particle added behind an existing wall is refused when it is added") {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_wall(make_wall<2>("floor", {0.0, 0.0}, {0.0, 1.0}, 1.0));
    CHECK_THROWS_WITH_AS(m.add_particle({{0.0, -0.5 * r0}, r0, rho, 0}), Contains("behind wall 'floor'"),
                         InvalidArgument);
    CHECK(m.size() == 0);
}

TEST_CASE("errors: the same pair bonded twice is refused") {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
    m.bond<law::ParallelBond>(0, 1);
    m.bond<law::ParallelBond>(1, 0);
    CHECK_THROWS_WITH_AS(m.use_critical_fraction(0.5), Contains("bonded twice"), InvalidArgument);
}

TEST_CASE("errors: a contact phase without a material is refused") {
    law::LinearContact c;
    c.set_material(0, law::ContactMaterial{1.0e6, 1.0e6, 0.5});
    CHECK_THROWS_WITH_AS(c.make_params(PairContext{r0, r0, 2.0 * r0, 0, 3}), Contains("phase 3"), InvalidArgument);
    CHECK(c.make_params(PairContext{r0, r0, 2.0 * r0, 0, 0}).kn == doctest::Approx(0.5e6));
}

TEST_CASE("errors: a particle crossing a wall during a run") {
    // Free disc r = 1e-3 m above a soft floor (1 N/m: it cannot stop the disc), falling at
    // 1 m/s with dt = 1e-4 s, 0.1 mm a step. Its centre starts at y = 1.25 mm: at step 12
    // it is at 0.05 mm, at step 13 at -0.05 mm, behind the wall. (The floor's push changes
    // the velocity by < 4e-4 m/s over the 13 steps: < 1e-8 m of travel.)
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 1.25e-3}, r0, rho, 0, {0.0, -1.0}});
    m.add_wall(make_wall<2>("floor", {0.0, 0.0}, {0.0, 1.0}, 1.0));
    m.set_time_step(1.0e-4);  // critical with the floor: sqrt(7.85e-3 / 1) = 0.089 s
    bool thrown = false;
    try {
        m.run(100);
    } catch (const InstabilityError& e) {
        thrown = true;
        CHECK(e.step() == 13);
        CHECK(e.particle() == 0);
        CHECK(e.quantity() == "signed distance to wall 'floor'");
        CHECK(std::string(e.what()).find("step 13") != std::string::npos);
        CHECK(std::string(e.what()).find("particle 0") != std::string::npos);
    }
    CHECK(thrown);
}

TEST_CASE("errors: bonds") {
    test::BondModel<> m{law::ParallelBond(material())};
    for (int k = 0; k < 5; ++k) m.add_particle({{2.0 * r0 * k, 0.0}, r0, rho, 0});
    m.add_particle({{0.0, 0.0}, r0, rho, 0});  // 5: on top of 0
    CHECK_THROWS_WITH_AS(m.bond<law::ParallelBond>(3, 3), Contains("invalid particle pair (3, 3) of 6 particles"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(m.bond<law::ParallelBond>(1, 9), Contains("invalid particle pair (1, 9) of 6 particles"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(m.bond<law::ParallelBond>(0, 5), Contains("particles 0 and 5 coincide"), InvalidArgument);
    CHECK(m.pair_set<law::ParallelBond>().size() == 0);
}

TEST_CASE("errors: unknown phase materials") {
    // A bond law with a material for phases (0, 0) and (0, 1) only.
    law::ParallelBond pb;
    pb.set_material(0, 0, material());
    pb.set_material(0, 1, material());
    test::BondModel<> m{pb};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 1});
    m.add_particle({{4.0 * r0, 0.0}, r0, rho, 2});
    CHECK_NOTHROW(m.bond<law::ParallelBond>(1, 0));  // (1, 0) is (0, 1)
    CHECK_THROWS_WITH_AS(m.bond<law::ParallelBond>(1, 2), Contains("no bond material for phases (1, 2)"),
                         InvalidArgument);
    // A contact law with no material at all: refused when the first contact is made.
    test::ContactModel<> c{law::LinearContact{}};
    c.add_particle({{0.0, 0.0}, r0, rho, 0});
    c.add_particle({{1.9 * r0, 0.0}, r0, rho, 0});
    CHECK_THROWS_WITH_AS(c.critical_time_step(), Contains("no contact material"), InvalidArgument);
}

TEST_CASE("errors: materials and policies") {
    law::BondMaterial none;
    CHECK_THROWS_WITH_AS(law::ParallelBond{none}, Contains("bond stiffness"), InvalidArgument);
    auto b = material();
    b.tensile_strength = 0.0;
    CHECK_THROWS_WITH_AS(law::ParallelBond{b}, Contains("bond tensile_strength = 0"), InvalidArgument);
    b = material();
    b.shear_strength = -1.0;
    CHECK_THROWS_WITH_AS(law::ParallelBond{b}, Contains("bond shear_strength = -1"), InvalidArgument);
    b = material();
    b.stiffness_ratio = 0.0;
    CHECK_THROWS_WITH_AS(law::ParallelBond{b}, Contains("bond stiffness_ratio = 0"), InvalidArgument);
    b = material();
    b.radius_multiplier = -0.5;
    CHECK_THROWS_WITH_AS(law::ParallelBond{b}, Contains("bond radius_multiplier = -0.5"), InvalidArgument);
    b = material();
    b.effective_modulus = -2.0e9;
    CHECK_THROWS_WITH_AS(law::ParallelBond{b}, Contains("bond effective_modulus = -2000000000"), InvalidArgument);
    CHECK_THROWS_WITH_AS(law::LinearContact(law::ContactMaterial{-1.0, 1.0, 0.5}), Contains("contact kn = -1"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(law::LinearContact(law::ContactMaterial{1.0, 1.0, -0.5}), Contains("contact friction = -0.5"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(damping::Local(1.5), Contains("local damping alpha = 1.5"), InvalidArgument);
    CHECK_THROWS_WITH_AS(damping::Viscous(-1.0), Contains("viscous damping rate = -1"), InvalidArgument);
    CHECK_THROWS_WITH_AS(specimen::make_hex_lattice({1, 5, r0, rho, 0}), Contains("lattice nx = 1"), InvalidArgument);
    CHECK_THROWS_WITH_AS(specimen::hex_lattice_elasticity(0.0, 1.0), Contains("lattice kn = 0"), InvalidArgument);
}

TEST_CASE("errors: threads") {
    auto m = pair_model();
    CHECK_THROWS_WITH_AS(m.set_threads(0), Contains("threads = 0"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_threads(-3), Contains("threads = -3"), InvalidArgument);
    CHECK(m.threads() == 1);
    CHECK_NOTHROW(m.set_threads(2));
    CHECK(m.threads() == 2);
}
