// Biaxial paths (experiment/biaxial.hpp) on a bonded hexagonal lattice with breakable bonds
// (seconds): the uniaxial paths fail on their own axis; path A holds tau23 while the tension
// rises and path B holds sigma22 while shearing, each within a stated band; the envelope's
// uniaxial points, used as the criteria's strengths, give exposure 1 there; bad options are
// refused by name.
#include "test_support.hpp"

#include "crackle/criteria/hashin.hpp"
#include "crackle/criteria/puck.hpp"
#include "crackle/experiment/biaxial.hpp"
#include "crackle/specimen/hex_lattice.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace crackle;
using namespace crackle::experiment;

namespace {

BiaxialResult run(BiaxialPath path, double target = 0.0, bool pure_shear = true, double max_strain = 0.0,
                  std::int64_t records = BiaxialTest{}.records) {
    auto m = test::breakable_hex_lattice();
    BiaxialTest t;
    t.path = path;
    t.target = target;
    t.pure_shear = pure_shear;
    t.strain_per_transit = 2e-4;
    t.max_strain = max_strain;
    t.records = records;
    auto r = run_biaxial_test(m, t);
    MESSAGE(std::string(to_string(path)) << " target " << target << ": peak sigma22 " << r.peak.sigma22 * 1e-6
                                         << " MPa, tau23 " << r.peak.tau23 * 1e-6 << " MPa (strength " << r.strength * 1e-6
                                         << ", on records " << r.record_strength * 1e-6 << "), " << r.steps << " steps, "
                                         << r.at_end.matrix_cracks() << " cracks (phase 0 bonds), held ["
                                         << r.held.min << ", " << r.held.max << "] of " << r.held.target);
    for (const auto& w : r.warnings) MESSAGE(w);
    return r;
}

// The curve's damage columns: never falling, and at the last record no more than the run's
// own count of the events since loading began (the run may end a few steps after it).
void check_damage_columns(const BiaxialResult& r) {
    CAPTURE(std::string(to_string(r.path)));
    REQUIRE(r.records.size() > 2);
    for (const char* c : {"debonds", "matrix_tensile_cracks", "matrix_shear_cracks", "fibre_breaks", "interface_yields"})
        for (std::size_t i = 1; i < r.records.size(); ++i) {
            CAPTURE(c);
            CAPTURE(i);
            REQUIRE(r.records.at(i, c) >= r.records.at(i - 1, c));
        }
    const auto last = r.records.size() - 1;
    const double cracks = r.records.at(last, "matrix_tensile_cracks") + r.records.at(last, "matrix_shear_cracks");
    CHECK(cracks <= static_cast<double>(r.at_end.matrix_cracks()));
    CHECK(cracks >= static_cast<double>(r.at_peak.matrix_cracks()));  // the last record is past the peak
    CHECK(r.records.at(0, "matrix_tensile_cracks") + r.records.at(0, "matrix_shear_cracks") == 0.0);
}

}  // namespace

TEST_CASE("biaxial: uniaxial points on their axes, paths A and B hold their preload, criteria pass through C1-C3") {
    const auto c1 = run(BiaxialPath::tension);
    const auto c2 = run(BiaxialPath::shear);
    const auto c3 = run(BiaxialPath::compression);
    for (const auto* c : {&c1, &c2, &c3}) {
        CHECK(c->complete);
        CAPTURE(std::string(to_string(c->path)));
        CHECK(c->failure_strain > c->strain_at_peak);  // final failure after the peak
        CHECK(c->at_end.matrix_cracks() > c->at_peak.matrix_cracks());
        check_damage_columns(*c);
    }
    CHECK(c1.peak.sigma22 > 5e6);
    CHECK(c1.peak.tau23 == 0.0);  // the shear direction is free: no force along it
    CHECK(c1.strength == doctest::Approx(c1.peak.sigma22));
    CHECK(c2.peak.tau23 > 5e6);
    // Pure shear: the normal servo keeps sigma22 near 0 where fixed edges react (below).
    CHECK(std::abs(c2.peak.sigma22) < 0.05 * c2.peak.tau23);
    CHECK(c3.peak.sigma22 < -5e6);
    CHECK(c3.strength == doctest::Approx(-c3.peak.sigma22));
    // The strength is the largest stress at any step, not at a record: ten times the records
    // find the same bits, and the largest record lies below it (this C2: 12.78 vs 13.17 MPa).
    const auto c2_dense = run(BiaxialPath::shear, 0.0, true, 0.0, 10 * BiaxialTest{}.records);
    CHECK(c2_dense.strength == c2.strength);
    CHECK(c2_dense.peak_step == c2.peak_step);
    for (const auto* c : {&c1, &c2, &c3}) CHECK(c->record_strength <= c->strength);
    CHECK(c2.record_strength < 0.99 * c2.strength);
    CHECK(c2_dense.record_strength > c2.record_strength);

    const criteria::Strengths s{.Yc = c3.strength, .Yt = c1.strength, .St = c2.strength};
    CHECK(criteria::hashin_exposure(s, {c1.peak.sigma22, c1.peak.tau23}) == doctest::Approx(1.0));
    CHECK(criteria::hashin_exposure(s, {0.0, c2.strength}) == doctest::Approx(1.0));
    CHECK(criteria::hashin_exposure(s, {c3.peak.sigma22, c3.peak.tau23}) == doctest::Approx(1.0));
    CHECK(criteria::puck_search(s, {c1.peak.sigma22, 0.0}).exposure == doctest::Approx(1.0).epsilon(1e-3));
    CHECK(criteria::puck_search(s, {c3.peak.sigma22, 0.0}).exposure == doctest::Approx(1.0).epsilon(1e-3));

    // Path A: the held shear is carried by the pairs within 5 % while the tension rises to failure.
    const double tau = 0.6 * c2.strength;  // about 7.7 MPa: the reaction's noise is about 0.4 MPa, so lower targets read > 5 %
    const auto a = run(BiaxialPath::path_a, tau);
    CHECK(a.complete);
    REQUIRE(a.held.records > 10);
    CHECK(a.held.worst_relative() < 0.05);
    CHECK(a.peak.tau23 >= tau);  // held at the force it had when tau was first reached
    CHECK(a.peak.tau23 < 1.1 * tau);
    CHECK(a.peak.sigma22 > 0.2 * c1.strength);
    CHECK(a.peak.sigma22 < 1.5 * c1.strength);
    // The shear stage's step estimate (to its 8 % strain cap) is at the drive's full speed, not at
    // the soft start's first v / ramp: that one was ramp x larger and refused slow large RVEs.
    const double full_speed_estimate = 0.08 / (a.strain_rate * a.dt);
    CHECK(static_cast<double>(a.stages.front().estimated_steps) == doctest::Approx(full_speed_estimate).epsilon(1e-3));

    // Path B: the servo holds sigma22 within 5 % while the edges shear to failure.
    const double sigma = 0.4 * c3.strength;
    const auto b = run(BiaxialPath::path_b, sigma);
    CHECK(b.complete);
    REQUIRE(b.held.records > 10);
    CHECK(b.held.worst_relative() < 0.05);
    CHECK(b.peak.sigma22 == doctest::Approx(-sigma).epsilon(0.05));
    CHECK(b.peak.tau23 > 0.2 * c2.strength);
    check_damage_columns(a);
    check_damage_columns(b);
}

TEST_CASE("biaxial: C2 with the edges' normal fixed reacts in sigma22; servoed it stays near 0 throughout") {
    const auto fixed = run(BiaxialPath::shear, 0.0, false);
    const auto servo = run(BiaxialPath::shear, 0.0, true);
    CHECK(fixed.complete);
    CHECK(servo.complete);
    MESSAGE("fixed: tau23 " << fixed.peak.tau23 << " Pa with sigma22 " << fixed.peak.sigma22 << "; servo: tau23 "
                            << servo.peak.tau23 << " with sigma22 " << servo.peak.sigma22);
    CHECK(std::abs(fixed.peak.sigma22) > 0.2 * fixed.peak.tau23);
    // Every record up to the peak (start-up wave included): |sigma22| within 10 % of the peak tau23.
    const auto& st = servo.stages.back();
    double worst = 0.0;
    for (std::size_t i = servo.stages.front().first_record + 1; i <= st.peak_record; ++i)
        worst = std::max(worst, std::abs(servo.records.at(i, "sigma22_Pa")));
    MESSAGE("servo: largest |sigma22| up to the peak " << worst << " Pa");
    CHECK(worst < 0.10 * servo.peak.tau23);
}

// Proportional loading at 5e-5 per transit (a quarter of the other tests' rate: at 2e-4 the
// lattice peaks within a few hundred steps, faster than any servo settles).
namespace {
BiaxialResult run_ray(double ratio, ProportionalDrive drive) {
    auto m = test::breakable_hex_lattice();
    BiaxialTest t{.path = BiaxialPath::proportional, .target = ratio, .strain_per_transit = 5e-5};
    t.proportional_drive = drive;
    auto r = run_biaxial_test(m, t);
    MESSAGE("ratio " << ratio << ", " << std::string(to_string(r.drive)) << " driven: sigma22 " << r.peak.sigma22 * 1e-6
                     << " MPa, tau23 " << r.peak.tau23 * 1e-6 << " MPa, strength " << r.strength * 1e-6 << " ("
                     << std::string(strength_kind(r.path, r.drive)) << "), held [" << r.held.min << ", " << r.held.max
                     << "], error at the peak " << r.held_error_at_peak << ", " << r.steps << " steps");
    for (const auto& w : r.warnings) MESSAGE(w);
    return r;
}

// The largest |tau23 / |sigma22| / ratio - 1| over the records from where the driven stress passed
// half its peak up to the peak: the ray where it matters (early on, the servo is still catching up).
double worst_ratio_error_past_half(const BiaxialResult& r, double ratio) {
    const bool shear = r.drive == ProportionalDrive::shear;
    double worst = 0.0;
    const auto& st = r.stages.back();
    for (std::size_t i = r.stages[r.stages.size() - 2].first_record; i <= st.peak_record; ++i) {
        const double s = std::abs(r.records.at(i, "sigma22_Pa")), t = r.records.at(i, "tau23_Pa");
        if ((shear ? t : s) < 0.5 * r.strength) continue;
        worst = std::max(worst, std::abs(t / s / std::abs(ratio) - 1.0));
    }
    return worst;
}
}  // namespace

TEST_CASE("biaxial: proportional loading keeps its stress ratio") {
    const auto p = run_ray(0.5, ProportionalDrive::automatic);
    CHECK(p.drive == ProportionalDrive::normal);  // a tension-dominated ray: the normal driven
    CHECK(p.complete);
    REQUIRE(p.held.records > 10);
    CHECK(p.peak.tau23 / p.peak.sigma22 == doctest::Approx(0.5).epsilon(0.03));  // measured 1.5 %
    CHECK(p.held_error_at_peak == doctest::Approx(std::abs(p.peak.tau23 / p.peak.sigma22 / 0.5 - 1.0)));
    CHECK(worst_ratio_error_past_half(p, 0.5) < 0.1);  // measured 5.8 %
    CHECK(p.held.worst_relative() < 0.5);  // the servo catches up from rest early on (measured 41 %)

    // On the compression side the shear is driven (below).
    const auto c = run_ray(-0.3, ProportionalDrive::automatic);
    CHECK(c.drive == ProportionalDrive::shear);
    CHECK(c.complete);
    CHECK(c.peak.sigma22 < 0.0);
    CHECK(c.strength == c.peak.tau23);
    CHECK(std::abs(c.peak.tau23 / c.peak.sigma22) == doctest::Approx(0.3).epsilon(0.01));  // measured 0.13 %
    CHECK(worst_ratio_error_past_half(c, -0.3) < 0.01);
}

// A shear-dominated ray on the compression side: with the normal driven the shear cannot follow
// it near a shear failure and the point leaves its ray (ratio -1.5: 46 % off at the peak, -0.3:
// 17 %); the shear driven and the normal servoed (the automatic choice there) holds it.
TEST_CASE("biaxial: proportional loading on a compression ray drives the shear") {
    const auto automatic = run_ray(-1.5, ProportionalDrive::automatic);
    CHECK(automatic.drive == ProportionalDrive::shear);
    CHECK(automatic.complete);
    CHECK(automatic.failed);
    CHECK(automatic.peak.sigma22 < 0.0);
    CHECK(automatic.strength == automatic.peak.tau23);
    CHECK(automatic.held_error_at_peak < 0.01);  // measured 0.02 %
    CHECK(worst_ratio_error_past_half(automatic, -1.5) < 0.1);  // measured 7.9 %
    for (double ratio : {-1.5, -0.3}) {
        const auto normal = run_ray(ratio, ProportionalDrive::normal);
        CHECK(normal.drive == ProportionalDrive::normal);
        CHECK(normal.failed);
        CHECK(normal.held_error_at_peak > 0.1);
        CHECK_FALSE(normal.complete);
    }
}

// On the tension side, a shear-dominated ray (tau23 = 2 sigma22): the shear driven (the automatic
// choice above ratio 1) holds it closer than the normal driven (0.05 % against 2.6 %; at 2e-4 per
// transit 4 % against 13 %). Near the shear axis (ratio 4) neither holds it within 10 %.
TEST_CASE("biaxial: proportional loading on a shear-dominated tension ray drives the shear") {
    const auto automatic = run_ray(2.0, ProportionalDrive::automatic);
    CHECK(automatic.drive == ProportionalDrive::shear);
    CHECK(automatic.complete);
    CHECK(automatic.peak.sigma22 > 0.0);
    CHECK(automatic.held_error_at_peak < 0.01);
    const auto normal = run_ray(2.0, ProportionalDrive::normal);
    CHECK(normal.held_error_at_peak > 2.0 * automatic.held_error_at_peak);
}

TEST_CASE("biaxial: a point off its path at the peak is not complete, and says why") {
    auto m = test::breakable_hex_lattice();
    BiaxialTest t{.path = BiaxialPath::proportional, .target = 0.5, .strain_per_transit = 2e-4};
    t.held_tolerance = 1e-4;  // the same run as above, which holds its ratio within a few %
    const auto r = run_biaxial_test(m, t);
    CHECK(r.failed);  // it did break,
    CHECK(r.held_error_at_peak > t.held_tolerance);
    CHECK_FALSE(r.complete);  // but not on the ray it was asked for
    const bool said = std::any_of(r.warnings.begin(), r.warnings.end(),
                                  [](const std::string& w) { return w.find("off its path at the peak") != std::string::npos; });
    CHECK(said);
    for (const auto p : {BiaxialPath::path_a, BiaxialPath::path_b}) {
        auto mp = test::breakable_hex_lattice();
        BiaxialTest bad{.path = p, .target = 5e6, .strain_per_transit = 2e-4};
        bad.held_tolerance = -0.1;
        CHECK_THROWS_WITH_AS(run_biaxial_test(mp, bad), doctest::Contains("held_tolerance"), InvalidArgument);
    }
}

// `column` of r's records at absolute edge shear strain g, linearly between records.
double at_shear_strain(const BiaxialResult& r, double g, const char* column) {
    for (std::size_t i = 1; i < r.records.size(); ++i) {
        const double g0 = r.records.at(i - 1, "edge_shear_strain"), g1 = r.records.at(i, "edge_shear_strain");
        if (g0 <= g && g <= g1 && g1 > g0)
            return r.records.at(i - 1, column) + (g - g0) / (g1 - g0) * (r.records.at(i, column) - r.records.at(i - 1, column));
    }
    return std::nan("");
}

TEST_CASE("biaxial: path B standing at its strain cap is complete with a lower-bound strength; tension there is not") {
    const double sigma = 69e6;  // 0.4 x this lattice's C3 (172.9 MPa), as above
    const auto full = run(BiaxialPath::path_b, sigma);
    REQUIRE(full.complete);
    CHECK(full.end == StrengthEnd::final_drop);
    // Capped at half the strain of its peak, the shear stress is still rising there.
    const double cap = 0.5 * full.strain_at_peak;
    const auto b = run(BiaxialPath::path_b, sigma, true, cap);
    CHECK(b.complete);
    CHECK_FALSE(b.failed);
    CHECK(b.end == StrengthEnd::strain_cap);
    CHECK(std::isnan(b.failure_strain));
    CHECK(b.strength < full.strength);
    bool said = false;
    for (const auto& w : b.warnings) said = said || w.find("lower bound") != std::string::npos;
    CHECK(said);
    // The strength is the largest tau23 of the last stage, and the cap does not change the
    // loading: the uncapped run carried the same stress at the same strain.
    const auto& last = b.stages.back();
    std::size_t pk = b.stages[b.stages.size() - 2].first_record;
    for (std::size_t i = pk; i <= last.last_record; ++i)
        if (b.records.at(i, "tau23_Pa") > b.records.at(pk, "tau23_Pa")) pk = i;
    CHECK(b.strength == b.records.at(pk, "tau23_Pa"));
    const double g = b.records.at(pk, "edge_shear_strain");
    MESSAGE("capped at " << cap << ": " << b.strength * 1e-6 << " MPa at edge shear strain " << g << "; uncapped there "
                         << at_shear_strain(full, g, "tau23_Pa") * 1e-6 << " MPa, peak " << full.strength * 1e-6);
    CHECK(b.strength == doctest::Approx(at_shear_strain(full, g, "tau23_Pa")).epsilon(0.01));

    // Any other path that stands at its cap has not failed: incomplete, and it says so.
    const auto c1 = run(BiaxialPath::tension);
    const auto t = run(BiaxialPath::tension, 0.0, true, 0.5 * c1.strain_at_peak);
    CHECK_FALSE(t.complete);
    CHECK(t.end == StrengthEnd::final_drop);
    bool missed = false;
    for (const auto& w : t.warnings) missed = missed || w.find("not reached") != std::string::npos;
    CHECK(missed);
}

TEST_CASE("biaxial: bad options are refused by name") {
    auto m = test::breakable_hex_lattice();
    BiaxialTest t;
    t.path = BiaxialPath::path_a;
    CHECK_THROWS_WITH_AS(run_biaxial_test(m, t), doctest::Contains("path_a target"), InvalidArgument);
    t.path = BiaxialPath::tension;
    t.strain_per_transit = std::nan("");
    CHECK_THROWS_WITH_AS(run_biaxial_test(m, t), doctest::Contains("strain_per_transit"), InvalidArgument);
    CHECK_THROWS_WITH_AS(parse_biaxial_path("sideways"), doctest::Contains("sideways"), InvalidArgument);
}
