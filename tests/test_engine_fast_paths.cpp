// The engine's shortcuts must give the same bits as the plain path they replace:
//  - a law that rests when apart (law::rests_when_apart_v) is skipped after its gap alone;
//  - a bonded pair's contact is computed in its bond's pass (engine/pair_links.hpp), and a
//    contact with zero springs (law::is_inert) not at all;
//  - SofteningInterface skips hypot/atan2 when the pair carries no tension but some shear, and
//    skips Eq 14 altogether for a force clearly below the weaker of its two strengths.
// Each is checked against the plain computation: every pair through kin.geometry + law.compute.
#include "crackle/engine/pair_links.hpp"
#include "crackle/law/softening_interface.hpp"
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <type_traits>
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

TEST_CASE("fast paths: LinearContact with zero springs is inert, and is: zero force whatever the State") {
    static_assert(law::declares_inert_v<law::LinearContact>);
    static_assert(!law::declares_inert_v<law::ParallelBond>);
    const law::LinearContact lc(law::ContactMaterial{1e7, 4e6, 0.5});
    CHECK(law::is_inert<law::LinearContact>(law::LinearContact::Params{}));
    CHECK(law::is_inert<law::LinearContact>(law::LinearContact::Params{0.0, 0.0, 0.7}));
    CHECK_FALSE(law::is_inert<law::LinearContact>(lc.make_params({0.01, 0.01, 0.02, 0, 0})));
    CHECK_FALSE(law::is_inert<law::LinearContact>(law::LinearContact::Params{0.0, 1.0, 0.0}));
    for (const double friction : {0.0, 0.7})
        for (const double gap : {-1e-4, -1e-9, 0.0, 1e-6}) {
            PairGeometry<2> g{Vec<2>(0.6, -0.8), 0.02 + gap, gap, 0.01, 0.01, Vec<2>(0.3, -0.2), 4.0, 1e-6};
            law::LinearContact::State fresh, stale{5.0, -2.0, true};
            const law::LinearContact::Params p{0.0, 0.0, friction};
            const auto r0 = lc.compute<2>(g, p, fresh), r1 = lc.compute<2>(g, p, stale);
            CHECK(r0.force_on_j.isZero(0.0));
            CHECK(r1.force_on_j.isZero(0.0));
            CHECK((r0.moment_on_i == 0.0 && r0.moment_on_j == 0.0 && r1.moment_on_i == 0.0 && r1.moment_on_j == 0.0));
            CHECK((same_bits(fresh.normal_force, 0.0) && same_bits(fresh.shear_force, 0.0) && !fresh.sliding));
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
                CHECK(same_bits(law::SofteningInterface::strength_now(p, s), peak));
                CHECK(same_bits(s.shear_force, fs));
                CHECK(r.outcome == PairOutcome::none);
                ++checked;
            }
        }
    }
    CHECK(checked >= 6);
}

namespace {

// Eqs 14-16 as written before the shortcuts: hypot, atan2 and the strength on every call;
// returns the strength F_max it stored then (now law::SofteningInterface::strength_now).
double plain_interface(const law::SofteningInterface::Params& p, const PairGeometry<2>& g,
                       law::SofteningInterface::State& s, PairResult<2>& r) {
    using law::SofteningInterface;
    r = {};
    const Vec<2> t = tangent_of(g.normal);
    const double fn = p.kn * (g.distance - p.rest_distance - s.plastic_normal);
    double fs = s.shear_force - p.ks * g.relative_velocity.dot(t) * g.dt;
    double ft = std::max(fn, 0.0);
    const double f = std::hypot(ft, fs);
    const double peak = SofteningInterface::peak_strength(p, std::atan2(std::abs(fs), ft));
    const double strength = peak * SofteningInterface::residual(p, s);
    if (f > strength) {
        const double e = std::hypot(ft / p.kn, fs / p.ks);
        const double h = peak * e / p.plastic_limit;
        if (strength <= h) {
            const double up = s.plastic_displacement;
            s = {};
            s.plastic_displacement = std::max(up, p.plastic_limit);
            s.phase = law::InterfacePhase::failed;
            r.outcome = PairOutcome::failed;
            return 0.0;
        }
        const double lambda = (strength - h) / (f - h);
        s.plastic_normal += (1.0 - lambda) * ft / p.kn;
        s.plastic_shear -= (1.0 - lambda) * fs / p.ks;
        s.plastic_displacement += (1.0 - lambda) * e;
        ft *= lambda, fs *= lambda;
        if (s.phase == law::InterfacePhase::elastic) r.outcome = PairOutcome::yielded;
        s.phase = law::InterfacePhase::softening;
    }
    s.normal_force = fn > 0.0 ? -ft : -fn;
    s.shear_force = fs;
    r.force_on_j = s.normal_force * g.normal + s.shear_force * t;
    return peak * SofteningInterface::residual(p, s);
}

}  // namespace

TEST_CASE("fast paths: SofteningInterface below its weaker strength skips Eq 14 and gives the plain bits") {
    int inside = 0, yielded = 0, failed = 0, near = 0;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const double ratio : {0.5, 1.0, 1.6}) {  // shear / tensile strength: either one the weaker
        law::InterfaceMaterial im;
        im.effective_modulus = 70e9;
        im.tensile_strength = 40e6;
        im.shear_strength = ratio * 40e6;
        const law::SofteningInterface si(im);
        const auto p = si.make_params({0.2e-6, 0.25e-6, 0.45e-6, 0, 1});
        const double weakest = std::min(p.tensile_force, p.shear_force);
        for (int k = 0; k < 4000; ++k) {
            // Forces from 0 to 1.5 x the weaker strength, a quarter of them within 1e-9 of it.
            law::SofteningInterface::State s;
            if (k % 3 == 0) {  // softened already
                s.phase = law::InterfacePhase::softening;
                s.plastic_displacement = 0.6 * u(rng) * p.plastic_limit;
                s.plastic_normal = 0.5 * s.plastic_displacement;
            }
            const double res = law::SofteningInterface::residual(p, s);
            const double size = k % 4 == 0 ? weakest * res * (1.0 + 1e-9 * (2.0 * u(rng) - 1.0)) : 1.5 * u(rng) * weakest;
            const double a = 0.5 * std::numbers::pi * u(rng);
            const double ft = size * std::cos(a), fs0 = (u(rng) < 0.5 ? -1.0 : 1.0) * size * std::sin(a);
            const bool squeezed = k % 5 == 0;  // compression: only the shear is limited
            const double open = squeezed ? -1e-10 : ft / p.kn;
            s.shear_force = fs0;
            PairGeometry<2> g{Vec<2>(0.6, 0.8), p.rest_distance + s.plastic_normal + open, 0.0, 0.2e-6, 0.25e-6,
                              Vec<2>(-0.8, 0.6) * (1e-3 * (u(rng) - 0.5)), 0.0, 1e-9};
            auto plain = s;
            PairResult<2> rp;
            const double plain_strength = plain_interface(p, g, plain, rp);
            const auto r = si.compute<2>(g, p, s);
            CAPTURE(k);
            CHECK(r.outcome == rp.outcome);
            CHECK(same_bits(r.force_on_j.x(), rp.force_on_j.x()));
            CHECK(same_bits(r.force_on_j.y(), rp.force_on_j.y()));
            CHECK(same_bits(s.normal_force, plain.normal_force));
            CHECK(same_bits(s.shear_force, plain.shear_force));
            CHECK(same_bits(s.plastic_normal, plain.plastic_normal));
            CHECK(same_bits(s.plastic_shear, plain.plastic_shear));
            CHECK(same_bits(s.plastic_displacement, plain.plastic_displacement));
            CHECK(s.phase == plain.phase);
            // On demand, from the stored forces: the strength the plain path stored (the angle of
            // lambda x the trial forces may differ from the trial's in the last bit).
            CHECK(law::SofteningInterface::strength_now(p, s) == doctest::Approx(plain_strength).epsilon(1e-14));
            if (r.outcome == PairOutcome::none && std::hypot(s.normal_force, s.shear_force) < weakest * res) ++inside;
            if (r.outcome == PairOutcome::yielded) ++yielded;
            if (r.outcome == PairOutcome::failed) ++failed;
            if (k % 4 == 0) ++near;
        }
    }
    MESSAGE(inside << " elastic inside the weaker strength, " << yielded << " yielded, " << failed << " failed, "
                   << near << " within 1e-9 of it");
    CHECK(inside > 2000);
    CHECK(yielded > 1000);
    CHECK(failed > 0);
}

// ---- One pass for a bonded pair's bond and contact (engine/pair_links.hpp) ----------------
// The RVE's composition on a jiggled, stretched hex lattice: parallel bonds and interface
// pairs (every particle i % 5 == 0 is interface-bonded) that break as it goes, the contacts
// of touching pairs beside them. The plain computation: a contact that a live bond pair of
// the same (i, j) holds is computed in that bond's pass, from its geometry, its result added
// to the bond's before one scatter; every other contact in the contact pass; every law called.

namespace {

using Three = Model<Dim<2>, storage::SoA, neighbour::CellList,
                    Laws<law::LinearContact, law::ParallelBond, law::SofteningInterface>,
                    integrate::Leapfrog<damping::None>>;
using ContactSet = PairSet<law::LinearContact, 2>;

// The laws of the composition, bonds listed before the contact law: a bond that breaks in its
// pass hands its contact back before the contact's pass of the same step.
using BondsFirst = Model<Dim<2>, storage::SoA, neighbour::CellList,
                         Laws<law::ParallelBond, law::SofteningInterface, law::LinearContact>,
                         integrate::Leapfrog<damping::None>>;

template <class M = Three>
M stretched_lattice(law::ContactMode mode) {
    const double r = 1e-3;
    const auto lat = specimen::make_hex_lattice({10, 10, r, 2500.0, 0});
    law::LinearContact lc(law::ContactMaterial{2e8, 8e7, 0.5});
    lc.set_contact_mode(0, 0, mode);
    law::BondMaterial bm;
    bm.normal_stiffness = 1e8;
    bm.stiffness_ratio = 2.5;
    bm.tensile_strength = 1.5e5;
    bm.shear_strength = 2e5;
    law::InterfaceMaterial im;
    im.effective_modulus = 1e8;
    im.tensile_strength = 1e5;
    im.shear_strength = 1e5;
    M m = [&] {
        if constexpr (std::is_same_v<M, Three>) return M(lc, law::ParallelBond(bm), law::SofteningInterface(im));
        else return M(law::ParallelBond(bm), law::SofteningInterface(im), lc);
    }();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const auto& x : lat.positions) {
        ParticleSpec<2> s;
        s.position = x + 0.003 * r * Vec<2>(u(rng), u(rng));
        s.radius = r;
        s.density = 2500.0;
        s.velocity = {60.0 * (x.x() - 0.01) + 0.02 * u(rng), 0.02 * u(rng)};
        m.add_particle(s);
    }
    for (std::size_t i = 0; i < m.size(); ++i) m.particles().spin[i] = 20.0 * u(rng);
    for (const auto& [i, j] : lat.neighbours) {
        if (i % 5 == 0 || j % 5 == 0) m.template bond<law::SofteningInterface>(i, j);
        else m.template bond<law::ParallelBond>(i, j);
    }
    m.use_critical_fraction(0.5);
    return m;
}

struct Loads {
    std::vector<Vec<2>> f;
    std::vector<double> t;
};

template <class Law>
void add_plain(const Law& law, const typename Law::Params& p, typename Law::State& s, const PairGeometry<2>& g,
               PairResult<2>& r) {
    const auto q = law.template compute<2>(g, p, s);
    r.force_on_j += q.force_on_j;
    r.moment_on_i += q.moment_on_i;
    r.moment_on_j += q.moment_on_j;
    if (q.outcome != PairOutcome::none) r.outcome = q.outcome;
}

void scatter(Loads& l, std::uint32_t i, std::uint32_t j, const PairGeometry<2>& g, const PairResult<2>& r) {
    Spin<2> ti, tj;
    pair_torques(g, r, ti, tj);
    l.f[i] += -r.force_on_j, l.f[j] += r.force_on_j;
    l.t[i] += ti, l.t[j] += tj;
}

// The plain fused computation on copies of the states (`contact_states` comes back advanced).
Loads plain_fused(Three& m, std::vector<law::LinearContact::State>& contact_states) {
    const auto kin = m.kinematics();
    const double dt = m.dt();
    Loads l{std::vector<Vec<2>>(m.size(), Vec<2>::Zero()), std::vector<double>(m.size(), 0.0)};
    const auto& c = m.pair_set<law::LinearContact>();
    contact_states = c.state;
    auto held = [&](std::uint32_t i, std::uint32_t j) {
        return m.pair_set<law::ParallelBond>().find(i, j) || m.pair_set<law::SofteningInterface>().find(i, j);
    };
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (c.removed[k] || held(c.first[k], c.second[k])) continue;
        const auto g = kin.geometry(c.first[k], c.second[k], dt);
        PairResult<2> r;
        add_plain(c.law, c.params[k], contact_states[k], g, r);
        scatter(l, c.first[k], c.second[k], g, r);
    }
    auto bonds = [&](const auto& set) {
        auto states = set.state;
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (set.removed[k]) continue;
            const auto i = set.first[k], j = set.second[k];
            const auto g = kin.geometry(i, j, dt);
            PairResult<2> r = set.law.template compute<2>(g, set.params[k], states[k]);
            for (std::size_t q = 0; q < c.size(); ++q)
                if (c.first[q] == i && c.second[q] == j) add_plain(c.law, c.params[q], contact_states[q], g, r);
            scatter(l, i, j, g, r);
        }
    };
    bonds(m.pair_set<law::ParallelBond>());
    bonds(m.pair_set<law::SofteningInterface>());
    return l;
}

// The engine's loops on copies of the sets: serial (threaded = false) or slots + gather.
template <bool Linked>
Loads engine_loops(Three& m, bool threaded, std::vector<law::LinearContact::State>& contact_states) {
    auto c = m.pair_set<law::LinearContact>();
    auto b = m.pair_set<law::ParallelBond>();
    auto s = m.pair_set<law::SofteningInterface>();
    PairLinks<2, law::LinearContact, law::ParallelBond, law::SofteningInterface> links;
    links.refresh(c, b, s);
    auto hook = [&]<std::size_t I>(std::integral_constant<std::size_t, I>) {
        if constexpr (Linked) return links.hook<I>(c, b, s);
        else return NoLinks{};
    };
    const auto kin = m.kinematics();
    const double dt = m.dt();
    const std::size_t n = m.size();
    Loads l{std::vector<Vec<2>>(n, Vec<2>::Zero()), std::vector<double>(n, 0.0)};
    auto none = [](std::size_t, PairOutcome) {};
    if (!threaded) {
        scatter_pair_forces(c, kin, dt, l.f.data(), l.t.data(), none, hook(std::integral_constant<std::size_t, 0>{}));
        scatter_pair_forces(b, kin, dt, l.f.data(), l.t.data(), none, hook(std::integral_constant<std::size_t, 1>{}));
        scatter_pair_forces(s, kin, dt, l.f.data(), l.t.data(), none, hook(std::integral_constant<std::size_t, 2>{}));
    } else {
        // The CSR as the engine builds it (engine/gather_slots.hpp): the contact pass writes only
        // the slots of the contacts it lists, and the gather reads only those.
        if constexpr (Linked) {
            const auto listed = links.contact_pass();
            c.prepare_slots(n, links.pass_key(c, b, s), [&](std::size_t k) {
                return !std::binary_search(listed.begin(), listed.end(), static_cast<std::uint32_t>(k));
            });
        } else {
            c.prepare_slots(n);
        }
        b.prepare_slots(n), s.prepare_slots(n);
        std::vector<PendingOutcome> out;
        compute_pair_slots(c, kin, dt, out, 0, hook(std::integral_constant<std::size_t, 0>{}));
        compute_pair_slots(b, kin, dt, out, 1, hook(std::integral_constant<std::size_t, 1>{}));
        compute_pair_slots(s, kin, dt, out, 2, hook(std::integral_constant<std::size_t, 2>{}));
        gather_pair_forces<true>(n, l.f.data(), l.t.data(), c, b, s);
    }
    contact_states = c.state;
    return l;
}

bool same_loads(const Loads& a, const Loads& b) {
    for (std::size_t i = 0; i < a.f.size(); ++i)
        if (!same_bits(a.f[i].x(), b.f[i].x()) || !same_bits(a.f[i].y(), b.f[i].y()) || !same_bits(a.t[i], b.t[i]))
            return false;
    return true;
}

bool same_contact_states(const std::vector<law::LinearContact::State>& a,
                         const std::vector<law::LinearContact::State>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (!same_bits(a[k].normal_force, b[k].normal_force) || !same_bits(a[k].shear_force, b[k].shear_force) ||
            a[k].sliding != b[k].sliding)
            return false;
    return true;
}

// Largest |a - b| over particles, relative to the largest |b|.
double relative_gap(const Loads& a, const Loads& b) {
    double d = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < a.f.size(); ++i) {
        d = std::max(d, (a.f[i] - b.f[i]).norm());
        scale = std::max(scale, b.f[i].norm());
    }
    return d / scale;
}

}  // namespace

TEST_CASE("fast paths: a bonded pair's contact in its bond's pass: the plain fused computation, bit for bit, "
          "serial and threaded; the contact takes over when its bond breaks") {
    for (const auto mode : {law::ContactMode::always, law::ContactMode::unbonded}) {
        CAPTURE(static_cast<int>(mode));
        Three m = stretched_lattice(mode);
        m.set_threads(2);
        std::size_t fused = 0, taken_over = 0, inert = 0;
        double unfused_gap = 0.0;
        const std::size_t linked0 = m.linked_contacts();
        CHECK(linked0 > 100);
        for (int step = 0; step < 160; ++step) {
            CAPTURE(step);
            if (step == 40) m.pair_set<law::ParallelBond>().mark_removed(7);  // by hand: its contact must take over
            m.compute_forces();  // rebuilds first where the model is dirty
            std::vector<law::LinearContact::State> s0, s1, s2, s3;
            const Loads plain = plain_fused(m, s0);
            const Loads serial = engine_loops<true>(m, false, s1);
            const Loads threaded = engine_loops<true>(m, true, s2);
            REQUIRE(same_loads(plain, serial));
            REQUIRE(same_loads(plain, threaded));
            REQUIRE(same_contact_states(s0, s1));
            REQUIRE(same_contact_states(s0, s2));
            // The old order (each law in its own pass): the same forces to rounding.
            const Loads unfused = engine_loops<false>(m, false, s3);
            REQUIRE(same_contact_states(s0, s3));
            unfused_gap = std::max(unfused_gap, relative_gap(unfused, plain));
            // What the scene exercised: touching contacts computed in a bond's pass, contacts
            // back in their own pass after a break, zero-spring contacts.
            const auto& c = m.pair_set<law::LinearContact>();
            const auto& b = m.pair_set<law::ParallelBond>();
            for (std::size_t k = 0; k < c.size(); ++k) {
                if (m.geometry(c.first[k], c.second[k]).gap >= 0.0) continue;
                const auto kb = b.find(c.first[k], c.second[k]);
                const bool held = kb || m.pair_set<law::SofteningInterface>().find(c.first[k], c.second[k]);
                fused += held;
                inert += law::LinearContact::is_inert(c.params[k]);
                for (std::size_t q = 0; q < b.size(); ++q)
                    taken_over += b.removed[q] && b.first[q] == c.first[k] && b.second[q] == c.second[k];
            }
            m.step();
        }
        CHECK(m.events().size() > 10);
        CHECK(m.linked_contacts() < linked0);
        CHECK(fused > 1000);
        CHECK(taken_over > 20);
        if (mode == law::ContactMode::unbonded) CHECK(inert > 1000);
        else CHECK(inert == 0);
        CHECK(unfused_gap < 1e-12);
        MESSAGE("events ", m.events().size(), ", fused ", fused, ", taken over ", taken_over, ", inert ", inert,
                ", largest relative force difference against separate passes ", unfused_gap);
    }
}

TEST_CASE("fast paths: the fused composition steps to the same bits on 1 and 2 threads, through breaks") {
    Three a = stretched_lattice(law::ContactMode::always), b = stretched_lattice(law::ContactMode::always);
    b.set_threads(2);
    for (int step = 0; step < 300; ++step) {
        a.step(), b.step();
        if (step % 50 != 49) continue;
        for (std::size_t i = 0; i < a.size(); ++i) {
            REQUIRE(same_bits(a.particles().position[i].x(), b.particles().position[i].x()));
            REQUIRE(same_bits(a.particles().position[i].y(), b.particles().position[i].y()));
            REQUIRE(same_bits(a.particles().spin[i], b.particles().spin[i]));
        }
    }
    CHECK(a.events().size() > 10);
    // The 2-thread gather leaves out of its CSR the contacts computed in their bond's pass and
    // the removed pairs (Model::prepare_gather), through the breaks above, at the same bits.
    auto& contacts = b.pair_set<law::LinearContact>();
    const std::size_t linked = b.linked_contacts();
    MESSAGE("contacts ", contacts.size(), ", linked now ", linked, ", CSR entries ", contacts.gathered_entries());
    CHECK(linked > 0);
    CHECK(contacts.gathered_entries() <= 2 * (contacts.size() - linked));
    const auto& bonds = b.pair_set<law::ParallelBond>();
    CHECK(bonds.removed_count() > 0);
    CHECK(bonds.gathered_entries() < 2 * bonds.size());
    REQUIRE(a.events().size() == b.events().size());
    for (std::size_t e = 0; e < a.events().size(); ++e) {
        CHECK(a.events().events()[e].step == b.events().events()[e].step);
        CHECK(a.events().events()[e].i == b.events().events()[e].i);
    }
}

TEST_CASE("fast paths: with the bond laws before the contact law, 1 and 2 threads step to the same bits through "
          "breaks, and a broken bond's contact acts once in the step it breaks") {
    BondsFirst a = stretched_lattice<BondsFirst>(law::ContactMode::always);
    BondsFirst b = stretched_lattice<BondsFirst>(law::ContactMode::always);
    b.set_threads(2);
    for (int step = 0; step < 300; ++step) {
        CAPTURE(step);
        a.step(), b.step();
        for (std::size_t i = 0; i < a.size(); ++i) {
            REQUIRE(same_bits(a.particles().position[i].x(), b.particles().position[i].x()));
            REQUIRE(same_bits(a.particles().position[i].y(), b.particles().position[i].y()));
            REQUIRE(same_bits(a.particles().spin[i], b.particles().spin[i]));
        }
    }
    CHECK(a.pair_set<law::ParallelBond>().removed_count() > 0);
    CHECK(a.events().size() == b.events().size());
}
