// RVE transverse elasticity (experiment/rve_elasticity.hpp): the derivation of E2, nu23, G23 by
// hand, the paper's Eqs 22-23 map and its inverse on the paper's own numbers, the whole measure
// on a bonded hex lattice against its closed form, a small calibrated RVE between the bounds of
// its constituents, and bad input named.
#include "test_support.hpp"

#include "crackle/experiment/rve_elasticity.hpp"
#include "crackle/experiment/rve_elasticity_table.hpp"
#include "crackle/specimen/hex_lattice.hpp"

#include "crackle/sweep/summary.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace crackle;
using crackle::test::rel_diff;

TEST_CASE("rve elasticity: E2, nu23, G23 from a stiffness tensor by hand") {
    protocol::TangentStiffness t;
    t.C11 = 12e9, t.C22 = 8e9, t.C12 = 3e9, t.C66 = 3.2e9;
    const auto e = experiment::transverse_elasticity(t);
    // C = 10 GPa: E' = (100 - 9)/10 = 9.1 GPa, nu' = 0.3; inverse map: 9.1/0.91 = 10 GPa, 0.3/0.7.
    CHECK(rel_diff(e.E2_2d, 9.1e9) < 1e-12);
    CHECK(rel_diff(e.nu23_2d, 0.3) < 1e-12);
    // The same isotropic part that the calibration's elastic probe reports as the material's E, nu.
    CHECK(t.isotropic_part().E == e.E2_2d);
    CHECK(t.isotropic_part().nu == e.nu23_2d);
    CHECK(rel_diff(e.E2, 10e9) < 1e-12);
    CHECK(rel_diff(e.nu23, 0.3 / 0.7) < 1e-12);
    CHECK(e.G23 == 3.2e9);                                 // measured C66, not derived
    CHECK(rel_diff(e.G_isotropic, 0.5 * (10e9 - 3e9)) < 1e-12);
    // det = 96 - 9 = 87 GPa^2: Ex = 87/8, Ey = 87/12.
    CHECK(rel_diff(e.Ex, 10.875e9) < 1e-12);
    CHECK(rel_diff(e.Ey, 7.25e9) < 1e-12);
    CHECK(rel_diff(e.anisotropy, 1.5) < 1e-12);
}

TEST_CASE("tangent stiffness: the isotropic projection by hand, blind to which axis is stiffer") {
    // An isotropic 2D stiffness of K = 5, mu = 2: C11 = C22 = K + mu, C12 = K - mu, C66 = mu.
    protocol::TangentStiffness t;
    t.C11 = t.C22 = 7.0, t.C12 = 3.0, t.C66 = 2.0;
    CHECK(t.isotropic_projection().E == doctest::Approx(4.0 * 5 * 2 / 7));
    CHECK(t.isotropic_projection().nu == doctest::Approx(3.0 / 7));
    CHECK(t.isotropic_projection().nu == doctest::Approx(t.isotropic_part().nu));  // they agree when isotropic
    // The same K and mu with C11 != C22 (and C66 lowered as C11 - C12 rises): the projection stays,
    // the isotropic part's nu = C12 / mean(C11, C22) does not.
    protocol::TangentStiffness a = t;
    a.C11 = 8.0, a.C22 = 6.0, a.C12 = 3.0, a.C66 = 2.0;
    CHECK(a.isotropic_projection().nu == doctest::Approx(3.0 / 7));
    a.C12 = 3.2, a.C66 = 2.1;  // K = 5.1; mu = 7.6/8 + 1.05 = 2
    CHECK(a.isotropic_projection().nu == doctest::Approx((5.1 - 2.0) / 7.1));
    CHECK(a.isotropic_part().nu == doctest::Approx(3.2 / 7.0));
}

TEST_CASE("rve elasticity: Eqs 22-23 give the paper's 2D targets, the inverse gives Table 1 back") {
    const auto m = experiment::paper_2d_from_3d({3.35e9, 0.35});
    CHECK(rel_diff(m.E, 3.12e9) < 0.005);  // paper: 3.12 GPa, 0.259
    CHECK(rel_diff(m.nu, 0.259) < 0.005);
    const auto f = experiment::paper_2d_from_3d({74e9, 0.2});
    CHECK(rel_diff(f.E, 71.96e9) < 0.001);  // paper: 71.96 GPa, 0.166
    CHECK(rel_diff(f.nu, 0.166) < 0.005);
    const auto back = experiment::paper_3d_from_2d(m);
    CHECK(rel_diff(back.E, 3.35e9) < 1e-12);
    CHECK(rel_diff(back.nu, 0.35) < 1e-12);
    CHECK(rel_diff(experiment::LaminaReference{}.G23(), 16.2e9 / 2.8) < 1e-12);
}

// A bonded triangular lattice (hex_lattice.hpp closed form) through the same probe and derivation.
TEST_CASE("rve elasticity: a hex lattice gives its closed-form E, nu and G") {
    constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4.0e9, ks = 0.8e9;
    const auto lat = specimen::make_hex_lattice({24, 28, radius, rho, 0});
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    test::BondModel<damping::Local> m{law::ParallelBond(b)};
    for (const auto& x : lat.positions) m.add_particle({x, radius, rho});
    for (const auto& [i, j] : lat.neighbours) m.bond<law::ParallelBond>(i, j);
    m.use_critical_fraction(0.5);
    const auto e = experiment::transverse_elasticity(experiment::probe_stiffness(m, {.dt_factor = 0.5}));
    const auto ref = specimen::hex_lattice_elasticity(kn, ks);
    MESSAGE("lattice E' " << e.E2_2d << " nu' " << e.nu23_2d << " G " << e.G23 << " (closed form " << ref.youngs_modulus
                          << ", " << ref.poisson_ratio << ", " << ref.shear_modulus << "), Ex/Ey " << e.anisotropy);
    CHECK(rel_diff(e.E2_2d, ref.youngs_modulus) < 0.02);  // C11's row-count error of the box (about 1 %)
    CHECK(rel_diff(e.nu23_2d, ref.poisson_ratio) < 0.02);
    CHECK(rel_diff(e.G23, ref.shear_modulus) < 0.01);
    CHECK(std::abs(e.anisotropy - 1.0) < 0.03);
}

// A 25 um RVE #1 of the shipped calibration: its modulus must lie between the 2D Reuss and Voigt
// bounds of its phases at the fibre fraction of its particles.
TEST_CASE("rve elasticity: a small calibrated RVE lies between the bounds of its phases") {
    const auto& mat = specimen::shipped_rve_materials();
    const auto r = experiment::rve_elasticity(experiment::rve_elasticity_spec(25.0, 1, mat));
    const auto& e = r.elasticity;
    const double vf = r.counts.particle_fibre_fraction, Em = 3.12e9, Ef = 71.96e9;
    const double voigt = vf * Ef + (1 - vf) * Em, reuss = 1.0 / (vf / Ef + (1 - vf) / Em);
    MESSAGE("25 um RVE #1: " << r.counts.particles << " particles, fibre fraction " << vf << ": E' " << e.E2_2d << " nu' "
                             << e.nu23_2d << " G " << e.G23 << " (isotropic " << e.G_isotropic << "), Ex/Ey "
                             << e.anisotropy << "; E2 " << e.E2 << " nu23 " << e.nu23 << "; bounds " << reuss << " - "
                             << voigt << "; build " << r.build_s << " s, probe " << r.probe_s << " s");
    CHECK(e.E2_2d > reuss);
    CHECK(e.E2_2d < voigt);
    CHECK(e.nu23_2d > 0.0);
    CHECK(e.nu23_2d < 0.5);
    CHECK(e.G23 > 0.0);
    CHECK(r.probe_steps > 0);
}

TEST_CASE("rve elasticity: a case's summary reads back as its row; spread by hand") {
    experiment::ElasticityRow r;
    r.size_um = 63, r.seed = 4, r.particles = 14000, r.fibres = 55, r.vf = 0.6, r.build_s = 12.5, r.probe_s = 3.25;
    r.e.E2 = 16.1e9, r.e.nu23 = 0.41, r.e.G23 = 5.7e9, r.e.E2_2d = 14.8e9, r.e.nu23_2d = 0.29, r.e.Ex = 15e9;
    r.e.Ey = 14.6e9, r.e.anisotropy = 15.0 / 14.6, r.e.G_isotropic = 5.65e9;
    const auto back = experiment::elasticity_row_from(sweep::parse_summary(experiment::elasticity_summary(r).str()).values, "c");
    CHECK(back.seed == 4);
    CHECK(back.size_um == 63);
    CHECK(back.e.E2 == r.e.E2);  // shortest round-trip text
    CHECK(back.e.anisotropy == r.e.anisotropy);
    CHECK(back.probe_s == r.probe_s);
    CHECK_THROWS_WITH_AS(experiment::elasticity_row_from({{"seed", "1"}}, "L30_s1"), doctest::Contains("L30_s1"),
                         InvalidArgument);
    const double v[] = {1.0, 2.0, 6.0};
    const auto s = experiment::spread(v);  // mean 3, deviations -2 -1 3: sample variance 14/2
    CHECK(s.n == 3);
    CHECK(s.mean == doctest::Approx(3.0));
    CHECK(s.std == doctest::Approx(std::sqrt(7.0)));
    CHECK(s.min == 1.0);
    CHECK(s.max == 6.0);
    CHECK(experiment::spread(std::span<const double>(v, 1)).std == 0.0);
}

TEST_CASE("rve elasticity: bad input is named") {
    CHECK_THROWS_WITH_AS(experiment::rve_elasticity_spec(NAN, 1, {}), doctest::Contains("RVE size"), InvalidArgument);
    CHECK_THROWS_WITH_AS(experiment::rve_elasticity_spec(-3.0, 1, {}), doctest::Contains("-3"), InvalidArgument);
    CHECK_THROWS_WITH_AS(experiment::rve_elasticity_spec(30.0, 1, {}, 0.6, INFINITY), doctest::Contains("sigma0"),
                         InvalidArgument);
    protocol::TangentStiffness t;
    t.C11 = NAN, t.C22 = 1e9, t.C12 = 0.0, t.C66 = 1e9;
    CHECK_THROWS_WITH_AS(experiment::transverse_elasticity(t), doctest::Contains("nan"), InvalidArgument);
    CHECK_THROWS_WITH_AS(experiment::paper_3d_from_2d({1e9, 1.0}), doctest::Contains("Poisson"), InvalidArgument);
    const auto lat = specimen::make_hex_lattice({4, 4, 0.25e-6, 2500.0, 0});
    test::BondModel<damping::Local> m;
    for (const auto& x : lat.positions) m.add_particle({x, 0.25e-6, 2500.0});
    CHECK_THROWS_WITH_AS(experiment::probe_stiffness(m, {.dt_factor = NAN}), doctest::Contains("dt_factor"),
                         InvalidArgument);
}
