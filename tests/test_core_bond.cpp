// Parallel bond (paper Eqs 5-13; Potyondy & Cundall 2004) between two discs, against hand
// calculation: normal, shear and bending stiffness, the Eq 12 peak stress, breakage in
// tension and shear at the analytic load, the event it records, the contact that takes
// over, the radius multiplier and the stiffness rules.
#include "test_support.hpp"

#include <doctest/doctest.h>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

constexpr double rho = 2500.0;
constexpr double kn_bar = 1.0e12;  // Pa/m
constexpr double dt = 2.0e-8;      // s

// kn = 1e12 Pa/m, ks = kn / 2 (stiffness ratio 2); strengths given per test.
law::BondMaterial material(double tensile = INFINITY, double shear = INFINITY) {
    law::BondMaterial b;
    b.normal_stiffness_per_area = kn_bar;
    b.stiffness_ratio = 2.0;
    b.tensile_strength = tensile;
    b.shear_strength = shear;
    return b;
}

// Two held discs (fix_all: velocities and spins are prescribed), i at the origin and j on +x,
// touching, bonded: the bond's rest distance is ri + rj, so it starts unloaded.
template <class M>
void add_pair(M& m, double ri, double rj, std::uint16_t phase_i = 0, std::uint16_t phase_j = 0) {
    m.add_particle({{0.0, 0.0}, ri, rho, phase_i});
    m.add_particle({{ri + rj, 0.0}, rj, rho, phase_j});
    for (std::size_t k = 0; k < 2; ++k) m.particles().fixity[k] = fix_all;
    m.template bond<law::ParallelBond>(0, 1);
    // Critical step for r = 1e-3 m discs: m = 2500 pi 1e-6 = 7.854e-3 kg, k_tran = (1e12 + 5e11)
    // x 2e-3 = 3e9 N/m: sqrt(m / k_tran) = 1.62e-6 s; k_rot = ks A r^2 + kn I = 1000 + 666.7 N m:
    // sqrt(I / k_rot) = 1.53e-6 s. dt = 2e-8 s is far below that (fine increments).
    m.set_time_step(dt);
}

using B = test::BondModel<>;

}  // namespace

TEST_CASE("bond: geometry and stiffness of the cross section (Eqs 8-9)") {
    B m{law::ParallelBond(material())};
    add_pair(m, 1.0e-3, 1.5e-3);
    const auto& pp = m.pair_set<law::ParallelBond>().params[0];
    // R = min(ri, rj) = 1e-3 m; A = 2 R t = 2e-3 m^2; I = 2/3 R^3 t = 6.667e-10 m^4.
    CHECK(rel_diff(pp.radius, 1.0e-3) < 1e-15);
    CHECK(rel_diff(pp.area(), 2.0e-3) < 1e-15);
    CHECK(rel_diff(pp.inertia(), 2.0 / 3.0 * 1.0e-9) < 1e-15);
    CHECK(rel_diff(pp.kn_area, 2.0e9) < 1e-15);
    CHECK(rel_diff(pp.ks_area, 1.0e9) < 1e-15);
    CHECK(rel_diff(pp.kn_inertia, 1.0e12 * 2.0 / 3.0 * 1.0e-9) < 1e-15);
    CHECK(rel_diff(pp.rest_distance, 2.5e-3) < 1e-15);
}

TEST_CASE("bond: pure normal displacement, F = kn A Δu (Eq 5)") {
    B m{law::ParallelBond(material())};
    add_pair(m, 1.0e-3, 1.0e-3);
    auto& p = m.particles();
    const double knA = 2.0e9;  // N/m
    for (const double du : {1.0e-7, -1.0e-7, 3.0e-6}) {
        CAPTURE(du);
        p.position[1] = {2.0e-3 + du, 0.0};
        const auto r = m.pair_force<law::ParallelBond>(0);
        // Hand: tension du = 1e-7 m -> 200 N pulling j back (-x); compression pushes it out.
        // 1e-9: du is recovered from x_j - 2e-3 with rounding ~4e-19 m.
        CHECK(rel_diff(r.force_on_j.x(), -knA * du) < 1e-9);
        CHECK(r.force_on_j.y() == 0.0);
        CHECK(r.moment_on_j == 0.0);
        CHECK(r.outcome == PairOutcome::none);
    }
    // The same through the step: j pulled at constant velocity, Fn total after s moves.
    p.position[1] = {2.0e-3, 0.0};
    const double u = 1.0;  // m/s, 2e-8 m per step
    p.velocity[1] = {u, 0.0};
    m.run(50);
    // The last step computed with 49 moves done: Fn = -kn A x 49 u dt (compression positive).
    const auto& st = m.pair_set<law::ParallelBond>().state[0];
    CHECK(rel_diff(st.normal_force, -knA * 49.0 * u * dt) < 1e-9);
    CHECK(rel_diff(p.force[1].x(), -knA * 49.0 * u * dt) < 1e-9);
    CHECK(p.force[0].x() == -p.force[1].x());
    // Strain energy 1/2 Fn^2 / (kn A).
    CHECK(rel_diff(measure::strain_energy(m), 0.5 * st.normal_force * st.normal_force / knA) < 1e-12);
}

TEST_CASE("bond: pure shear, Fs = ks A Δus (Eq 6)") {
    // Both discs spin anticlockwise at w with their centres held: the surfaces slide past
    // each other by Δus = w (ri + rj) dt per step with no change of geometry (pure shear).
    // j's contact point moves -y relative to i's, so the shear force on j is +y.
    B m{law::ParallelBond(material())};
    add_pair(m, 1.0e-3, 1.5e-3);
    auto& p = m.particles();
    const double w = 100.0;  // rad/s
    p.spin[0] = p.spin[1] = w;
    const int steps = 40;
    m.run(steps);
    const double dus = steps * w * 2.5e-3 * dt;  // 40 x 100 x 2.5e-3 x 2e-8 = 2e-7 m
    const double ksA = 1.0e9;
    const auto& st = m.pair_set<law::ParallelBond>().state[0];
    // 1e-12: a sum of 40 equal increments.
    CHECK(rel_diff(st.shear_force, ksA * dus) < 1e-12);  // 200 N
    CHECK(rel_diff(st.shear_force, 200.0) < 1e-12);
    CHECK(st.normal_force == 0.0);
    CHECK(st.moment == 0.0);
    CHECK(p.force[1].x() == 0.0);
    CHECK(rel_diff(p.force[1].y(), st.shear_force) < 1e-15);
    CHECK(p.force[0].y() == -p.force[1].y());
    // Lever arms r (gap 0): torques -r Fs on both, resisting the spin.
    CHECK(rel_diff(p.torque[0], -1.0e-3 * st.shear_force) < 1e-14);
    CHECK(rel_diff(p.torque[1], -1.5e-3 * st.shear_force) < 1e-14);
    // Eq 13: tau = |Fs| / A = 200 / 2e-3 = 1e5 Pa.
    CHECK(rel_diff(law::ParallelBond::shear_stress(m.pair_set<law::ParallelBond>().params[0], st), 1.0e5) < 1e-12);
}

TEST_CASE("bond: compute_forces measures without advancing the shear or moment history") {
    // Same spinning pair as above: after 40 steps, three extra compute_forces() calls must
    // leave the incremental shear force and moment exactly where the steps left them.
    B m{law::ParallelBond(material())};
    add_pair(m, 1.0e-3, 1.5e-3);
    auto& p = m.particles();
    p.spin[0] = p.spin[1] = 100.0;
    m.run(40);
    const auto before = m.pair_set<law::ParallelBond>().state[0];
    for (int k = 0; k < 3; ++k) m.compute_forces();
    const auto after = m.pair_set<law::ParallelBond>().state[0];
    CHECK(after.shear_force == before.shear_force);
    CHECK(after.moment == before.moment);
    CHECK(p.force[1].y() == before.shear_force);
}

TEST_CASE("bond: pure relative rotation, M = kn I Δθ (Eq 7)") {
    // Equal discs spinning at +w (j) and -w (i): the contact points move together (no
    // shear), the relative rotation is Δθ = 2 w dt per step.
    B m{law::ParallelBond(material())};
    add_pair(m, 1.0e-3, 1.0e-3);
    auto& p = m.particles();
    const double w = 50.0;
    p.spin[0] = -w;
    p.spin[1] = w;
    const int steps = 30;
    m.run(steps);
    const double dtheta = steps * 2.0 * w * dt;  // 6e-5 rad
    const double knI = 1.0e12 * 2.0 / 3.0 * 1.0e-9;
    const auto& st = m.pair_set<law::ParallelBond>().state[0];
    // Moment on j opposes its relative rotation: -kn I Δθ = -0.04 N m. 1e-12: 30 equal increments.
    CHECK(rel_diff(st.moment, -knI * dtheta) < 1e-12);
    CHECK(rel_diff(st.moment, -0.04) < 1e-12);
    CHECK(st.shear_force == 0.0);
    CHECK(st.normal_force == 0.0);
    CHECK(p.force[1].norm() == 0.0);
    CHECK(rel_diff(p.torque[1], st.moment) < 1e-15);
    CHECK(rel_diff(p.torque[0], -st.moment) < 1e-15);
    // Eq 12 with the moment only: |M| R / I = 0.04 x 1e-3 / 6.667e-10 = 6e4 Pa.
    CHECK(rel_diff(law::ParallelBond::tensile_stress(m.pair_set<law::ParallelBond>().params[0], st), 6.0e4) < 1e-12);
}

TEST_CASE("bond: Eq 12 peak stress with normal force and moment combined") {
    // Tension Δu and rotation Δθ each give 0.6 sigma_c alone; together 1.2 sigma_c.
    //   tension: sigma = kn Δu (= -Fn / A); moment: |M| R / I = kn Δθ R.
    // Δu = 3e-8 m -> 3e4 Pa; Δθ = 3e-5 rad with R = 1e-3 m -> 3e4 Pa; sigma_c = 5e4 Pa.
    const double sigma_c = 5.0e4;
    const double w = 50.0;
    const int rot_steps = 15;                       // Δθ = 15 x 2 x 50 x 2e-8 = 3e-5 rad
    const double du = 3.0e-8;
    auto load = [&](bool tension, bool rotation) {
        B m{law::ParallelBond(material(sigma_c))};
        add_pair(m, 1.0e-3, 1.0e-3);
        auto& p = m.particles();
        if (rotation) {
            p.spin[0] = -w;
            p.spin[1] = w;
            m.run(rot_steps);
            p.spin[0] = p.spin[1] = 0.0;
        }
        if (tension) p.position[1].x() += du;
        m.step();
        return m;
    };
    {
        auto m = load(true, false);
        const auto& set = m.pair_set<law::ParallelBond>();
        CHECK_FALSE(set.state[0].broken);
        CHECK(rel_diff(law::ParallelBond::tensile_stress(set.params[0], set.state[0]), 3.0e4) < 1e-8);
        CHECK(m.events().size() == 0);
    }
    {
        auto m = load(false, true);
        const auto& set = m.pair_set<law::ParallelBond>();
        CHECK_FALSE(set.state[0].broken);
        CHECK(rel_diff(law::ParallelBond::tensile_stress(set.params[0], set.state[0]), 3.0e4) < 1e-12);
        CHECK(m.events().size() == 0);
    }
    {
        // Combined, by hand before the break: -Fn/A + |M| R / I = 3e4 + 3e4 = 6e4 Pa.
        law::ParallelBond::State s;
        const auto prm = law::ParallelBond::params_for(material(sigma_c), 1.0e-3, 1.0e-3, 2.0e-3);
        s.normal_force = -prm.kn_area * du;
        s.moment = -prm.kn_inertia * 3.0e-5;
        CHECK(rel_diff(law::ParallelBond::tensile_stress(prm, s), 6.0e4) < 1e-12);
        auto m = load(true, true);
        const auto& set = m.pair_set<law::ParallelBond>();
        CHECK(set.state[0].broken);
        REQUIRE(m.events().size() == 1);
        CHECK(m.events().events()[0].outcome == PairOutcome::broke_tension);
        CHECK(m.events().events()[0].step == rot_steps);
    }
}

TEST_CASE("bond: breaks in tension at sigma_c A, the step brackets the analytic displacement") {
    // sigma = kn Δu reaches sigma_c = 50 MPa at Δu* = sigma_c / kn = 5e-5 m. Pull j at a speed
    // that makes Δu* = 100.5 moves: step s computes with s moves done, so the bond holds
    // through step 100 (Δu = 100/100.5 Δu*) and breaks in step 101.
    const double sigma_c = 50.0e6;
    const double du_star = sigma_c / kn_bar;
    const double step_du = du_star / 100.5;
    B m{law::ParallelBond(material(sigma_c))};
    // Phases 1 and 2 with a material for that pair only; unequal radii for the contact point.
    law::ParallelBond pb;
    pb.set_material(1, 2, material(sigma_c));
    m.law<law::ParallelBond>() = pb;
    const double ri = 1.0e-3, rj = 1.5e-3;
    add_pair(m, ri, rj, 1, 2);
    auto& p = m.particles();
    p.velocity[1] = {step_du / dt, 0.0};
    const auto& set = m.pair_set<law::ParallelBond>();
    const double A = set.params[0].area();
    double peak = 0.0, du_before = 0.0, du_at_break = 0.0, x_at_break = 0.0;
    std::int64_t broke_at = -1;
    for (int s = 0; s < 200 && broke_at < 0; ++s) {
        const double du = (p.position[1] - p.position[0]).norm() - (ri + rj);
        m.step();
        if (set.removed[0]) {
            broke_at = s;
            du_at_break = du;
            x_at_break = p.position[1].x() - step_du;  // where j was when the step computed
        } else {
            du_before = du;
            peak = std::max(peak, -set.state[0].normal_force);
        }
    }
    CHECK(broke_at == 101);
    CHECK(du_before < du_star);
    CHECK(du_at_break >= du_star);
    // Largest force carried: kn A x 100 step_du = (100 / 100.5) sigma_c A, just under the
    // breaking load sigma_c A = 5e7 x 2e-3 = 1e5 N.
    CHECK(peak < sigma_c * A);
    CHECK(rel_diff(peak, 100.0 / 100.5 * sigma_c * A) < 1e-8);
    CHECK(rel_diff(sigma_c * A, 1.0e5) < 1e-12);
    // The event: when, where (the contact point, r_i + gap/2 from i along n), which pair.
    REQUIRE(m.events().size() == 1);
    const auto& e = m.events().events()[0];
    CHECK(e.outcome == PairOutcome::broke_tension);
    CHECK(std::string(to_string(e.outcome)) == "tension");
    CHECK(e.step == 101);
    CHECK(rel_diff(e.time, 101 * dt) < 1e-12);
    CHECK(e.i == 0);
    CHECK(e.j == 1);
    CHECK(e.phase_i == 1);
    CHECK(e.phase_j == 2);
    CHECK(e.law == 0);
    const double gap = x_at_break - ri - rj;
    CHECK(rel_diff(e.position.x(), ri + 0.5 * gap) < 1e-12);
    CHECK(e.position.y() == 0.0);
    // Broken: nothing carried, no stiffness, no more events.
    CHECK(set.state[0].broken);
    CHECK(p.force[1].norm() == 0.0);
    const auto k = set.law.stiffness(set.params[0], set.state[0]);
    CHECK(k.normal == 0.0);
    CHECK(k.shear == 0.0);
    CHECK(k.bending == 0.0);
    m.run(20);
    CHECK(m.events().size() == 1);
    CHECK(p.force[1].norm() == 0.0);
    CHECK(measure::strain_energy(m) == 0.0);
}

TEST_CASE("bond: breaks in shear at tau_c A") {
    // Pure shear by spinning both discs at w (no geometry change): Fs after step s is
    // (s+1) ks A w (ri + rj) dt. tau = |Fs| / A reaches tau_c at 50.5 increments: the bond
    // breaks in step 50 (51 increments), the tensile strength being out of reach.
    const double ri = 1.0e-3, rj = 1.0e-3, w = 100.0;
    const double ks_bar = kn_bar / 2.0;
    const double tau_c = 50.5 * ks_bar * w * (ri + rj) * dt;  // 50.5 x 5e11 x 100 x 2e-3 x 2e-8 = 1.01e5 Pa
    B m{law::ParallelBond(material(INFINITY, tau_c))};
    add_pair(m, ri, rj);
    auto& p = m.particles();
    p.spin[0] = p.spin[1] = w;
    const auto& set = m.pair_set<law::ParallelBond>();
    const double A = set.params[0].area();
    double peak = 0.0;
    std::int64_t broke_at = -1;
    for (int s = 0; s < 100 && broke_at < 0; ++s) {
        m.step();
        if (set.removed[0]) broke_at = s;
        else peak = std::max(peak, std::abs(set.state[0].shear_force));
    }
    CHECK(broke_at == 50);
    CHECK(peak < tau_c * A);
    CHECK(rel_diff(peak, 50.0 / 50.5 * tau_c * A) < 1e-12);
    REQUIRE(m.events().size() == 1);
    const auto& e = m.events().events()[0];
    CHECK(e.outcome == PairOutcome::broke_shear);
    CHECK(std::string(to_string(e.outcome)) == "shear");
    CHECK(e.step == 50);
    // Equal discs touching: the contact point is the midpoint (1e-3, 0).
    CHECK(rel_diff(e.position.x(), 1.0e-3) < 1e-15);
    CHECK(e.position.y() == 0.0);
}

TEST_CASE("bond: after breaking, an overlapping pair carries the linear contact only") {
    // Discs r = 1e-3 m bonded with an overlap of 1e-5 m: the contact carries kn 1e-5 = 1000 N
    // from the start, the bond nothing (rest distance = bonding distance). Pulling j apart,
    // the bond's tension grows (kn_bar A = 2e9 N/m) and breaks at Δu* = sigma_c / kn = 5e-6 m
    // (20.5 moves: step 21), while the discs still overlap by 5e-6 m: from then on the force
    // is the contact's kn (overlap) alone.
    const double r = 1.0e-3, overlap0 = 1.0e-5, sigma_c = 5.0e6;
    const double kc = 1.0e8;  // contact kn = ks after the series rule (2e8 each)
    using BC = test::BondedContactModel<>;
    BC m(law::LinearContact(law::ContactMaterial{2.0 * kc, 2.0 * kc, 0.5}),
         law::ParallelBond(material(sigma_c)));
    m.add_particle({{0.0, 0.0}, r, rho, 0});
    m.add_particle({{2.0 * r - overlap0, 0.0}, r, rho, 0});
    for (std::size_t k = 0; k < 2; ++k) m.particles().fixity[k] = fix_all;
    m.bond<law::ParallelBond>(0, 1);
    m.set_time_step(dt);
    auto& p = m.particles();
    const double du_star = sigma_c / kn_bar;
    const double step_du = du_star / 20.5;
    p.velocity[1] = {step_du / dt, 0.0};
    const auto& bonds = m.pair_set<law::ParallelBond>();
    const auto& contacts = m.pair_set<law::LinearContact>();
    for (int s = 0; s < 40; ++s) {
        const double d = (p.position[1] - p.position[0]).norm();
        m.step();
        CAPTURE(s);
        const double contact = kc * (2.0 * r - d);            // compression pushes j +x
        const double bond = 2.0e9 * (2.0 * r - overlap0 - d);  // tension pulls j -x
        REQUIRE(contacts.size() == 1);
        if (s < 21) {
            CHECK_FALSE(bonds.state[0].broken);
            // Both in parallel (Eq 10). 1e-6 absolute on ~1000 N: rounding of d - 2e-3 is
            // ~4e-19 m, times 2e9 N/m ~ 1e-9 N.
            CHECK(std::abs(p.force[1].x() - (contact + bond)) < 1e-6);
        } else {
            CHECK(bonds.state[0].broken);
            CHECK(std::abs(p.force[1].x() - contact) < 1e-6);
            CHECK(p.force[1].x() > 0.0);
        }
        CHECK(p.force[1].y() == 0.0);
        CHECK(p.force[0].x() == -p.force[1].x());
    }
    REQUIRE(m.events().size() == 1);
    CHECK(m.events().events()[0].step == 21);
    CHECK(m.events().events()[0].law == 1);  // ParallelBond is the second law of the composition
    CHECK(m.events().events()[0].outcome == PairOutcome::broke_tension);
    CHECK(contacts.state[0].normal_force > 0.0);
}

TEST_CASE("bond: the radius multiplier scales A and I") {
    // lambda = 0.5 on discs of 1e-3 m: R = 5e-4 m, A = 2R = 1e-3 m^2, I = 2/3 R^3 = 8.333e-11 m^4.
    auto mat = material();
    mat.radius_multiplier = 0.5;
    B m(law::ParallelBond{mat});
    add_pair(m, 1.0e-3, 1.0e-3);
    auto& set = m.pair_set<law::ParallelBond>();
    CHECK(rel_diff(set.params[0].radius, 5.0e-4) < 1e-15);
    CHECK(rel_diff(set.params[0].area(), 1.0e-3) < 1e-15);
    CHECK(rel_diff(set.params[0].inertia(), 2.0 / 3.0 * 1.25e-10) < 1e-15);
    // Force under Δu = 1e-7: kn A Δu = 1e12 x 1e-3 x 1e-7 = 100 N (half of lambda = 1).
    auto& p = m.particles();
    p.position[1].x() += 1.0e-7;
    CHECK(rel_diff(m.pair_force<law::ParallelBond>(0).force_on_j.x(), -100.0) < 1e-8);
    p.position[1].x() -= 1.0e-7;
    // Moment under Δθ = 30 x 2 x 50 x 2e-8 = 6e-5 rad: kn I Δθ = 1e12 x 8.333e-11 x 6e-5
    // = 5e-3 N m (1/8 of lambda = 1); peak stress |M| R / I = kn R Δθ = 3e4 Pa.
    p.spin[0] = -50.0;
    p.spin[1] = 50.0;
    m.run(30);
    CHECK(rel_diff(set.state[0].moment, -5.0e-3) < 1e-12);
    CHECK(rel_diff(law::ParallelBond::tensile_stress(set.params[0], set.state[0]), 3.0e4) < 1e-12);
    // The bending stiffness enters the critical step: kn I.
    CHECK(rel_diff(set.law.stiffness(set.params[0], set.state[0]).bending, 1.0e12 * 2.0 / 3.0 * 1.25e-10) < 1e-15);
}

TEST_CASE("bond: stiffness rules: effective modulus, spring, per area") {
    // E* = 2 GPa on discs of 1e-3 and 2e-3 m: kn = E* / (ri + rj) = 6.667e11 Pa/m;
    // A = 2 min(r) = 2e-3 m^2, so kn A = 1.333e9 N/m; ks = kn / 2.5.
    law::BondMaterial e;
    e.effective_modulus = 2.0e9;
    e.stiffness_ratio = 2.5;
    const auto pe = law::ParallelBond::params_for(e, 1.0e-3, 2.0e-3, 3.0e-3);
    CHECK(rel_diff(pe.kn_area, 2.0e9 / 3.0e-3 * 2.0e-3) < 1e-15);
    CHECK(rel_diff(pe.ks_area, 2.0e9 / 3.0e-3 * 2.0e-3 / 2.5) < 1e-15);
    CHECK(rel_diff(pe.kn_inertia, 2.0e9 / 3.0e-3 * 2.0 / 3.0 * 1.0e-9) < 1e-15);
    // Equal discs, lambda = 1: kn A = E* 2r / 2r = E* t, whatever the size.
    for (const double r : {1.0e-6, 1.0e-3, 2.0})
        CHECK(rel_diff(law::ParallelBond::params_for(e, r, r, 2 * r).kn_area, 2.0e9) < 1e-15);
    // The first non-zero wins: E* over a spring given as well.
    e.normal_stiffness = 5.0;
    CHECK(rel_diff(law::ParallelBond::params_for(e, 1.0e-3, 2.0e-3, 3.0e-3).kn_area, pe.kn_area) < 1e-15);
    // As a spring: kn A is the given N/m for any size.
    law::BondMaterial s;
    s.normal_stiffness = 3.0e8;
    for (const double r : {1.0e-6, 1.0e-3, 2.0}) {
        const auto ps = law::ParallelBond::params_for(s, r, 3 * r, 4 * r);
        CHECK(rel_diff(ps.kn_area, 3.0e8) < 1e-15);
        CHECK(rel_diff(ps.kn_inertia, 3.0e8 / (2.0 * r) * 2.0 / 3.0 * r * r * r) < 1e-14);
    }
    // Through the model, with the E* rule: Δu = 1e-7 -> kn A Δu = 133.33 N.
    law::BondMaterial e2;
    e2.effective_modulus = 2.0e9;
    B m(law::ParallelBond{e2});
    add_pair(m, 1.0e-3, 2.0e-3);
    m.particles().position[1].x() += 1.0e-7;
    CHECK(rel_diff(m.pair_force<law::ParallelBond>(0).force_on_j.x(), -2.0e9 / 3.0e-3 * 2.0e-3 * 1.0e-7) < 1e-8);
}

// PFC 5's linear parallel bond checks tension first, sigma = F/A + beta |M| R / I (tension
// positive) against sigma_c, then shear, tau = |Fs| / A against tau_c = c - sigma_n tan(phi)
// with sigma_n = F/A. With its defaults (beta = 1, phi = 0) and c = tau_c it breaks the same
// bonds in the same mode as PFC 4's check (paper Eqs 12-13), which ParallelBond implements:
// here over a grid of single-step loads of one bond, from intact to both criteria exceeded.
TEST_CASE("the strength check is PFC 4's (Eqs 12-13); PFC 5's with beta 1 and phi 0 breaks the same bonds in the same mode") {
    const law::BondMaterial m = material(10e6, 6e6);
    const double ri = 1e-3, rj = 1.5e-3;
    const auto p = law::ParallelBond::params_for(m, ri, rj, ri + rj);
    const double area = 2.0 * ri, inertia = 2.0 / 3.0 * ri * ri * ri;
    const law::ParallelBond bond(m);
    int breaks = 0, tension = 0, both = 0;
    for (double stretch : {-2e-5, 0.0, 5e-6, 8e-6, 1.2e-5})
        for (double slide : {0.0, 5e-6, 1e-5, 1.5e-5})
            for (double turn : {0.0, 4e-3, 8e-3}) {
                // One step from rest: the stretch in total form, slide and turn as one increment.
                const PairGeometry<2> g{Vec<2>(1.0, 0.0), ri + rj + stretch, stretch, ri, rj,
                                        Vec<2>(0.0, -slide / dt), -turn / dt, dt};
                law::ParallelBond::State s{};
                const auto r = bond.compute<2>(g, p, s);
                // PFC 5, by hand from the same forces (tension positive there).
                const double f = p.kn_area * stretch, fs = p.ks_area * slide, mom = p.kn_inertia * turn;
                const double sigma = f / area + 1.0 * std::abs(mom) * ri / inertia;
                const double tau_c = m.shear_strength - (f / area) * std::tan(0.0);
                const bool pfc5_tension = sigma >= m.tensile_strength;
                const bool pfc5_shear = !pfc5_tension && std::abs(fs) / area >= tau_c;
                CAPTURE(stretch);
                CAPTURE(slide);
                CAPTURE(turn);
                CHECK((r.outcome == PairOutcome::broke_tension) == pfc5_tension);
                CHECK((r.outcome == PairOutcome::broke_shear) == pfc5_shear);
                breaks += pfc5_tension || pfc5_shear;
                tension += pfc5_tension;
                both += pfc5_tension && std::abs(fs) / area >= tau_c;
            }
    // The grid reaches every branch: intact, each mode alone, and both at once (tension wins).
    CHECK(breaks > 0);
    CHECK(breaks < 60);
    CHECK(tension > 0);
    CHECK(tension < breaks);
    CHECK(both > 0);
}
