// Linear contact with Coulomb friction (paper Eqs 1-4) between two discs, against hand
// calculation: series stiffness, normal force, incremental shear up to the friction limit,
// reset on separation, lever-arm torques and action = reaction.
#include "test_support.hpp"

#include <doctest/doctest.h>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

// Two discs of different size and material, both held (fix_all) so their motion is
// prescribed: i (phase 0) at the origin, j (phase 1) on +x with overlap `overlap`.
//   phase 0: kn = 3e7, ks = 1.5e7 N/m, friction 0.8
//   phase 1: kn = 1.5e7, ks = 0.75e7 N/m, friction 0.5
// Series rule (Eqs 3-4): kn = 3e7 * 1.5e7 / 4.5e7 = 1e7 N/m, ks = 1.5e7 * 0.75e7 / 2.25e7 = 5e6 N/m;
// friction = min(0.8, 0.5) = 0.5.
constexpr double ri = 0.01, rj = 0.02, rho = 2500.0;
constexpr double kn_pair = 1.0e7, ks_pair = 5.0e6, mu = 0.5;

using M = test::ContactModel<>;

M two_discs(double overlap) {
    law::LinearContact lc;
    lc.set_material(0, {3.0e7, 1.5e7, 0.8});
    lc.set_material(1, {1.5e7, 0.75e7, 0.5});
    M m(lc);
    m.add_particle({{0.0, 0.0}, ri, rho, 0});
    m.add_particle({{ri + rj - overlap, 0.0}, rj, rho, 1});
    for (std::size_t k = 0; k < 2; ++k) m.particles().fixity[k] = fix_all;
    // Critical step (Eq 27): disc i, m = 2500 pi 1e-4 = 0.785 kg, k_tran = kn + ks = 1.5e7 N/m:
    // sqrt(0.785 / 1.5e7) = 2.29e-4 s; dt = 1e-4 s is below 0.8 x that.
    m.set_time_step(1.0e-4);
    return m;
}

}  // namespace

TEST_CASE("contact: series stiffness and friction of the pair (Eqs 3-4)") {
    auto m = two_discs(1.0e-5);
    m.compute_forces();
    const auto& set = m.pair_set<law::LinearContact>();
    REQUIRE(set.size() == 1);
    // Exact in floating point for these values: 4.5e14 / 4.5e7 and 1.125e14 / 2.25e7.
    CHECK(set.params[0].kn == kn_pair);
    CHECK(set.params[0].ks == ks_pair);
    CHECK(set.params[0].friction == mu);
    // The rule itself, including a zero spring (no stiffness in series with nothing).
    CHECK(law::series_stiffness(2.0, 2.0) == 1.0);
    CHECK(law::series_stiffness(3.0, 0.0) == 0.0);
}

TEST_CASE("contact: normal force = kn x overlap, on i = - on j (Eq 1)") {
    const double overlap = 1.0e-5;
    auto m = two_discs(overlap);
    m.compute_forces();
    const auto& p = m.particles();
    // Hand: 1e7 N/m x 1e-5 m = 100 N, pushing j along +x and i along -x. The overlap the
    // engine sees is r_i + r_j - |x_j - x_i| with |x_j - x_i| = 0.03 - 1e-5 rounded, so
    // 1e-12 relative (rounding of 0.02999 relative to the 1e-5 overlap is ~1e-13).
    const double d = (p.position[1] - p.position[0]).norm();
    const double fn = kn_pair * (ri + rj - d);
    CHECK(rel_diff(fn, 100.0) < 1e-9);
    CHECK(rel_diff(p.force[1].x(), fn) < 1e-12);
    CHECK(p.force[1].y() == 0.0);
    CHECK(p.force[0].x() == -p.force[1].x());
    CHECK(p.force[0].y() == -p.force[1].y());
    // No shear, so no torque.
    CHECK(p.torque[0] == 0.0);
    CHECK(p.torque[1] == 0.0);
    const auto& s = m.pair_set<law::LinearContact>().state[0];
    CHECK(rel_diff(s.normal_force, fn) < 1e-12);
    CHECK(s.shear_force == 0.0);
    CHECK_FALSE(s.sliding);
    // Strain energy 1/2 kn overlap^2 = 0.5 x 1e7 x 1e-10 = 5e-4 J.
    CHECK(rel_diff(measure::strain_energy(m), 0.5 * fn * fn / kn_pair) < 1e-12);
    CHECK(rel_diff(measure::strain_energy(m), 5.0e-4) < 1e-9);
}

TEST_CASE("contact: no force across a gap, no pair beyond the skin") {
    // Gap 1e-4 m: inside the Verlet skin (0.25 x r_min = 2.5e-3 m), so the pair is a
    // candidate, but it carries nothing.
    auto m = two_discs(-1.0e-4);
    m.compute_forces();
    CHECK(m.pair_set<law::LinearContact>().size() == 1);
    CHECK(m.particles().force[0].norm() == 0.0);
    CHECK(m.particles().force[1].norm() == 0.0);
    // Gap 5e-3 m: beyond the skin, no candidate at all.
    auto far = two_discs(-5.0e-3);
    far.compute_forces();
    CHECK(far.pair_set<law::LinearContact>().size() == 0);
}

TEST_CASE("contact: shear = ks x shear displacement up to mu Fn, then capped and sliding") {
    const double overlap = 1.0e-5;
    auto m = two_discs(overlap);
    auto& p = m.particles();
    const double dt = m.dt();
    // j slides along +y (the pair's tangent t = (-n_y, n_x) = +y) at u = 3e-4 m/s:
    // Δus per step = u dt = 3e-8 m, shear increment ks u dt = 0.15 N per step.
    const double u = 3.0e-4;
    p.velocity[1] = {0.0, u};
    const auto& set = m.pair_set<law::LinearContact>();
    // Coulomb limit mu Fn ~ 0.5 x 100 N = 50 N (Fn falls by ~2e-4 relative as j slides,
    // since the centre distance grows by y^2 / 2d). 333 increments give 49.95 N < 49.99 N,
    // 334 give 50.1 N: sliding starts in step 333 (0-based), the 334th.
    int first_slide = -1;
    for (int s = 0; s < 400; ++s) {
        const Vec<2> xi = p.position[0], xj = p.position[1];  // positions the step computes with
        m.step();
        const auto& st = set.state[0];
        const double d = (xj - xi).norm();
        const double gap = d - ri - rj;
        const double fn = -kn_pair * gap;
        CAPTURE(s);
        // Normal force from the overlap at the step's geometry (1e-9: rounding of d - 0.03).
        CHECK(rel_diff(st.normal_force, fn) < 1e-9);
        if (!st.sliding) {
            REQUIRE(first_slide < 0);
            // Elastic: Fs = -ks Δus, Δus = (s+1) u dt. The tangent turns by y/d <= 3.4e-4 rad,
            // so the increments shrink by cos(theta) >= 1 - 6e-8: 1e-6 relative.
            const double dus = (s + 1) * u * dt;
            CHECK(rel_diff(st.shear_force, -ks_pair * dus) < 1e-6);
        } else {
            if (first_slide < 0) first_slide = s;
            // Capped at mu Fn exactly, opposing j's motion (force on j along -t = -y).
            CHECK(rel_diff(st.shear_force, -mu * st.normal_force) < 1e-14);
        }
        // Force on j = Fn n + Fs t at the step's geometry; on i the exact negative.
        const Vec<2> n = (xj - xi) / d, t{-n.y(), n.x()};
        const Vec<2> fj = st.normal_force * n + st.shear_force * t;
        CHECK((p.force[1] - fj).norm() < 1e-12 * fj.norm());
        CHECK(p.force[0].x() == -p.force[1].x());
        CHECK(p.force[0].y() == -p.force[1].y());
        // Lever-arm torques: both discs get -(r + gap/2) Fs (the force acts at the middle of
        // the overlap). With Fs < 0 both are positive: j is dragged down on its left side,
        // i up on its right side, so both turn anticlockwise.
        CHECK(rel_diff(p.torque[0], -(ri + 0.5 * gap) * st.shear_force) < 1e-12);
        CHECK(rel_diff(p.torque[1], -(rj + 0.5 * gap) * st.shear_force) < 1e-12);
        CHECK(p.torque[0] > 0.0);
        CHECK(p.torque[1] > 0.0);
    }
    CHECK(first_slide == 333);
    // Hand values once sliding: |Fs| = 0.5 x Fn, Fn within 3e-4 of 100 N; torques ~ r x 50 N.
    const auto& st = set.state[0];
    CHECK(std::abs(st.shear_force + 50.0) < 50.0 * 3e-4);
    CHECK(std::abs(p.torque[1] - 0.02 * 50.0) < 1.0 * 1e-3);
    CHECK(std::abs(p.torque[0] - 0.01 * 50.0) < 0.5 * 1e-3);

    // Reverse: unloading is elastic with ks from the capped force (the history kept is
    // the capped value, not the trial one): one step back gives -mu Fn + ks u dt.
    const double capped = st.shear_force;
    p.velocity[1] = {0.0, -u};
    m.step();
    CHECK_FALSE(st.sliding);
    CHECK(rel_diff(st.shear_force, capped + ks_pair * u * dt) < 1e-6);
}

TEST_CASE("contact: shear from spin uses the lever arms r + gap/2") {
    // Both discs spin anticlockwise at w with their centres held: the contact point of j (on
    // its left) moves -y at w lj, that of i (on its right) +y at w li, li = ri + gap/2,
    // lj = rj + gap/2, so Δus = -w (li + lj) dt = -w d dt per step with d the centre
    // distance, and the shear force on j grows along +t = +y by ks w d dt a step.
    // Here d = 0.02999 m, w = 1e-3 rad/s, dt = 1e-4 s: 5e6 x 1e-3 x 0.02999 x 1e-4 = 1.4995e-5 N
    // a step.
    const double overlap = 1.0e-5;
    auto m = two_discs(overlap);
    auto& p = m.particles();
    const double w = 1.0e-3;
    p.spin[0] = p.spin[1] = w;
    m.run(10);
    const double d = (p.position[1] - p.position[0]).norm();
    const auto& st = m.pair_set<law::LinearContact>().state[0];
    // 1e-12: ten equal increments, geometry unchanged. Lever arms r without the half gap would
    // be off by overlap / (2 d) = 1.7e-4.
    CHECK(rel_diff(st.shear_force, 10.0 * ks_pair * w * d * m.dt()) < 1e-12);
    CHECK(st.shear_force > 0.0);
    CHECK_FALSE(st.sliding);
    CHECK(rel_diff(p.force[1].y(), st.shear_force) < 1e-15);
}

TEST_CASE("contact: separation resets the shear history") {
    const double overlap = 1.0e-5;
    auto m = two_discs(overlap);
    auto& p = m.particles();
    const auto& set = m.pair_set<law::LinearContact>();
    p.velocity[1] = {0.0, 3.0e-4};
    m.run(100);
    REQUIRE(set.state[0].shear_force < -10.0);  // about -100 x 0.15 N = -15 N
    // Pull j out of contact (by hand: 2e-5 m, well inside the skin, so the pair stays a
    // candidate): the pair carries nothing and forgets its shear force.
    p.velocity[1] = Vec<2>::Zero();
    p.position[1].x() += 2.0 * overlap;
    m.step();
    CHECK(set.size() == 1);
    CHECK(set.state[0].normal_force == 0.0);
    CHECK(set.state[0].shear_force == 0.0);
    CHECK_FALSE(set.state[0].sliding);
    CHECK(p.force[1].norm() == 0.0);
    CHECK(p.torque[1] == 0.0);
    CHECK(measure::strain_energy(m) == 0.0);
    // Back into overlap without tangential motion: normal force again, shear starts from 0.
    p.position[1].x() -= 2.0 * overlap;
    m.step();
    const double d = (p.position[1] - p.position[0]).norm();
    CHECK(set.state[0].shear_force == 0.0);
    CHECK(rel_diff(set.state[0].normal_force, kn_pair * (ri + rj - d)) < 1e-9);
}

TEST_CASE("contact: two threads give the same forces as one") {
    auto a = two_discs(1.0e-5), b = two_discs(1.0e-5);
    b.set_threads(2);
    a.particles().velocity[1] = b.particles().velocity[1] = {0.0, 3.0e-4};
    for (int s = 0; s < 400; ++s) {
        a.step();
        b.step();
    }
    for (std::size_t k = 0; k < 2; ++k) {
        CHECK(a.particles().force[k] == b.particles().force[k]);
        CHECK(a.particles().torque[k] == b.particles().torque[k]);
    }
    CHECK(a.pair_set<law::LinearContact>().state[0].shear_force ==
          b.pair_set<law::LinearContact>().state[0].shear_force);
}

TEST_CASE("contact: a phase pair in ContactMode::never carries nothing; back to always it is Eq 1 again") {
    const double overlap = 1.0e-5;
    auto m = two_discs(overlap);
    auto& lc = m.law<law::LinearContact>();
    CHECK(lc.contact_mode(0, 1) == law::ContactMode::always);
    lc.set_contact_mode(1, 0, law::ContactMode::never);  // either order names the pair
    CHECK(lc.contact_mode(0, 1) == law::ContactMode::never);
    CHECK(lc.contact_mode(0, 0) == law::ContactMode::always);
    CHECK(lc.contact_mode(1, 1) == law::ContactMode::always);
    CHECK_FALSE(lc.leaves_any_bonded());
    m.refresh_params<law::LinearContact>();
    m.compute_forces();
    const auto& set = m.pair_set<law::LinearContact>();
    REQUIRE(set.size() == 1);
    CHECK(set.params[0].kn == 0.0);
    CHECK(set.params[0].ks == 0.0);
    CHECK(m.particles().force[0].norm() == 0.0);
    CHECK(m.particles().force[1].norm() == 0.0);
    // Sliding with no springs builds no shear force either.
    m.particles().velocity[1] = {0.0, 3.0e-4};
    m.run(10);
    CHECK(set.state[0].shear_force == 0.0);
    CHECK(m.particles().force[1].norm() == 0.0);
    // Back to always (unbonded first: the table holds a phase pair once): Eq 1's 100 N.
    lc.set_contact_mode(0, 1, law::ContactMode::unbonded);
    CHECK(lc.leaves_any_bonded());
    lc.set_contact_mode(0, 1, law::ContactMode::always);
    CHECK(lc.contact_mode(0, 1) == law::ContactMode::always);
    CHECK_FALSE(lc.leaves_any_bonded());
    m.particles().velocity[1] = {0.0, 0.0};
    m.refresh_params<law::LinearContact>();
    m.compute_forces();
    CHECK(set.params[0].kn == kn_pair);
    const auto& p = m.particles();
    const double fn = kn_pair * (ri + rj - (p.position[1] - p.position[0]).norm());
    CHECK(rel_diff(p.force[1].norm(), fn) < 1e-12);  // j moved along y: the normal tilted by 1e-5 rad
    CHECK(rel_diff(fn, 100.0) < 1e-6);
}

TEST_CASE("contact: ContactMode::unbonded leaves a bonded pair to its bond until the bond breaks") {
    // As test_core_bond's "after breaking" case: discs r = 1e-3 m bonded with an overlap of
    // 1e-5 m, j pulled apart; the bond (kn_bar A = 2e9 N/m, sigma_c 5 MPa, A = 2e-3 m) breaks
    // at 5e-6 m of opening, in step 21, while the discs still overlap. Contact kn 1e8 N/m.
    // Unbonded mode: the force is the bond's alone before, zero in the breaking step (the
    // contact is still left to the bond), and the contact's kn x overlap alone from the next
    // step on (the break makes the Model rebuild, which gives the contact its Params back).
    const double r = 1.0e-3, overlap0 = 1.0e-5, sigma_c = 5.0e6, kc = 1.0e8, kb = 2.0e9, dt = 1.0e-7;
    law::LinearContact lc(law::ContactMaterial{2.0 * kc, 2.0 * kc, 0.5});
    lc.set_contact_mode(0, 0, law::ContactMode::unbonded);
    law::BondMaterial bm;
    bm.normal_stiffness = kb;
    bm.tensile_strength = sigma_c;
    test::BondedContactModel<> m(lc, law::ParallelBond(bm));
    m.add_particle({{0.0, 0.0}, r, rho, 0});
    m.add_particle({{2.0 * r - overlap0, 0.0}, r, rho, 0});
    for (std::size_t k = 0; k < 2; ++k) m.particles().fixity[k] = fix_all;
    m.bond<law::ParallelBond>(0, 1);
    m.set_time_step(dt);  // critical: sqrt(7.85e-3 kg / 4e9 N/m) ~ 1.4e-6 s
    auto& p = m.particles();
    const double step_du = sigma_c / (kb / 2.0e-3) / 20.5;
    p.velocity[1] = {step_du / dt, 0.0};
    const auto& contacts = m.pair_set<law::LinearContact>();
    for (int s = 0; s < 30; ++s) {
        const double d = (p.position[1] - p.position[0]).norm();
        m.step();
        CAPTURE(s);
        REQUIRE(contacts.size() == 1);
        const double contact = kc * (2.0 * r - d), bond = kb * (2.0 * r - overlap0 - d);
        if (s < 21) {
            CHECK(contacts.params[0].kn == 0.0);
            CHECK(std::abs(p.force[1].x() - bond) < 1e-6);
        } else if (s == 21) {
            CHECK(p.force[1].x() == 0.0);
        } else {
            CHECK(contacts.params[0].kn == kc);
            CHECK(std::abs(p.force[1].x() - contact) < 1e-6);
            CHECK(p.force[1].x() > 0.0);
        }
    }
    REQUIRE(m.events().size() == 1);
    CHECK(m.events().events()[0].step == 21);
    // Always (the default): contact and bond in parallel from the start.
    law::LinearContact both(law::ContactMaterial{2.0 * kc, 2.0 * kc, 0.5});
    test::BondedContactModel<> m2(both, law::ParallelBond(bm));
    m2.add_particle({{0.0, 0.0}, r, rho, 0});
    m2.add_particle({{2.0 * r - overlap0, 0.0}, r, rho, 0});
    m2.bond<law::ParallelBond>(0, 1);
    m2.set_time_step(dt);
    m2.compute_forces();
    CHECK(rel_diff(m2.particles().force[1].x(), kc * overlap0) < 1e-6);
}
