// What a composition leaves out: no law that makes torque -> no rotational state; no
// breakable law -> no event log; no contact law -> no neighbour search. Checked by type and
// size, and at run time by what the reduced models do and do not compute.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <numbers>
#include <type_traits>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

// A central spring between bonded particles: no tangential force, no couple, never breaks.
struct CentralSpring {
    static constexpr PairSource source = PairSource::bonds;
    static constexpr bool produces_torque = false;
    static constexpr bool can_break = false;
    static constexpr const char* name = "central_spring";
    struct Params {
        double k;
        double rest;
    };
    struct State {
        double tension = 0.0;
    };
    double k = 1.0;
    Params make_params(const PairContext& c) const { return {k, c.distance}; }
    template <int D>
    PairResult<D> compute(const PairGeometry<D>& g, const Params& p, State& s) const {
        s.tension = p.k * (g.distance - p.rest);
        PairResult<D> r;
        r.force_on_j = -s.tension * g.normal;
        return r;
    }
    PairStiffness stiffness(const Params& p, const State&) const { return {p.k, 0.0, 0.0}; }
    double strain_energy(const Params& p, const State& s) const { return 0.5 * s.tension * s.tension / p.k; }
};
static_assert(BondLaw<CentralSpring, 2>);

// The same, breaking at a tension: events, still no rotation.
struct BrittleSpring : CentralSpring {
    static constexpr bool can_break = true;
    double limit = 1.0;
    template <int D>
    PairResult<D> compute(const PairGeometry<D>& g, const Params& p, State& s) const {
        auto r = CentralSpring::compute<D>(g, p, s);
        if (s.tension >= limit) {
            r = {};
            r.outcome = PairOutcome::broke_tension;
            s.tension = 0.0;
        }
        return r;
    }
};
static_assert(BondLaw<BrittleSpring, 2>);

using Full = Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact, law::ParallelBond>,
                   integrate::Leapfrog<damping::Local>>;
using BondsOnly = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>, integrate::Leapfrog<damping::Local>>;
using Central = Model<Dim<2>, storage::SoA, neighbour::None, Laws<CentralSpring>, integrate::Leapfrog<damping::None>>;
// A cell list asked for where no law uses contacts: the composition drops it.
using CentralWithCells =
    Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<CentralSpring>, integrate::Leapfrog<damping::None>>;
using Brittle = Model<Dim<2>, storage::SoA, neighbour::None, Laws<BrittleSpring>, integrate::Leapfrog<damping::None>>;

// ---- what exists ------------------------------------------------------------------------
static_assert(Full::has_rotation && Full::has_events && Full::has_contacts);
static_assert(BondsOnly::has_rotation && BondsOnly::has_events && !BondsOnly::has_contacts);
static_assert(!Central::has_rotation && !Central::has_events && !Central::has_contacts);
static_assert(!Brittle::has_rotation && Brittle::has_events && !Brittle::has_contacts);

static_assert(std::is_same_v<Full::Neighbour, neighbour::CellList>);
static_assert(std::is_same_v<BondsOnly::Neighbour, neighbour::None>);
static_assert(std::is_same_v<CentralWithCells::Neighbour, neighbour::None>);

static_assert(std::is_same_v<Full::Events, EventLog<2>>);
static_assert(std::is_same_v<Brittle::Events, EventLog<2>>);
static_assert(std::is_same_v<Central::Events, NoEventLog<2>>);
static_assert(std::is_empty_v<NoEventLog<2>>);

// No torque-making law: no spin, torque or inertia storage at all.
static_assert(std::is_same_v<decltype(Central::Particles::spin), Empty>);
static_assert(std::is_same_v<decltype(Central::Particles::torque), Empty>);
static_assert(std::is_same_v<decltype(Central::Particles::inertia), Empty>);
static_assert(std::is_same_v<decltype(Central::Particles::inv_inertia), Empty>);
static_assert(std::is_same_v<decltype(BondsOnly::Particles::spin), std::vector<double>>);
static_assert(std::is_same_v<Central::Particles, SoAParticles<2, false>>);
static_assert(std::is_same_v<BondsOnly::Particles, SoAParticles<2, true>>);

// ---- what it costs ----------------------------------------------------------------------
static_assert(sizeof(Central::Particles) < sizeof(BondsOnly::Particles));
static_assert(Central::Particles::bytes_per_particle() == 4 * sizeof(Vec<2>) + 3 * sizeof(double) + 2 + 1);
static_assert(BondsOnly::Particles::bytes_per_particle() ==
              Central::Particles::bytes_per_particle() + 2 * sizeof(double) + 2 * sizeof(double));
static_assert(sizeof(Central) < sizeof(BondsOnly));
static_assert(sizeof(BondsOnly) < sizeof(Full));
static_assert(sizeof(CentralWithCells) == sizeof(Central));  // the dropped cell list takes no room

}  // namespace

TEST_CASE("composition: sizes of the reduced compositions") {
    MESSAGE("sizeof Model: central spring " << sizeof(Central) << ", parallel bond only " << sizeof(BondsOnly)
                                            << ", contact + bond " << sizeof(Full) << " bytes; particles "
                                            << sizeof(Central::Particles) << " vs " << sizeof(BondsOnly::Particles));
    // Without rotation the container holds the nine per-particle vectors and at most one word
    // more: the four empty rotational members are [[no_unique_address]], but being of the
    // same type (Empty) they need distinct addresses, which GCC pads to 8 bytes at the end.
    CHECK(sizeof(Central::Particles) <= 9 * sizeof(std::vector<double>) + sizeof(void*));
    CHECK(sizeof(BondsOnly::Particles) == 13 * sizeof(std::vector<double>));
    CHECK(Central{}.bytes_per_particle() == 91);  // 4 x 16 + 3 x 8 + 2 + 1
    CHECK(BondsOnly{}.bytes_per_particle() == 123);
}

TEST_CASE("composition: a central-force model runs without rotational state") {
    // Two discs r = 1 mm joined by a 1000 N/m spring, stretched by 1e-6 m and released.
    // Relative motion: omega^2 = 2 k / m; the leapfrog's own frequency is
    // (2 / dt) asin(omega dt / 2).
    CentralSpring spring;
    spring.k = 1000.0;
    Central m{spring};
    const double r = 1.0e-3, rho = 2500.0;
    m.add_particle({{0.0, 0.0}, r, rho, 0});
    m.add_particle({{2.0 * r, 0.0}, r, rho, 0});
    m.bond<CentralSpring>(0, 1);
    const double mass = rho * std::numbers::pi * r * r;
    // Eq 27 with k_tran = k: sqrt(m / k) = sqrt(7.854e-3 / 1000) = 2.802e-3 s.
    CHECK(rel_diff(m.critical_time_step().dt, std::sqrt(mass / 1000.0)) < 1e-14);
    m.use_critical_fraction(0.1);
    auto& p = m.particles();
    p.position[1].x() += 1.0e-6;
    m.compute_forces();
    CHECK(rel_diff(p.force[1].x(), -1000.0 * 1.0e-6) < 1e-8);  // 1e-8: rounding of 2e-3 + 1e-6
    CHECK(p.force[0].x() == -p.force[1].x());
    const double omega = std::sqrt(2.0 * 1000.0 / mass), dt = m.dt();
    const double w_lf = 2.0 / dt * std::asin(0.5 * omega * dt);
    int crossings = 0;
    double first = -1, last = -1, uprev = 1.0e-6;
    for (int s = 0; s < 4000; ++s) {
        m.step();
        const double u = p.position[1].x() - p.position[0].x() - 2.0 * r;
        if (u * uprev < 0.0) {
            const double t = (s - 1 + uprev / (uprev - u)) * dt;
            if (first < 0) first = t;
            last = t;
            ++crossings;
        }
        uprev = u;
    }
    REQUIRE(crossings > 20);
    const double period = 2.0 * (last - first) / (crossings - 1);
    // 1e-3: linear interpolation of the crossings at ~45 steps a period.
    CHECK(rel_diff(period, 2.0 * std::numbers::pi / w_lf) < 1e-3);
    CHECK(measure::kinetic_energy(m) > 0.0);
    CHECK(m.events().size() == 0);
}

TEST_CASE("composition: without a contact law, overlapping discs do not interact") {
    // Two unbonded discs overlapping by 0.1 r. With bonds only there is no neighbour search,
    // so nothing pushes them apart; with the contact law they repel by kn x overlap.
    const double r = 1.0e-3, rho = 2500.0;
    law::BondMaterial b;
    b.normal_stiffness_per_area = 1.0e12;
    BondsOnly bonds{law::ParallelBond(b)};
    Full full{law::LinearContact(law::ContactMaterial{2.0e6, 2.0e6, 0.5}), law::ParallelBond(b)};
    auto setup = [&](auto& m) {
        m.add_particle({{0.0, 0.0}, r, rho, 0});
        m.add_particle({{1.9 * r, 0.0}, r, rho, 0});
        m.set_time_step(1.0e-6);
        m.compute_forces();
    };
    setup(bonds);
    setup(full);
    CHECK(bonds.particles().force[1].norm() == 0.0);
    CHECK(bonds.neighbour_search().skin(bonds.particles().radius) == 0.5 * r);  // None's skin, walls only
    // Contact: series kn = 1e6 N/m, overlap 1e-4 m: 100 N.
    CHECK(rel_diff(full.particles().force[1].x(), 100.0) < 1e-9);
    // And run: the bond-only discs pass through each other at constant velocity.
    bonds.particles().velocity[1] = {-10.0, 0.0};
    bonds.run(100);
    CHECK(rel_diff(bonds.particles().position[1].x(), 1.9 * r - 100 * 10.0 * 1.0e-6) < 1e-12);
    CHECK(bonds.particles().velocity[1].x() == -10.0);
}

TEST_CASE("composition: a breakable central law logs events without rotation") {
    // Spring 1000 N/m, breaking at 1e-3 N: pulled apart at 1e-7 m a step, the tension
    // 1000 x s x 1e-7 reaches 1e-3 N at s = 10, the step it breaks in.
    BrittleSpring spring;
    spring.k = 1000.0;
    spring.limit = 1.0e-3 * (1.0 - 1e-9);  // just under 10 moves, against rounding
    Brittle m{spring};
    const double r = 1.0e-3, rho = 2500.0;
    m.add_particle({{0.0, 0.0}, r, rho, 0});
    m.add_particle({{2.0 * r, 0.0}, r, rho, 0});
    m.bond<BrittleSpring>(0, 1);
    m.set_time_step(1.0e-4);
    auto& p = m.particles();
    p.fixity[0] = p.fixity[1] = fix_all;
    p.velocity[1] = {1.0e-3, 0.0};  // 1e-7 m a step
    m.run(20);
    REQUIRE(m.events().size() == 1);
    CHECK(m.events().events()[0].step == 10);
    CHECK(m.events().events()[0].outcome == PairOutcome::broke_tension);
    CHECK(m.pair_set<BrittleSpring>().removed[0] == 1);
    CHECK(p.force[1].norm() == 0.0);
}
