// The engine's shortcuts must give the same bits as the plain path they replace:
//  - a law that rests when apart (law::rests_when_apart_v) is skipped after its gap alone;
//  - SofteningInterface skips hypot/atan2 when the pair carries no tension but some shear.
// Each is checked against the plain computation: every pair through kin.geometry + law.compute.
#include "crackle/law/softening_interface.hpp"
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

using namespace crackle;

namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

using M = test::ContactModel<>;

// A loose random cloud: some pairs overlap, some are candidates with a gap.
M cloud(std::uint64_t seed) {
    M m(law::LinearContact(law::ContactMaterial{1e7, 4e6, 0.5}));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 120; ++k) {
        ParticleSpec<2> s;
        s.position = {u(rng) * 0.2, u(rng) * 0.2};
        s.radius = 0.01 + 0.004 * u(rng);
        s.density = 2500.0;
        s.velocity = {u(rng) - 0.5, u(rng) - 0.5};
        m.add_particle(s);
    }
    for (std::size_t i = 0; i < m.size(); ++i) m.particles().spin[i] = 50.0 * (u(rng) - 0.5);
    m.use_critical_fraction(0.5);
    return m;
}

}  // namespace

TEST_CASE("fast paths: LinearContact declares it rests when apart, and does") {
    static_assert(law::rests_when_apart_v<law::LinearContact>);
    static_assert(!law::rests_when_apart_v<law::ParallelBond>);
    static_assert(!law::rests_when_apart_v<law::SofteningInterface>);
    const law::LinearContact lc(law::ContactMaterial{1e7, 4e6, 0.5});
    const auto p = lc.make_params({0.01, 0.01, 0.02, 0, 0});
    for (const double gap : {0.0, 1e-9, 1e-3}) {
        PairGeometry<2> g{Vec<2>(1.0, 0.0), 0.02 + gap, gap, 0.01, 0.01, Vec<2>(0.3, -0.2), 4.0, 1e-6};
        law::LinearContact::State s{5.0, -2.0, true};
        const auto r = lc.compute<2>(g, p, s);
        CHECK(r.force_on_j.isZero(0.0));
        CHECK(r.moment_on_i == 0.0);
        CHECK(r.moment_on_j == 0.0);
        CHECK(s.normal_force == 0.0);
        CHECK(s.shear_force == 0.0);
        CHECK_FALSE(s.sliding);
    }
}

TEST_CASE("fast paths: skipping apart contacts gives the plain loop's forces, torques and states, bit for bit") {
    M m = cloud(7);
    const std::size_t n = m.size();
    std::size_t apart = 0, touching = 0;
    auto same = [&](const std::vector<Vec<2>>& fa, const std::vector<double>& ta, const std::vector<Vec<2>>& fb,
                    const std::vector<double>& tb) {
        for (std::size_t i = 0; i < n; ++i)
            if (!same_bits(fa[i].x(), fb[i].x()) || !same_bits(fa[i].y(), fb[i].y()) || !same_bits(ta[i], tb[i]))
                return false;
        return true;
    };
    auto same_states = [](const auto& a, const auto& b) {
        for (std::size_t k = 0; k < a.size(); ++k)
            if (!same_bits(a[k].normal_force, b[k].normal_force) || !same_bits(a[k].shear_force, b[k].shear_force) ||
                a[k].sliding != b[k].sliding)
                return false;
        return true;
    };
    for (int step = 0; step < 40; ++step) {
        m.step();
        const auto& set = m.pair_set<law::LinearContact>();
        const auto kin = m.kinematics();
        const double dt = m.dt();
        // Plain: every pair through geometry + compute, scattered in pair order.
        auto state = set.state;
        std::vector<Vec<2>> f(n, Vec<2>::Zero());
        std::vector<double> t(n, 0.0);
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (set.removed[k]) continue;
            const auto g = kin.geometry(set.first[k], set.second[k], dt);
            (g.gap >= 0.0 ? apart : touching) += 1;
            const auto r = set.law.compute<2>(g, set.params[k], state[k]);
            Spin<2> ti, tj;
            pair_torques(g, r, ti, tj);
            f[set.first[k]] += -r.force_on_j, f[set.second[k]] += r.force_on_j;
            t[set.first[k]] += ti, t[set.second[k]] += tj;
        }
        // The serial engine loop.
        auto s1 = set;
        std::vector<Vec<2>> f1(n, Vec<2>::Zero());
        std::vector<double> t1(n, 0.0);
        scatter_pair_forces(s1, kin, dt, f1.data(), t1.data(), [](std::size_t, PairOutcome) {});
        // The threaded engine loop (slots, then the per-particle gather), run serially.
        auto s2 = set;
        s2.prepare_slots(n);
        std::vector<PendingOutcome> out;
        compute_pair_slots(s2, kin, dt, out, 0);
        std::vector<Vec<2>> f2(n, Vec<2>::Zero());
        std::vector<double> t2(n, 0.0);
        gather_pair_forces<true>(n, f2.data(), t2.data(), s2);
        REQUIRE(same(f, t, f1, t1));
        REQUIRE(same(f, t, f2, t2));
        REQUIRE(same_states(state, s1.state));
        REQUIRE(same_states(state, s2.state));
    }
    // The scene must exercise both branches.
    CHECK(apart > 100);
    CHECK(touching > 100);
}

TEST_CASE("fast paths: with no tension, hypot and atan2 are exactly |fs| and pi/2") {
    for (const double fs : {1e-300, 4.9e-324, 1e-12, 0.37, 1.0, 3e8, 1.7e308}) {
        for (const double sign : {1.0, -1.0}) {
            const double v = sign * fs;
            for (const double ft : {0.0, -0.0}) {
                CHECK(same_bits(std::hypot(ft, v), std::abs(v)));
                CHECK(same_bits(std::atan2(std::abs(v), ft), 0.5 * std::numbers::pi));
            }
        }
    }
}

TEST_CASE("fast paths: SofteningInterface in compression with shear: the strength of the plain formula") {
    law::InterfaceMaterial im;
    im.effective_modulus = 70e9;
    im.tensile_strength = 40e6;
    im.shear_strength = 30e6;
    const law::SofteningInterface si(im);
    const auto p = si.make_params({0.2e-6, 0.25e-6, 0.45e-6, 0, 1});
    int checked = 0;
    for (const double squeeze : {0.0, 1e-12, 1e-10}) {
        for (const double slip_rate : {1e-3, -2e-2, 0.5}) {
            PairGeometry<2> g{Vec<2>(0.6, 0.8), 0.45e-6 - squeeze, -squeeze, 0.2e-6, 0.25e-6,
                              Vec<2>(-0.8, 0.6) * slip_rate, 0.0, 1e-9};
            law::SofteningInterface::State s;
            const auto r = si.compute<2>(g, p, s);
            CAPTURE(squeeze);
            CAPTURE(slip_rate);
            // Plain: ft = 0, so the force angle is atan2(|fs|, 0) and the peak Eq 14 at it.
            const double fs = -p.ks * slip_rate * g.dt;
            const double peak = law::SofteningInterface::peak_strength(p, std::atan2(std::abs(fs), 0.0));
            if (std::abs(fs) <= peak) {
                CHECK(same_bits(s.strength, peak));
                CHECK(same_bits(s.shear_force, fs));
                CHECK(r.outcome == PairOutcome::none);
                ++checked;
            }
        }
    }
    CHECK(checked >= 6);
}
