// Regression of the whole calibration (protocol/calibration.hpp) on a small seeded sample:
// elastic targets met to the tolerance, G predicted, the strength calibrated against bond
// strength, and the calibrated parameters pinned. The numbers are deterministic for a given
// binary and any thread count (checked: two threads give the same bits); another compiler or
// library may change the rounding slightly, and the pins allow 2-3 % for that. A change that
// alters the packing's contact network gives a different sample altogether: 370-disc samples of other seeds calibrate to alpha
// anywhere in 2.4-3.3, so a failure here after such a change means re-pinning, not a bug.
// Re-pinned when the method changed (sigma_0 before bonding): sigma_0 = 1 MPa installed before bonding (the
// radii shrink by ~1 % on this small box, so fewer pairs are bonded and the bond strength for
// 120 MPa rose from 84.5 to 261 MPa), E and nu on the small-strain tangent probe.
// Re-pinned when a bonded pair's contact moved into its bond's pass (engine/pair_links.hpp:
// the same forces, summed in another order, so the sample and the runs differ in the last bits
// and the calibration lands elsewhere within its tolerances): alpha 2.06105 -> 2.06011,
// kn 3.88418e9 -> 3.88467e9, bond strength 261.277 -> 261.759 MPa.
// Not re-pinned when the probes dropped their zero-strain state and the strength factors became
// 1.02 / 1.06 (the calibration in fewer rounds): bond strength 261.759 -> 260.853 MPa,
// inside the pin; on this sample neither factor run lands, so the fit and verification run.
// The sample renumbered along the space-filling curve (CalibrationOptions::spatial_order, the
// default since) is another sample in the sense above: sigma_0 installed in another summation
// order rearranges this 370-disc packing, and it calibrates to alpha 2.038, bond strength
// 207 MPa. So these pins keep the placement order; test_calibration covers the default.
#include "test_support.hpp"

#include "crackle/io/json.hpp"
#include "crackle/protocol/calibration.hpp"
#include "crackle/protocol/calibration_report.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

using namespace crackle;
using crackle::test::rel_diff;

namespace {
// The pinned sample: 10 um, seed 3 (370 discs), and the fast rates its tests are pinned at.
specimen::Packing pinned_packing() {
    specimen::PackingSpec spec;
    spec.width = 10e-6;
    spec.seed = 3;
    spec.contact_modulus = 3.12e9;
    spec.density = 1200.0;
    return specimen::pack_radius_expansion(spec);
}
protocol::CalibrationOptions pinned_options() {
    protocol::CalibrationOptions o;
    o.spatial_order = false;  // the pins are of the sample in placement order (see the top)
    // The strength chain the pins were made with: a first run at 0.6 x the target, factor runs
    // around its prediction through the origin (the defaults since start near the target).
    o.first_bond_strength = 72e6;
    o.strength_intercept_share = 0.0;
    o.strength_factors = {1.02, 1.06};
    o.elastic.strain_rate = o.shear.strain_rate = 1e4;
    o.strength.strain_rate = 3e4;
    return o;
}
}  // namespace

TEST_CASE("calibration: a seeded 10 um matrix sample calibrates to pinned parameters") {
    const auto pk = pinned_packing();
    auto o = pinned_options();
    const auto r = protocol::calibrate(pk, 1200.0, o);
    MESSAGE("alpha " << r.material.contact_stiffness_ratio << ", kn " << r.material.contact_modulus << ", bond strength "
                     << r.material.tensile_strength
                     << ": E " << r.E << ", nu " << r.nu << ", G " << r.G << ", strength " << r.strength << " ("
                     << r.evaluations.size() << " tests, " << r.wall_seconds << " s); G probe " << r.G_probe
                     << ", E/(2(1+nu)) " << r.G_isotropic << "; platen E " << r.platen.youngs_modulus << "; wall stress "
                     << r.installed.before << " -> " << r.installed.after << " Pa");
    CHECK(rel_diff(r.E, 3.12e9) <= 0.005 + 1e-9);
    CHECK(rel_diff(r.nu, 0.259) <= 0.005 + 1e-9);
    CHECK(r.strength_calibrated);
    CHECK(rel_diff(r.strength, 120e6) <= 0.05);  // scatter of a 370-disc sample's peak
    CHECK(r.cohesion == doctest::Approx(39.7e6).epsilon(2e-3));
    CHECK(r.strength_line.slope > 0.0);  // Fig 7: strength rises with bond strength
    // The fit reads each run's largest record; the peak at any step is reported beside it.
    for (const auto& e : r.evaluations)
        if (e.stage == protocol::CalibrationStage::strength) {
            CHECK(e.result.peak_stress_any_step >= e.result.peak_stress);
            MESSAGE("bond strength " << e.material.tensile_strength * 1e-6 << " MPa: peak " << e.result.peak_stress * 1e-6
                                     << " on records, " << e.result.peak_stress_any_step * 1e-6 << " at any step");
        }
    CHECK(r.all_quasi_static);
    // G of an isotropic solid would be E / 2(1 + nu) = 1.239 GPa; a 370-disc sample is
    // anisotropic by tens of % (this one: G about 19 % above).
    CHECK(rel_diff(r.G, 3.12e9 / (2.0 * 1.259)) < 0.3);
    CHECK(rel_diff(r.G_probe, r.G_isotropic) < 0.3);
    CHECK(r.G_isotropic == doctest::Approx(r.E / (2.0 * (1.0 + r.nu))));
    // (The platen E is reported, not checked here: on 370 discs at this fast rate it came out
    // 10 % below the probe's, on 20 and 63 um samples 13 % and 8 % above it.)
    CHECK(r.platen.youngs_modulus > 0.0);
    CHECK(r.installed.before > 5e6);
    CHECK(std::abs(r.installed.after / 1e6 - 1.0) <= 0.1);
    // Pins (this binary: see the header).
    CHECK(rel_diff(r.material.contact_stiffness_ratio, 2.06011) < 0.02);
    CHECK(rel_diff(r.material.contact_modulus, 3.88467e9) < 0.02);
    CHECK(rel_diff(r.material.tensile_strength, 261.759e6) < 0.03);
    CHECK(r.material.shear_strength == r.material.tensile_strength);
    CHECK(r.material.density == 1200.0);
    CHECK(r.warnings.empty());

    const auto dir = test::test_dir("calibration_regression");
    protocol::write_table3(r, dir, "matrix");
    protocol::write_parameters(r, dir / "parameters.json");
    protocol::write_summary(r, dir / "summary.json");
    protocol::write_calibration_plots(r, dir);
    for (const char* f : {"fig6a_E.svg", "fig6a_nu.svg", "fig6b_E.svg", "fig6b_nu.svg", "fig7_strength.svg"}) {
        CAPTURE(f);
        CHECK(std::filesystem::exists(dir / f));
    }
    const auto p = io::read_flat_json(dir / "parameters.json");
    for (const char* key : {"alpha", "contact_modulus_Pa", "particle_kn_N_m", "particle_ks_N_m", "bond_effective_modulus_Pa",
                            "bond_stiffness_ratio", "bond_tensile_strength_Pa", "bond_shear_strength_Pa", "friction",
                            "density_kg_m3"}) {
        CAPTURE(key);
        CHECK(p.count(key) == 1);
    }
    CHECK(p.at("alpha") == r.material.contact_stiffness_ratio);
    const auto s = io::read_flat_json(dir / "summary.json");
    for (const char* key : {"E_Pa", "nu", "G_Pa", "strength_Pa", "E_error", "nu_error", "G_error", "strength_error", "alpha",
                            "kn", "bond_strength_Pa", "wall_s", "G_probe_Pa", "G_isotropic_Pa", "C66_Pa", "E_platen_Pa",
                            "wall_stress_before_Pa", "wall_stress_after_Pa"}) {
        CAPTURE(key);
        CHECK(s.count(key) == 1);
    }
    CHECK(std::filesystem::exists(dir / "table3.md"));

    // Two threads: the same numbers to the bit (one elastic test; the packing has its own tests).
    auto load = o.elastic;
    load.target_strain = 5e-4;
    const auto one = protocol::make_calibration_sample(pk, protocol::calibration_bonding(1));
    const auto two = protocol::make_calibration_sample(pk, protocol::calibration_bonding(2));
    const auto a1 = protocol::compression_test(one, r.material, load, "threads1");
    const auto a2 = protocol::compression_test(two, r.material, load, "threads2");
    CHECK(a1.youngs_modulus == a2.youngs_modulus);
    CHECK(a1.poisson_ratio == a2.poisson_ratio);

    // Tests side by side (probes, comparison tests, strength points: two at a time on one
    // thread each): the same calibration to the bit, its evaluations in the same order, and
    // every test logged once. (One thread each: run by hand, a test binary keeps libgomp's
    // spinning wait policy, under which 2-thread steps of this small sample crawl on a busy
    // machine; ctest sets the passive one, tests/CMakeLists.txt.)
    auto side = o;
    side.concurrent_tests = 2;
    std::vector<std::string> lines;
    side.log = [&](std::string_view l) { lines.emplace_back(l); };
    const auto c = protocol::calibrate(pk, 1200.0, side);
    CHECK(c.material.contact_stiffness_ratio == r.material.contact_stiffness_ratio);
    CHECK(c.material.contact_modulus == r.material.contact_modulus);
    CHECK(c.material.tensile_strength == r.material.tensile_strength);
    CHECK(c.E == r.E);
    CHECK(c.nu == r.nu);
    CHECK(c.G == r.G);
    CHECK(c.platen.youngs_modulus == r.platen.youngs_modulus);
    CHECK(c.strength == r.strength);
    REQUIRE(c.evaluations.size() == r.evaluations.size());
    for (std::size_t k = 0; k < r.evaluations.size(); ++k) {
        CAPTURE(k);
        CHECK(c.evaluations[k].stage == r.evaluations[k].stage);
        CHECK(c.evaluations[k].material.tensile_strength == r.evaluations[k].material.tensile_strength);
        CHECK(c.evaluations[k].result.peak_stress == r.evaluations[k].result.peak_stress);
        CHECK(c.evaluations[k].result.poisson_ratio == r.evaluations[k].result.poisson_ratio);
    }
    CHECK(lines.size() == c.evaluations.size() + 1);  // and the G comparison line
    MESSAGE("side by side: " << c.wall_seconds << " s against " << r.wall_seconds << " s one after another");
}

TEST_CASE("calibration: a strength-factor run within the tolerance is the result, and no verification runs") {
    const auto pk = pinned_packing();
    auto o = pinned_options();
    // On this sample the first run (72 MPa) peaks at 39.07 MPa, so the prediction through the
    // origin is 221.1 MPa and the case above verifies 260.85 MPa -> 118.77 MPa: a factor of 1.18
    // lands within 2 %, 1.30 far above.
    o.strength_factors = {1.18, 1.30};
    o.concurrent_tests = 2;
    const auto r = protocol::calibrate(pk, 1200.0, o);
    std::vector<const protocol::Evaluation*> runs;
    for (const auto& e : r.evaluations)
        if (e.stage == protocol::CalibrationStage::strength) runs.push_back(&e);
    REQUIRE(runs.size() == 3);  // the first run and the two factor runs: no verification
    CHECK(r.strength_calibrated);
    CHECK(rel_diff(r.strength, 120e6) <= o.strength_tolerance);
    CHECK(r.strength == runs[1]->result.peak_stress);  // the 1.18 run, the one within 2 %
    CHECK(r.material.tensile_strength == runs[1]->material.tensile_strength);
    CHECK(rel_diff(runs[1]->material.tensile_strength, 1.18 * 72e6 * 120e6 / runs[0]->result.peak_stress) < 1e-12);
    CHECK(r.platen.youngs_modulus > 0.0);  // the platen test ran alone, in the verification's slot
    CHECK(r.G > 0.0);
}

TEST_CASE("calibration: a first strength run within the tolerance is the calibration, alone") {
    const auto pk = pinned_packing();
    auto o = pinned_options();
    o.first_bond_strength = 260.853e6;  // the bond strength the pinned case verifies (118.77 MPa)
    o.concurrent_tests = 2;
    const auto r = protocol::calibrate(pk, 1200.0, o);
    std::size_t runs = 0;
    for (const auto& e : r.evaluations) runs += e.stage == protocol::CalibrationStage::strength;
    CHECK(runs == 1);
    CHECK(r.strength_calibrated);
    CHECK(rel_diff(r.strength, 120e6) <= o.strength_tolerance);
    CHECK(r.material.tensile_strength == 260.853e6);
    CHECK(!std::isfinite(r.strength_line.slope));  // one point: no line, and none is drawn
    CHECK(r.platen.youngs_modulus > 0.0);          // the comparison tests ran beside it
    CHECK(r.G > 0.0);
    const auto dir = test::test_dir("calibration_first_run");
    protocol::write_summary(r, dir / "summary.json");
    protocol::write_calibration_plots(r, dir);
    CHECK(std::filesystem::exists(dir / "fig7_strength.svg"));
}

TEST_CASE("calibration: the default strength chain on a sample far from the expected ratio") {
    // This 370-disc sample peaks at about 0.46 x its bond strength, not the 63 um sample's 1.23,
    // so the first run (97.6 MPa) misses by far; the prediction from it with the intercept share
    // (0.06 x the target) puts the factor runs near the root (260.85 MPa in the case above).
    const auto pk = pinned_packing();
    auto o = protocol::CalibrationOptions{};
    o.spatial_order = false;
    o.elastic.strain_rate = o.shear.strain_rate = 1e4;
    o.strength.strain_rate = 3e4;
    o.concurrent_tests = 2;
    const auto r = protocol::calibrate(pk, 1200.0, o);
    std::vector<const protocol::Evaluation*> runs;
    for (const auto& e : r.evaluations)
        if (e.stage == protocol::CalibrationStage::strength) runs.push_back(&e);
    REQUIRE(runs.size() >= 3);
    CHECK(rel_diff(runs[0]->material.tensile_strength, 120e6 / 1.23) < 1e-12);
    const double s0 = runs[0]->material.tensile_strength, y0 = runs[0]->result.peak_stress;
    const double guess = s0 * (120e6 - 0.06 * 120e6) / (y0 - 0.06 * 120e6);
    CHECK(rel_diff(runs[1]->material.tensile_strength, 0.98 * guess) < 1e-12);
    CHECK(rel_diff(runs[2]->material.tensile_strength, 1.02 * guess) < 1e-12);
    MESSAGE("first run " << s0 * 1e-6 << " MPa -> " << y0 * 1e-6 << " MPa; prediction " << guess * 1e-6 << " MPa; "
                         << runs.size() << " strength runs; calibrated " << r.material.tensile_strength * 1e-6 << " MPa");
    CHECK(rel_diff(guess, 260.853e6) < 0.05);  // the corrected prediction (through the origin: 15 % low)
    CHECK(r.strength_calibrated);
    CHECK(rel_diff(r.strength, 120e6) <= o.strength_tolerance);
}
