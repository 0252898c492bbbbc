// The fibre/matrix interface law (paper Eqs 12-18, Fig 3) driven directly with hand-made
// displacement histories. Round numbers: K^n = 1000 N/m, K^s = 500 N/m, F_c^n = 1 N,
// F_c^s = 0.5 N, U = 4 mm, so both modes peak at 1 mm of elastic displacement and
//   tension: F = 1 - (1000 u - 1)/3 after the peak (slope -1000/3 N/m), zero at u = 4 mm;
//   shear:   F = 0.5 - (500 u - 0.5)/3 after the peak (slope -500/3 N/m), zero at u = 4 mm.
#include "crackle/law/mohr_coulomb.hpp"
#include "crackle/law/softening_interface.hpp"

#include <doctest/doctest.h>

#include <numbers>

using namespace crackle;
using law::InterfaceMaterial;
using law::InterfacePhase;
using law::SofteningInterface;
using doctest::Approx;

namespace {

// Relative comparison: doctest's Approx adds an absolute scale of 1 by default; the tiny
// scale lets 0 == rel(0).
doctest::Approx rel(double x, double eps) { return Approx(x).epsilon(eps).scale(1e-300); }

InterfaceMaterial round_material() {
    InterfaceMaterial m;
    m.normal_stiffness = 1000.0;
    m.stiffness_ratio = 2.0;
    m.peak_tensile_force = 1.0;
    m.peak_shear_force = 0.5;
    m.plastic_displacement_limit = 4e-3;
    return m;
}

// One interface between unit discs, bonded touching, driven by (opening, slide) of j.
struct Pair {
    SofteningInterface law;
    SofteningInterface::Params p;
    SofteningInterface::State s{};
    Vec<2> n{0.6, 0.8};  // any frame: the law must not care
    double opening = 0.0, slide = 0.0;
    PairResult<2> r{};

    explicit Pair(InterfaceMaterial m = round_material()) : law(m), p(law.make_params({1.0, 1.0, 2.0, 0, 0})) {}

    PairOutcome to(double un, double us) {
        constexpr double dt = 1e-3;
        const Vec<2> t = tangent_of(n);
        const Vec<2> v = ((un - opening) * n + (us - slide) * t) / dt;
        const PairGeometry<2> g{n, 2.0 + un, un, 1.0, 1.0, v, 0.0, dt};
        opening = un;
        slide = us;
        r = law.compute<2>(g, p, s);
        return r.outcome;
    }
    double tension() const { return -r.force_on_j.dot(n); }   // pull on j towards i
    double shear() const { return r.force_on_j.dot(tangent_of(n)); }
};

}  // namespace

TEST_CASE("softening interface: parameters from moduli and stresses") {
    InterfaceMaterial m;
    m.effective_modulus = 70e9;
    m.stiffness_ratio = 2.5;
    m.tensile_strength = 39.7e6;
    m.shear_strength = 39.7e6;
    const SofteningInterface law(m);
    // A = 2 min(r) t = 2e-6 m^2; K^n = E* A / (r_i + r_j).
    const auto p = law.make_params({1e-6, 1.5e-6, 2.5e-6, 0, 0});
    CHECK(p.area == rel(2e-6, 1e-14));
    CHECK(p.kn == rel(5.6e10, 1e-14));
    CHECK(p.ks == rel(2.24e10, 1e-14));
    CHECK(p.tensile_force == rel(79.4, 1e-14));
    CHECK(p.shear_force == rel(79.4, 1e-14));
    CHECK(p.rest_distance == 2.5e-6);
    // Default U = 2 x the larger elastic peak displacement (shear here: 79.4 / 2.24e10).
    CHECK(p.plastic_limit == rel(2.0 * 79.4 / 2.24e10, 1e-14));
    // Equal radii, lambda = 1: K^n = E* t, the stiffness of a fibre bond of that size.
    CHECK(law.make_params({1e-6, 1e-6, 2e-6, 0, 0}).kn == rel(70e9, 1e-14));
    // Forces win over stresses.
    m.peak_tensile_force = 3.0;
    CHECK(SofteningInterface::params_for(m, 1e-6, 1e-6, 2e-6).tensile_force == 3.0);
}

TEST_CASE("softening interface: Mohr-Coulomb cohesion (Eq 25)") {
    constexpr double deg = std::numbers::pi / 180.0;
    constexpr double c = law::mohr_coulomb_cohesion(120e6, 23.0 * deg);
    static_assert(c > 39.6e6 && c < 39.8e6);
    CHECK(c == rel(39.7e6, 5e-4));
    volatile double phi = 23.0 * deg;  // the run-time path too
    CHECK(law::mohr_coulomb_cohesion(120e6, phi) == rel(c, 1e-14));
    CHECK(law::mohr_coulomb_cohesion(120e6, 0.0) == 60e6);
    CHECK(law::mohr_coulomb_fracture_angle(23.0 * deg) == Approx(56.5 * deg));
    CHECK_THROWS_WITH_AS(law::mohr_coulomb_cohesion(120e6, 2.0), doctest::Contains("friction_angle_rad"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(law::mohr_coulomb_cohesion(-1.0, 0.3), doctest::Contains("compressive_strength"),
                         InvalidArgument);
}

TEST_CASE("softening interface: pure normal opening") {
    Pair a;
    // Elastic slope K^n, no event.
    CHECK(a.to(0.5e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(0.5, 1e-12));
    CHECK(SofteningInterface::strength_now(a.p, a.s) == rel(1.0, 1e-12));  // F_max at alpha = 0 is F_c^n
    CHECK(a.to(0.999e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(0.999, 1e-12));
    CHECK(a.s.phase == InterfacePhase::elastic);
    CHECK(a.law.strain_energy(a.p, a.s) == rel(0.5 * 0.999 * 0.999 / 1000.0, 1e-12));
    // Peak F_c^n: just past it the pair yields, once.
    CHECK(a.to(1.001e-3, 0) == PairOutcome::yielded);
    CHECK(a.tension() == rel(1.0 - 0.001 / 3.0, 1e-12));
    CHECK(a.s.phase == InterfacePhase::softening);
    CHECK(a.to(2e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(2.0 / 3.0, 1e-12));
    CHECK(a.to(3e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(1.0 / 3.0, 1e-12));  // slope (1/3 - 2/3) / 1 mm = -1000/3 N/m
    CHECK(a.s.plastic_normal == rel(2e-3 / 0.75, 1e-12));
    CHECK(a.s.plastic_displacement == rel(2e-3 / 0.75, 1e-12));
    CHECK(std::abs(a.s.plastic_shear) < 1e-15);  // rounding of v.t only
    CHECK(SofteningInterface::strength_now(a.p, a.s) == rel(1.0 / 3.0, 1e-12));
    CHECK(SofteningInterface::shear_strength_now(a.p, a.s) == rel(0.5 / 3.0, 1e-12));
    CHECK(a.law.stiffness(a.p, a.s).normal == 1000.0);
    // Unloading: slope K^n towards the plastic opening, which stays.
    CHECK(a.to(2.8e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(1000.0 * (2.8e-3 - 2e-3 / 0.75), 1e-9));
    CHECK((1.0 / 3.0 - a.tension()) / 0.2e-3 == rel(1000.0, 1e-9));
    CHECK(a.s.plastic_normal == rel(2e-3 / 0.75, 1e-12));
    // Closing past the plastic opening is contact compression: elastic, unlimited.
    CHECK(a.to(-1e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(1000.0 * (-1e-3 - 2e-3 / 0.75), 1e-12));
    // Reloading: elastic up to the reduced strength 1/3, then back on the softening line.
    CHECK(a.to(2.99e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(1000.0 * (2.99e-3 - 2e-3 / 0.75), 1e-9));
    CHECK(a.s.plastic_displacement == rel(2e-3 / 0.75, 1e-12));
    CHECK(a.to(3.3e-3, 0) == PairOutcome::none);  // yields again, but reports only the first time
    CHECK(a.tension() == rel(1.0 - 2.3 / 3.0, 1e-12));
    CHECK(a.to(3.9e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(0.1 / 3.0, 1e-9));
    // Zero strength at u_p = U: the softening line through the last two points ends at 4 mm,
    // where the whole opening is plastic.
    const double slope = (a.tension() - (1.0 - 2.3 / 3.0)) / 0.6e-3;
    CHECK(slope == rel(-1000.0 / 3.0, 1e-9));
    CHECK(3.9e-3 - a.tension() / slope == rel(4e-3, 1e-9));
    CHECK(SofteningInterface::residual(a.p, a.s) == rel(1.0 - 2.9e-3 / 0.75 / 4e-3, 1e-9));
    // Past it: failed, once; then nothing at all.
    CHECK(a.to(4.05e-3, 0) == PairOutcome::failed);
    CHECK(a.r.force_on_j.norm() == 0.0);
    CHECK(a.s.phase == InterfacePhase::failed);
    CHECK(a.to(1e-3, 0) == PairOutcome::none);
    CHECK(a.r.force_on_j.norm() == 0.0);
    CHECK(a.to(-1e-3, 1e-3) == PairOutcome::none);  // compression is the contact law's now
    CHECK(a.r.force_on_j.norm() == 0.0);
    CHECK(a.law.stiffness(a.p, a.s).normal == 0.0);
    CHECK(a.law.stiffness(a.p, a.s).shear == 0.0);
    CHECK(a.law.strain_energy(a.p, a.s) == 0.0);
    CHECK(SofteningInterface::residual(a.p, a.s) == 0.0);
}

TEST_CASE("softening interface: softening does not depend on the step size") {
    Pair coarse, fine;
    coarse.to(3e-3, 0);
    for (int k = 1; k <= 3000; ++k) fine.to(k * 1e-6, 0);
    CHECK(fine.tension() == rel(coarse.tension(), 1e-9));
    CHECK(fine.s.plastic_displacement == rel(coarse.s.plastic_displacement, 1e-9));
}

TEST_CASE("softening interface: pure shear") {
    Pair a;
    CHECK(a.to(0, 0.5e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-0.25, 1e-12));  // K^s = 500, resisting the slide
    CHECK(SofteningInterface::strength_now(a.p, a.s) == rel(0.5, 1e-12));  // F_max at alpha = pi/2 is F_c^s
    CHECK(a.to(0, 0.999e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-0.4995, 1e-12));
    CHECK(a.to(0, 1.001e-3) == PairOutcome::yielded);
    CHECK(a.shear() == rel(-(0.5 - 0.0005 / 3.0), 1e-9));
    CHECK(a.to(0, 2e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-(0.5 - 0.5 / 3.0), 1e-9));
    CHECK(a.to(0, 3e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-0.5 / 3.0, 1e-9));  // slope -500/3 N/m
    CHECK(a.s.plastic_shear == rel(1e-3 / 0.375, 1e-9));
    CHECK(a.s.plastic_normal == 0.0);
    CHECK(std::abs(a.tension()) < 1e-12);
    // Unloading with K^s; reversing the slide meets the same reduced strength.
    CHECK(a.to(0, 2.8e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-500.0 * (2.8e-3 - 1e-3 / 0.375), 1e-9));
    CHECK(a.to(0, 2.4e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(500.0 * (1e-3 / 0.375 - 2.4e-3), 1e-9));
    CHECK(a.to(0, 2.99e-3) == PairOutcome::none);
    CHECK(a.to(0, 3.5e-3) == PairOutcome::none);
    CHECK(a.shear() == rel(-(0.5 - 1.25 / 3.0), 1e-9));
    CHECK(a.to(0, 4.01e-3) == PairOutcome::failed);
    CHECK(a.r.force_on_j.norm() == 0.0);
}

TEST_CASE("softening interface: mixed direction follows Eq 14") {
    // Proportional paths whose trial force makes angle alpha with the branch vector: the
    // first step past F_max yields. Steps of 1e-4 N in |F|, offset so that none lands on
    // F_max itself, bracket it.
    for (const double deg : {0.0, 30.0, 45.0, 60.0, 90.0}) {
        CAPTURE(deg);
        const double alpha = deg * std::numbers::pi / 180.0;
        const double fmax = (1.0 - 2.0 * alpha / std::numbers::pi) * 1.0 + 2.0 * alpha / std::numbers::pi * 0.5;
        Pair a;
        double last_elastic = 0.0, first_yield = 0.0;
        for (int k = 1; k <= 20000; ++k) {
            const double f = k * 1e-4 + 3.7e-6;
            if (a.to(f * std::cos(alpha) / 1000.0, -f * std::sin(alpha) / 500.0) == PairOutcome::yielded) {
                first_yield = f;
                break;
            }
            last_elastic = f;
            CHECK(SofteningInterface::strength_now(a.p, a.s) == rel(fmax, 1e-9));
        }
        CHECK(last_elastic <= fmax + 1e-12);
        CHECK(first_yield > fmax);
        CHECK(first_yield - last_elastic == rel(1e-4, 1e-6));
        // On the surface, with alpha kept: F = F_max(alpha) (1 - u_p/U).
        const double F = std::hypot(a.tension(), a.shear());
        CHECK(F == rel(fmax * (1.0 - a.s.plastic_displacement / 4e-3), 1e-12));
        CHECK(std::abs(std::atan2(std::abs(a.shear()), a.tension()) - alpha) < 1e-9);
    }
    // At 45 degrees F_max = (F_c^n + F_c^s)/2 = 0.75 N; the resultant 0.7495 is elastic, 0.7509 yields.
    Pair b;
    CHECK(b.to(0.53e-3, -1.06e-3) == PairOutcome::none);
    CHECK(std::hypot(b.tension(), b.shear()) == rel(0.53 * std::sqrt(2.0), 1e-9));
    CHECK(b.to(0.531e-3, -1.062e-3) == PairOutcome::yielded);
    // Return at fixed alpha: F = lambda F_trial, u_p = (1 - lambda) |elastic trial|, numbers
    // worked by hand: e = 0.531e-3 sqrt 5, h = 0.75 e / U, lambda = (0.75 - h) / (F_trial - h).
    const double e = 0.531e-3 * std::sqrt(5.0), h = 0.75 * e / 4e-3, ftr = 0.531 * std::sqrt(2.0);
    const double lambda = (0.75 - h) / (ftr - h);
    CHECK(std::hypot(b.tension(), b.shear()) == rel(lambda * ftr, 1e-9));
    CHECK(b.s.plastic_displacement == rel((1.0 - lambda) * e, 1e-9));
    CHECK(b.s.plastic_normal == rel((1.0 - lambda) * 0.531e-3, 1e-9));
    CHECK(b.s.plastic_shear == rel(-(1.0 - lambda) * 1.062e-3, 1e-9));
}

TEST_CASE("softening interface: compression is not limited") {
    Pair a;
    CHECK(a.to(-5e-3, 0) == PairOutcome::none);  // 5 N, five times F_c^n
    CHECK(a.tension() == rel(-5.0, 1e-12));
    CHECK(a.s.phase == InterfacePhase::elastic);
    CHECK(a.to(-50e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(-50.0, 1e-12));
    // Shear under compression: limited by F_c^s alone (alpha = pi/2), not raised by the
    // pressure; the normal force stays elastic while the shear softens.
    CHECK(a.to(-50e-3, 0.999e-3) == PairOutcome::none);
    CHECK(a.to(-50e-3, 2e-3) == PairOutcome::yielded);
    CHECK(a.shear() == rel(-(0.5 - 0.5 / 3.0), 1e-9));
    CHECK(a.tension() == rel(-50.0, 1e-12));
    CHECK(a.s.plastic_normal == 0.0);
    CHECK(a.to(-50e-3, 4.01e-3) == PairOutcome::failed);
}

TEST_CASE("softening interface: limit shorter than the peak displacement fails at the peak") {
    auto m = round_material();
    m.plastic_displacement_limit = 0.5e-3;  // snap-back: no softening branch to follow
    Pair a(m);
    CHECK(a.to(0.999e-3, 0) == PairOutcome::none);
    CHECK(a.to(1.001e-3, 0) == PairOutcome::failed);
    CHECK(a.r.force_on_j.norm() == 0.0);
}

TEST_CASE("softening interface: perfectly plastic with an infinite limit") {
    auto m = round_material();
    m.plastic_displacement_limit = INFINITY;
    Pair a(m);
    CHECK(a.to(1.5e-3, 0) == PairOutcome::yielded);
    CHECK(a.tension() == rel(1.0, 1e-12));
    CHECK(a.to(50e-3, 0) == PairOutcome::none);
    CHECK(a.tension() == rel(1.0, 1e-12));
}

TEST_CASE("softening interface: bad parameters name themselves") {
    auto bad = [](auto edit) {
        auto m = round_material();
        edit(m);
        return m;
    };
    using M = InterfaceMaterial;
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.normal_stiffness = -1.0; })),
                         doctest::Contains("normal_stiffness"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.normal_stiffness = 0.0; })),
                         doctest::Contains("effective_modulus"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.effective_modulus = NAN; })),
                         doctest::Contains("effective_modulus"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.stiffness_ratio = 0.0; })),
                         doctest::Contains("stiffness_ratio"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.radius_multiplier = -2.0; })),
                         doctest::Contains("radius_multiplier"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.peak_tensile_force = 0.0; })),
                         doctest::Contains("tensile_strength"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.peak_shear_force = -1.0; })),
                         doctest::Contains("peak_shear_force"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.shear_strength = NAN; })),
                         doctest::Contains("shear_strength"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.plastic_displacement_limit = -1e-3; })),
                         doctest::Contains("plastic_displacement_limit"), InvalidArgument);
    CHECK_THROWS_WITH_AS(SofteningInterface(bad([](M& m) { m.softening_ratio = 0.0; })),
                         doctest::Contains("softening_ratio"), InvalidArgument);
    // No material for a phase pair.
    SofteningInterface law;
    law.set_material(1, 2, round_material());
    CHECK(law.material(2, 1).peak_tensile_force == 1.0);
    CHECK_THROWS_WITH_AS(law.make_params({1.0, 1.0, 2.0, 0, 0}), doctest::Contains("phases (0, 0)"), InvalidArgument);
}
