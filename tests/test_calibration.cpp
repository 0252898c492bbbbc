// Calibration (protocol/calibration.hpp, numeric/root_finding.hpp): the root finder on
// analytic functions (convergence, bracket search, its iteration limit and errors); the
// paper's Fig 6 trends on a small random packing (nu rises and E falls with alpha; E grows in
// proportion to kn while nu stays put); the elastic calibration converges to its tolerance.
#include "test_support.hpp"

#include "crackle/numeric/root_finding.hpp"
#include "crackle/io/json.hpp"
#include "crackle/protocol/calibration.hpp"
#include "crackle/specimen/parameters_io.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

using namespace crackle;
using crackle::test::rel_diff;

TEST_CASE("root finder: Brent converges on analytic functions") {
    SUBCASE("x^2 - 2 on [1, 2]") {
        const auto r = numeric::find_root([](double x) { return x * x - 2.0; }, 1.0, 2.0, {.f_tolerance = 1e-13});
        CHECK(r.root == doctest::Approx(std::sqrt(2.0)).epsilon(1e-12));
        CHECK(std::abs(r.f) <= 1e-13);
        CHECK(r.evaluations <= 10);
        CHECK(r.history.size() == static_cast<std::size_t>(r.evaluations));
    }
    SUBCASE("cos x - x to an x tolerance") {
        const auto r = numeric::find_root([](double x) { return std::cos(x) - x; }, 0.0, 1.0, {.x_tolerance = 1e-10});
        CHECK(r.root == doctest::Approx(0.7390851332151607).epsilon(1e-9));
        CHECK(r.bracket_hi - r.bracket_lo <= 1e-10);
    }
    SUBCASE("a step function: bisection safeguards the interpolation") {
        const auto r = numeric::find_root([](double x) { return x < 0.3 ? -1.0 : 1.0; }, 0.0, 1.0, {.x_tolerance = 1e-6});
        CHECK(r.bracket_lo <= 0.3);
        CHECK(r.bracket_hi >= 0.3);
        CHECK(r.bracket_hi - r.bracket_lo <= 1e-6);
        CHECK(r.evaluations < 40);
    }
    SUBCASE("outward bracket search for a monotone function") {
        const auto r = numeric::find_root_expanding([](double x) { return std::atan(x - 20.0); }, 1.0, 2.0, 0.1, 100.0,
                                                    {.f_tolerance = 1e-10});
        CHECK(r.root == doctest::Approx(20.0).epsilon(1e-9));
        const auto d = numeric::find_root_expanding([](double x) { return std::log(x / 0.3); }, 1.0, 2.0, 0.01, 100.0,
                                                    {.f_tolerance = 1e-10});
        CHECK(d.root == doctest::Approx(0.3).epsilon(1e-9));
    }
}

TEST_CASE("root finder: iteration limit and errors") {
    const auto f = [](double x) { return x * x * x - x - 1.0; };
    CHECK_THROWS_WITH_AS(numeric::find_root(f, 1.0, 2.0, {.f_tolerance = 1e-15, .max_evaluations = 4}),
                         doctest::Contains("max_evaluations = 4"), IterationLimitError);
    CHECK_THROWS_WITH_AS(numeric::find_root(f, 2.0, 3.0, {.f_tolerance = 1e-9}), doctest::Contains("same sign"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(numeric::find_root(f, 1.0, 2.0, {}), doctest::Contains("f_tolerance or x_tolerance"),
                         InvalidArgument);
    // The target out of reach: f stays positive on the whole allowed range.
    CHECK_THROWS_WITH_AS(numeric::find_root_expanding([](double x) { return 1.0 / (1.0 + x); }, 1.0, 2.0, 0.5, 10.0,
                                                      {.f_tolerance = 1e-6}),
                         doctest::Contains("out of reach"), InvalidArgument);
    CHECK_THROWS_AS(numeric::find_root([](double) { return NAN; }, 0.0, 1.0, {.f_tolerance = 1e-6}), InvalidArgument);
    // Not monotone: |f| falls from 2 to 4, rises at 8; the search must not turn back to 2 and
    // flip between the ends until the cap (what nu(alpha) of a small sample did).
    int calls = 0;
    const auto bowl = [&](double x) { return ++calls, 0.1 + (x - 5.0) * (x - 5.0) / 10.0; };
    CHECK_THROWS_WITH_AS(numeric::find_root_expanding(bowl, 2.0, 4.0, 1.0, 64.0, {.f_tolerance = 1e-6, .max_evaluations = 12}),
                         doctest::Contains("not monotone or does not bracket a root"), InvalidArgument);
    CHECK(calls == 3);
    try {
        numeric::find_root_expanding(bowl, 2.0, 4.0, 1.0, 64.0, {.f_tolerance = 1e-6});
    } catch (const InvalidArgument& e) {  // every evaluation, for the user to judge
        CHECK(std::string(e.what()).find("evaluations: 2 -> 1; 4 -> 0.2; 8 -> 1") != std::string::npos);
    }
}

namespace {

// A 10 um radius-expansion packing (about 370 discs), made once.
const specimen::Packing& small_packing() {
    static const specimen::Packing packed = [] {
        specimen::PackingSpec spec;
        spec.width = 10e-6;
        spec.seed = 3;
        spec.contact_modulus = 3e9;
        spec.density = 1200.0;
        return specimen::pack_radius_expansion(spec);
    }();
    return packed;
}

// Its calibration sample, made once.
const protocol::CalibrationSample& small_sample() {
    static const protocol::CalibrationSample bp =
        protocol::make_calibration_sample(small_packing(), protocol::calibration_bonding(1));
    return bp;
}

// Loaded at 1e4/s (the calibration default is 3e3/s): on this sample E and nu move by about 0.1 %
// and KE/SE stays below 1e-4, at a third of the steps.
protocol::CalibrationOptions quiet() {
    protocol::CalibrationOptions o;
    o.elastic.strain_rate = 1e4;
    return o;
}

}  // namespace

TEST_CASE("calibration: the paper's Fig 6 trends on a small random packing") {
    const auto& bp = small_sample();
    const auto o = quiet();
    auto run = [&](double alpha, double kn) {
        const auto m = specimen::BondedMaterial::tied(kn, alpha, INFINITY, 0.5, 1200.0);
        return protocol::compression_test(bp, m, o.elastic, "fig6");
    };
    const auto a1 = run(1.5, 3e9), a2 = run(3.0, 3e9), a3 = run(6.0, 3e9);
    MESSAGE("alpha 1.5/3/6: E " << a1.youngs_modulus << " " << a2.youngs_modulus << " " << a3.youngs_modulus << ", nu "
                                << a1.poisson_ratio << " " << a2.poisson_ratio << " " << a3.poisson_ratio);
    // Fig 6a: nu rises and E falls with alpha.
    CHECK(a1.poisson_ratio < a2.poisson_ratio);
    CHECK(a2.poisson_ratio < a3.poisson_ratio);
    CHECK(a1.youngs_modulus > a2.youngs_modulus);
    CHECK(a2.youngs_modulus > a3.youngs_modulus);
    for (const auto* r : {&a1, &a2, &a3}) CHECK(r->quasi_static);
    // Fig 6b: E in proportion to kn at fixed alpha, nu unchanged.
    const auto b = run(3.0, 6e9);
    MESSAGE("kn x2: E ratio " << b.youngs_modulus / a2.youngs_modulus << ", nu " << b.poisson_ratio);
    CHECK(rel_diff(b.youngs_modulus / a2.youngs_modulus, 2.0) < 0.01);
    CHECK(std::abs(b.poisson_ratio - a2.poisson_ratio) < 0.005);
}

TEST_CASE("calibration: alpha and kn converge to the targets within the tolerance") {
    const auto& bp = small_sample();
    auto o = quiet();
    o.targets = protocol::matrix_targets();
    o.tolerance = 0.005;
    protocol::CalibrationResult r;
    protocol::calibrate_elastic(bp, 1200.0, o, r);
    MESSAGE("alpha " << r.material.contact_stiffness_ratio << ", kn " << r.material.contact_modulus << ": E " << r.E << ", nu " << r.nu << " after "
                     << r.evaluations.size() << " tests");
    CHECK(rel_diff(r.nu, 0.259) <= 0.005 + 1e-9);
    CHECK(rel_diff(r.E, 3.12e9) <= 0.005 + 1e-9);
    CHECK(r.elastic_converged);
    CHECK(r.evaluations.size() <= 10);
    CHECK(r.all_quasi_static);
    // The nu search moved alpha; the E step moved only kn.
    std::size_t nu_stage = 0;
    for (const auto& e : r.evaluations) {
        if (e.stage == protocol::CalibrationStage::poisson) ++nu_stage;
        else CHECK(e.material.contact_stiffness_ratio == r.material.contact_stiffness_ratio);
    }
    CHECK(nu_stage >= 2);
}

TEST_CASE("calibration: a stage that misses its tolerance fails with its evaluations, never succeeds") {
    const auto& bp = small_sample();
    std::vector<std::string> lines;
    auto o = quiet();
    o.log = [&](std::string_view l) { lines.emplace_back(l); };
    SUBCASE("elastic: E is not met at the first guess of kn, and no rescale round is allowed") {
        o.max_rescales = 0;
        protocol::CalibrationResult r;
        try {
            protocol::calibrate_elastic(bp, 1200.0, o, r);
            FAIL("calibrate_elastic succeeded");
        } catch (const protocol::CalibrationError& e) {
            MESSAGE(std::string(e.what()));
            CHECK(std::string(e.what()).find("after 0 rescale rounds: outside the tolerance 0.5 %") != std::string::npos);
            CHECK(!e.result().elastic_converged);
            CHECK(!e.result().evaluations.empty());
            CHECK(lines.size() == e.result().evaluations.size());  // one log line per test, nothing printed
        }
    }
    SUBCASE("strength: a target the sample cannot reach within the tolerance") {
        protocol::CalibrationResult r;
        r.material = specimen::BondedMaterial::tied(2.5e9, 2.5, INFINITY, 0.5, 1200.0);
        o.strength.strain_rate = 3e4;
        o.targets.strength = 120e6;
        o.strength_tolerance = 1e-6;  // the peak of a 370-disc sample scatters by %: never met
        o.max_strength_iterations = 0;
        try {
            protocol::calibrate_strength(bp, o, r);
            FAIL("calibrate_strength succeeded");
        } catch (const protocol::CalibrationError& e) {
            MESSAGE(std::string(e.what()));
            CHECK(std::string(e.what()).find("against the target 120 MPa") != std::string::npos);
            CHECK(!e.result().strength_calibrated);
            CHECK(e.result().evaluations.size() == 4);  // first, two factors, one verification
        }
    }
}

TEST_CASE("calibration: its parameters probed on a fresh sample of the packing give its E and nu (the seed check)") {
    const auto& packed = small_packing();
    auto o = quiet();
    o.comparison_tests = false;
    const auto r = protocol::calibrate(packed, 1200.0, o);
    CHECK(r.elastic_converged);
    CHECK(std::isnan(r.G));  // no direct shear, no platen test
    CHECK(std::isnan(r.platen.youngs_modulus));
    CHECK(r.bonds > r.particles);
    // calibrate --check-parameters: the same sample (sigma_0 installed in the first material),
    // so the calibrated seed reproduces the calibration to the last digit.
    const auto again = protocol::elastic_probe(protocol::calibration_sample(packed, 1200.0, o), r.material, o.probe,
                                               o.probe_dt_factor);
    CHECK(again.E == r.E);
    CHECK(again.nu == r.nu);
    // Installed in the calibrated material instead (the seed check before): another sample.
    auto bonding = protocol::calibration_bonding(o.threads, o.damping);
    bonding.installed.target = o.installed_stress;
    const auto other = protocol::elastic_probe(protocol::make_calibration_sample(packed, bonding, r.material), r.material,
                                               o.probe, o.probe_dt_factor);
    MESSAGE("nu " << r.nu << " on the calibration's sample, " << other.nu << " installed in the calibrated material");
    CHECK(other.nu != r.nu);
}

TEST_CASE("calibration: bond_gap_ratio reaches the sample's bonding, and a wider gap bonds more pairs") {
    const auto& packed = small_packing();
    auto o = quiet();
    const auto narrow = protocol::calibration_sample(packed, 1200.0, o);
    o.bond_gap_ratio = 0.05;
    const auto wide = protocol::calibration_sample(packed, 1200.0, o);
    CHECK(narrow.bonding.gap_ratio == 0.01);
    CHECK(wide.bonding.gap_ratio == 0.05);
    const auto per_particle = [](const protocol::CalibrationSample& s) {
        return static_cast<double>(specimen::bond_pairs(s.packing, s.bonding).size()) / static_cast<double>(s.packing.size());
    };
    CHECK(per_particle(wide) > 1.02 * per_particle(narrow));
}

TEST_CASE("calibration: bad strength-chain options are refused by name, NaN and inf included") {
    const auto refused = [](auto set, const char* name) {
        auto o = quiet();
        set(o);
        CAPTURE(name);
        CHECK_THROWS_WITH_AS(protocol::check(o), doctest::Contains(name), InvalidArgument);
    };
    for (const double bad : {0.0, -1.0, double(NAN), double(INFINITY)}) {
        CAPTURE(bad);
        if (bad != 0.0) refused([&](auto& o) { o.expected_strength_ratio = bad; }, "expected_strength_ratio");
        refused([&](auto& o) { o.expected_strength_ratio = 1e-3; }, "expected_strength_ratio");  // not 0, absurd
        refused([&](auto& o) { o.strength_factors = {1.0, bad}; }, "strength_factors");
    }
    for (const double bad : {-1.0, 1.5, double(NAN), double(INFINITY)}) {
        CAPTURE(bad);
        refused([&](auto& o) { o.bond_gap_ratio = bad; }, "bond_gap_ratio");
    }
    for (const double bad : {-1.0, double(NAN), double(INFINITY)}) {
        CAPTURE(bad);
        refused([&](auto& o) { o.first_bond_strength = bad; }, "first_bond_strength");
        refused([&](auto& o) { o.strength_intercept_share = bad; }, "strength_intercept_share");
    }
    refused([](auto& o) { o.strength_intercept_share = 0.6; }, "strength_intercept_share");
    auto ok = quiet();
    ok.first_bond_strength = 0.0;  // 0: from the expected ratio
    ok.strength_intercept_share = 0.0;  // 0: through the origin
    ok.expected_strength_ratio = 0.0;   // 0: from the bond gap ratio
    CHECK_NOTHROW(protocol::check(ok));
}

TEST_CASE("calibration: the first strength run follows the bond gap, by hand") {
    using protocol::expected_strength_ratio_for;
    // The two measured points, and linear between them in the gap ratio; constant outside.
    CHECK(expected_strength_ratio_for(0.01) == 1.23);
    CHECK(expected_strength_ratio_for(0.05) == 1.60);
    CHECK(expected_strength_ratio_for(0.03) == doctest::Approx(1.415).epsilon(1e-12));
    CHECK(expected_strength_ratio_for(0.0) == 1.23);
    CHECK(expected_strength_ratio_for(0.5) == 1.60);
    auto o = quiet();
    o.targets.strength = 120e6;
    o.bond_gap_ratio = 0.05;
    CHECK(protocol::detail::first_bond_strength(o) == doctest::Approx(75e6).epsilon(1e-12));  // 120 / 1.60
    o.bond_gap_ratio = 0.01;
    CHECK(protocol::detail::first_bond_strength(o) == doctest::Approx(120e6 / 1.23).epsilon(1e-12));
    o.expected_strength_ratio = 1.5;  // given: the gap no longer matters
    CHECK(protocol::detail::first_bond_strength(o) == doctest::Approx(80e6).epsilon(1e-12));
    o.first_bond_strength = 70e6;  // given: overrides both
    CHECK(protocol::detail::first_bond_strength(o) == 70e6);
}

#ifdef CRACKLE_DATA_DIR
TEST_CASE("calibration: the first guess of the bond strength is within the strength tolerance of both shipped "
          "matrices' calibrated ones") {
    // Each shipped matrix calibration's own Y_mc / σ̄c against the ratio the first run would use at
    // its bond gap: a recalibration that moves it more than the 2 % tolerance (so the first run
    // would miss and cost the factor pair and a fit) fails here.
    for (const char* sub : {"", "gap0.01"}) {
        const auto dir = std::filesystem::path(CRACKLE_DATA_DIR) / "parameters" / sub;
        CAPTURE(dir.string());
        const auto summary = io::read_flat_json(dir / "matrix.summary.json");
        const double gap =
            specimen::read_bond_gap_ratio(dir / "matrix.json").value_or(specimen::legacy_bond_gap_ratio);
        const double ratio = summary.at("strength_Pa") / summary.at("bond_strength_Pa");
        CAPTURE(gap);
        CAPTURE(ratio);
        const double tolerance = protocol::CalibrationOptions{}.strength_tolerance;
        CHECK(std::abs(ratio / protocol::expected_strength_ratio_for(gap) - 1.0) < tolerance);
    }
}
#endif

TEST_CASE("calibration: the first strength run's prediction of the bond strength, by hand") {
    // The line through (100 MPa, 50 MPa) with intercept 0.06 x 120 = 7.2 MPa reaches 120 MPa at
    // 100 x 112.8 / 42.8 MPa; through the origin it would be 240 MPa.
    CHECK(protocol::detail::predicted_bond_strength(100e6, 50e6, 120e6, 0.06) ==
          doctest::Approx(100e6 * 112.8 / 42.8).epsilon(1e-12));
    CHECK(protocol::detail::predicted_bond_strength(100e6, 50e6, 120e6, 0.0) == doctest::Approx(240e6).epsilon(1e-12));
    // A first run that carried less than twice the intercept: the line would barely rise, so
    // the prediction falls back to the origin (100 x 120 / 10).
    CHECK(protocol::detail::predicted_bond_strength(100e6, 10e6, 120e6, 0.06) == doctest::Approx(1200e6).epsilon(1e-12));
}
