// A bonded hexagonal lattice against its closed-form elastic constants
// (specimen::hex_lattice_elasticity), invariance under a rigid motion of the whole problem,
// and bit-identical repeat and threaded runs.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cstring>
#include <numbers>
#include <random>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

constexpr double r0 = 1.0e-3, rho = 2500.0, kn_bar = 1.0e12;
using Mat2 = Eigen::Matrix2d;

law::BondMaterial material(double ratio) {
    law::BondMaterial b;
    b.normal_stiffness_per_area = kn_bar;
    b.stiffness_ratio = ratio;
    return b;
}

// A hexagon of the lattice (rings around the centre), every touching pair bonded. The outer
// ring is driven: velocity = rate (x - centre), spin held at zero. Inside, discs are free
// (translation and rotation) and start on the same velocity field.
struct Loaded {
    test::BondModel<> model;
    test::HexPatch patch;
};

Loaded load_patch(int rings, double ratio, const Mat2& rate, const Mat2& rotation = Mat2::Identity(),
                  const Vec<2>& shift = Vec<2>::Zero(), double noise = 0.0) {
    Loaded l{test::BondModel<>{law::ParallelBond(material(ratio))}, test::make_hex_patch(rings, r0)};
    auto& m = l.model;
    // Centred on the origin first, so coordinates (and their rounding) stay small.
    const Vec<2> c = shift;
    for (const auto& x : l.patch.positions) m.add_particle({rotation * (x - l.patch.centre) + shift, r0, rho, 0});
    for (const auto& [i, j] : l.patch.bonds) m.bond<law::ParallelBond>(i, j);
    auto& p = m.particles();
    std::mt19937_64 g(99);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < m.size(); ++i) {
        p.velocity[i] = rate * (p.position[i] - c);
        if (l.patch.ring[i] == rings) p.fixity[i] = fix_all;
        else if (noise > 0.0) p.velocity[i] += rotation * (noise * Vec<2>{u(g), u(g)});
    }
    m.use_critical_fraction(0.5);
    return l;
}

// Love-Weber stress over the patch. The patch has as many bonds in each of the three
// directions, so with V = (bonds / 3) x 2 sqrt(3) r^2 (the lattice's area per disc, and a
// disc has three bonds of its own) it is the stress of the infinite lattice.
Mat2 patch_stress(const Loaded& l) {
    const double v = static_cast<double>(l.patch.bonds.size()) / 3.0 * 2.0 * std::sqrt(3.0) * r0 * r0;
    return measure::average_stress(l.model, v);
}

}  // namespace

TEST_CASE("lattice: the hexagonal patch has equal bond counts in the three directions") {
    const auto patch = test::make_hex_patch(9, r0);
    // 3 R (R + 1) + 1 discs; 3 R (3 R + 1) bonds, R (3 R + 1) in each direction.
    CHECK(patch.positions.size() == 3u * 9u * 10u + 1u);
    CHECK(patch.bonds.size() == 3u * 9u * 28u);
    int count[3] = {0, 0, 0};
    for (const auto& [i, j] : patch.bonds) {
        const Vec<2> d = patch.positions[j] - patch.positions[i];
        CHECK(rel_diff(d.norm(), 2.0 * r0) < 1e-12);
        const double a = std::atan2(d.y(), d.x());
        const int k = static_cast<int>(std::lround(a / (std::numbers::pi / 3.0)) + 3) % 3;
        ++count[k];
    }
    CHECK(count[0] == 9 * 28);
    CHECK(count[1] == 9 * 28);
    CHECK(count[2] == 9 * 28);
}

TEST_CASE("lattice: average stress = C eps of the closed form; E, nu, G, K from it") {
    // Strain 1e-5 in 200 steps. The affine field is the exact solution inside (every disc
    // a centre of symmetry: forces cancel, and the shear-spring torques of the six bonds sum
    // to zero for a symmetric strain), so the measured C differs from the closed form only
    // by geometric nonlinearity, O(strain) = 1e-5: tolerance 1e-4 relative.
    const int steps = 200;
    const double eps = 1.0e-5;
    for (const double ratio : {1.0, 2.0, 3.5}) {
        CAPTURE(ratio);
        const double knA = kn_bar * 2.0 * r0, ksA = knA / ratio;
        const auto ref = specimen::hex_lattice_elasticity(knA, ksA);
        auto strained = [&](const Mat2& strain) {
            // rate x steps x dt = strain; dt is fixed by use_critical_fraction, known after building.
            auto l = load_patch(9, ratio, Mat2::Zero());
            const double dt = l.model.dt();
            const Mat2 rate = strain / (steps * dt);
            auto& p = l.model.particles();
            for (std::size_t i = 0; i < l.model.size(); ++i) p.velocity[i] = rate * p.position[i];
            l.model.run(steps);
            // Inside, the discs stayed on the affine field and did not turn.
            double off = 0.0, spin = 0.0;
            for (std::size_t i = 0; i < l.model.size(); ++i) {
                const Vec<2> x0 = l.patch.positions[i] - l.patch.centre;
                const Vec<2> affine = x0 + strain * x0;
                off = std::max(off, (p.position[i] - affine).norm());
                spin = std::max(spin, std::abs(p.spin[i]));
            }
            CHECK(off < 1e-6 * eps * r0);
            CHECK(spin * l.model.dt() < 1e-9 * eps);
            return patch_stress(l);
        };
        Mat2 e11, e22, g12;
        e11 << eps, 0, 0, 0;
        e22 << 0, 0, 0, eps;
        g12 << 0, 0.5 * eps, 0.5 * eps, 0;  // engineering shear strain eps
        const Mat2 s11 = strained(e11), s22 = strained(e22), s12 = strained(g12);
        const double C11 = s11(0, 0) / eps, C12 = s11(1, 1) / eps, C22 = s22(1, 1) / eps, C21 = s22(0, 0) / eps;
        const double C66 = s12(0, 1) / eps;
        const double s3 = std::sqrt(3.0);
        const double lambda = s3 / 4.0 * (knA - ksA), mu = s3 / 4.0 * (knA + ksA);
        CHECK(rel_diff(C11, lambda + 2.0 * mu) < 1e-4);
        CHECK(rel_diff(C22, lambda + 2.0 * mu) < 1e-4);
        CHECK(rel_diff(C66, mu) < 1e-4);
        if (ratio != 1.0) {
            CHECK(rel_diff(C12, lambda) < 1e-4);
            CHECK(rel_diff(C21, lambda) < 1e-4);
        } else {
            CHECK(std::abs(C12) < 1e-4 * C11);  // kn = ks: lambda = 0
        }
        // No shear stress under normal strain, no normal stress under shear, but for the
        // second-order (geometric) terms, O(strain) of the first-order stress: 1e-4 of C11 eps.
        CHECK(std::abs(s11(0, 1)) < 1e-4 * C11 * eps);
        CHECK(std::abs(s12(0, 0)) < 1e-4 * C11 * eps);
        CHECK(std::abs(s12(1, 1)) < 1e-4 * C11 * eps);
        // Engineering constants of a 2D isotropic solid from C.
        const double E = (C11 * C11 - C12 * C12) / C11, nu = C12 / C11, K = 0.5 * (C11 + C12);
        MESSAGE("ratio " << ratio << ": E " << E << " Pa (closed form " << ref.youngs_modulus << ", rel "
                         << rel_diff(E, ref.youngs_modulus) << "), nu " << nu << " (" << ref.poisson_ratio << "), G "
                         << C66 << " (" << ref.shear_modulus << ", rel " << rel_diff(C66, ref.shear_modulus) << "), K "
                         << K << " (" << ref.bulk_modulus << ", rel " << rel_diff(K, ref.bulk_modulus) << ")");
        CHECK(rel_diff(E, ref.youngs_modulus) < 1e-4);
        CHECK(std::abs(nu - ref.poisson_ratio) < 1e-4);
        CHECK(rel_diff(C66, ref.shear_modulus) < 1e-4);
        CHECK(rel_diff(K, ref.bulk_modulus) < 1e-4);
        // Isotropy of the closed form: G = (C11 - C12) / 2.
        CHECK(rel_diff(C66, 0.5 * (C11 - C12)) < 2e-4);
    }
    // Hand values for ratio 2 (kn A = 2e9, ks A = 1e9 N/m, unit thickness):
    // E = 2 sqrt(3) kn (kn + ks) / (3 kn + ks) = 2 sqrt(3) x 2e9 x 3e9 / 7e9 = 2.969e9 Pa, nu = 1/7.
    const auto ref = specimen::hex_lattice_elasticity(2.0e9, 1.0e9);
    CHECK(rel_diff(ref.youngs_modulus, 2.0 * std::sqrt(3.0) * 6.0e18 / 7.0e9) < 1e-14);
    CHECK(rel_diff(ref.poisson_ratio, 1.0 / 7.0) < 1e-14);
}

TEST_CASE("lattice: a rotated and translated problem gives the same scalars") {
    // The same loaded patch, and a copy turned by 30 degrees and moved by (5, -3) mm with the
    // strain rate turned with it (R rate R^T) and the same random velocities inside, turned.
    // Bond force magnitudes, disc force magnitudes, spins, energies: 1e-9 relative. What
    // limits it is rounding of the positions, x += v dt each step: up to ~0.5 ulp(0.02 m) =
    // 2e-18 m a step, 2e-16 m over 100 steps, times kn A = 2e9 N/m = 4e-7 N against bond
    // forces of ~8000 N: 5e-11.
    const double a = std::numbers::pi / 6.0;
    Mat2 R;
    R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    Mat2 strain;
    strain << 2.0e-3, 8.0e-4, 8.0e-4, -1.0e-3;
    const int steps = 100;
    auto l0 = load_patch(6, 2.0, Mat2::Zero(), Mat2::Identity(), Vec<2>::Zero(), 0.05);
    const double dt = l0.model.dt();
    const Mat2 rate = strain / (steps * dt);
    auto l1 = load_patch(6, 2.0, R * rate * R.transpose(), R, Vec<2>{0.005, -0.003}, 0.05);
    l0 = load_patch(6, 2.0, rate, Mat2::Identity(), Vec<2>::Zero(), 0.05);
    REQUIRE(l1.model.dt() == doctest::Approx(dt).epsilon(1e-12));
    l0.model.run(steps);
    l1.model.run(steps);
    const auto& s0 = l0.model.pair_set<law::ParallelBond>();
    const auto& s1 = l1.model.pair_set<law::ParallelBond>();
    REQUIRE(s0.size() == s1.size());
    double fmax = 0.0, worst_bond = 0.0;
    for (std::size_t k = 0; k < s0.size(); ++k) fmax = std::max(fmax, l0.model.pair_force<law::ParallelBond>(k).force_on_j.norm());
    for (std::size_t k = 0; k < s0.size(); ++k) {
        const double f0 = l0.model.pair_force<law::ParallelBond>(k).force_on_j.norm();
        const double f1 = l1.model.pair_force<law::ParallelBond>(k).force_on_j.norm();
        worst_bond = std::max(worst_bond, std::abs(f0 - f1) / fmax);
    }
    double worst_disc = 0.0, worst_spin = 0.0, wmax = 0.0;
    const auto& p0 = l0.model.particles();
    const auto& p1 = l1.model.particles();
    for (std::size_t i = 0; i < l0.model.size(); ++i) {
        worst_disc = std::max(worst_disc, std::abs(p0.force[i].norm() - p1.force[i].norm()) / fmax);
        worst_spin = std::max(worst_spin, std::abs(p0.spin[i] - p1.spin[i]));
        wmax = std::max(wmax, std::abs(p0.spin[i]));
    }
    worst_spin /= wmax;
    const double u0 = measure::strain_energy(l0.model), u1 = measure::strain_energy(l1.model);
    const double k0 = measure::kinetic_energy(l0.model), k1 = measure::kinetic_energy(l1.model);
    MESSAGE("rigid-motion invariance: bond force " << worst_bond << ", disc force " << worst_disc
                                                   << " (of the largest bond force), spin " << worst_spin
                                                   << " (of the largest), strain energy " << rel_diff(u1, u0)
                                                   << ", kinetic " << rel_diff(k1, k0));
    CHECK(fmax > 4000.0);  // bonds carry ~ kn A strain 2r = 2e9 x 2e-3 x 2e-3 = 8000 N
    CHECK(wmax > 1.0);     // the random velocities make the discs turn
    CHECK(worst_bond < 1e-9);
    CHECK(worst_disc < 1e-9);
    CHECK(worst_spin < 1e-9);
    CHECK(rel_diff(u1, u0) < 1e-9);
    CHECK(rel_diff(k1, k0) < 1e-9);
    // The stress turns as a tensor: sigma' = R sigma R^T.
    const Mat2 sig0 = patch_stress(l0), sig1 = patch_stress(l1);
    CHECK((R * sig0 * R.transpose() - sig1).norm() < 1e-9 * sig0.norm());
}

namespace {

using Full = test::BondedContactModel<damping::Local>;

// A lattice of slightly uneven discs (so some overlap: contacts carry force from the start)
// with breakable bonds, its bottom row held and its top row driven sideways and down, and
// random velocities inside: bonds break in tension and shear, contacts form and slide.
Full stirred_lattice(int threads) {
    law::BondMaterial b = material(2.0);
    b.tensile_strength = 4.0e6;
    b.shear_strength = 6.0e6;
    Full m(law::LinearContact(law::ContactMaterial{4.0e9, 4.0e9, 0.5}), law::ParallelBond(b));
    m.integrator().damping = damping::Local(0.1);
    const auto lat = specimen::make_hex_lattice({12, 12, r0, rho, 0});
    std::mt19937_64 g(2024);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const auto& x : lat.positions) m.add_particle({x, r0 * (1.0 + 0.01 * u(g)), rho, 0});
    for (const auto& [i, j] : lat.neighbours) m.bond<law::ParallelBond>(i, j);
    auto& p = m.particles();
    for (std::size_t i = 0; i < m.size(); ++i) {
        const int row = static_cast<int>(i) / 12;
        if (row == 0) p.fixity[i] = fix_all;
        else if (row == 11) {
            p.fixity[i] = fix_all;
            p.velocity[i] = {2.0, -1.0};
        } else {
            p.velocity[i] = 0.5 * Vec<2>{u(g), u(g)};
        }
    }
    m.set_threads(threads);
    m.use_critical_fraction(0.5);
    return m;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST_CASE("lattice: bit-identical results run twice and on one or two threads") {
#ifndef _OPENMP
    MESSAGE("built without OpenMP: set_threads(2) runs the threaded code path on one thread");
#endif
    auto a = stirred_lattice(1), b = stirred_lattice(1), c = stirred_lattice(2);
    const int steps = 3000;
    a.run(steps);
    b.run(steps);
    c.run(steps);
    // Something happened: bonds broke both ways, contacts carry force.
    CHECK(a.events().count(PairOutcome::broke_tension) > 0);
    CHECK(a.events().count(PairOutcome::broke_shear) > 0);
    double contact_force = 0.0;
    const auto& cs = a.pair_set<law::LinearContact>();
    for (std::size_t k = 0; k < cs.size(); ++k) contact_force += cs.state[k].normal_force;
    CHECK(contact_force > 0.0);
    MESSAGE("stirred lattice: " << a.events().size() << " bond breaks (" << a.events().count(PairOutcome::broke_tension)
                                << " tension), " << cs.size() << " contact candidates");
    for (const Full* o : {&b, &c}) {
        const auto& p = a.particles();
        const auto& q = o->particles();
        CHECK(same_bits(p.position, q.position));
        CHECK(same_bits(p.velocity, q.velocity));
        CHECK(same_bits(p.spin, q.spin));
        CHECK(same_bits(p.force, q.force));
        CHECK(same_bits(p.torque, q.torque));
        const auto& ea = a.events().events();
        const auto& eb = o->events().events();
        REQUIRE(ea.size() == eb.size());
        for (std::size_t k = 0; k < ea.size(); ++k) {
            CHECK(ea[k].step == eb[k].step);
            CHECK(ea[k].i == eb[k].i);
            CHECK(ea[k].j == eb[k].j);
            CHECK(ea[k].outcome == eb[k].outcome);
            CHECK(ea[k].position == eb[k].position);
        }
        CHECK(a.pair_set<law::LinearContact>().size() == o->pair_set<law::LinearContact>().size());
        CHECK(same_bits(a.pair_set<law::LinearContact>().first, o->pair_set<law::LinearContact>().first));
        CHECK(same_bits(a.pair_set<law::LinearContact>().second, o->pair_set<law::LinearContact>().second));
    }
}

TEST_CASE("lattice: a run whose thread count changes from step to step is bit-identical to one thread") {
    // The governor (engine/thread_governor.hpp) may switch between the serial and the threaded
    // step at any step; with no minimum window and no hold it re-times all the time, so the
    // count changes every few steps whatever the timings say.
    auto a = stirred_lattice(1), c = stirred_lattice(2);
    c.set_thread_use(ThreadUse::fastest, {.window_s = 0.0, .window_steps = 3, .hold_s = 0.0});
    const int steps = 3000;
    a.run(steps);
    c.run(steps);
    CHECK(c.thread_governor().decisions() > 100);
    CHECK(a.events().count(PairOutcome::broke_tension) > 0);
    const auto& p = a.particles();
    const auto& q = c.particles();
    CHECK(same_bits(p.position, q.position));
    CHECK(same_bits(p.velocity, q.velocity));
    CHECK(same_bits(p.spin, q.spin));
    CHECK(same_bits(p.force, q.force));
    CHECK(same_bits(p.torque, q.torque));
    REQUIRE(a.events().size() == c.events().size());
    for (std::size_t k = 0; k < a.events().size(); ++k) {
        CHECK(a.events().events()[k].step == c.events().events()[k].step);
        CHECK(a.events().events()[k].i == c.events().events()[k].i);
        CHECK(a.events().events()[k].j == c.events().events()[k].j);
    }
    CHECK(same_bits(a.pair_set<law::LinearContact>().first, c.pair_set<law::LinearContact>().first));
}
