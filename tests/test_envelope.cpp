// The failure-envelope code (experiment/envelope_*.hpp) on the bonded lattice of
// test_biaxial.cpp (seconds): the plan places the intermediate points between the uniaxial
// ones; a point survives its trip through summary.json; the strengths come from the right
// cases, so that the criteria pass through the lattice's own C1, C2, C3 (exposure 1); a
// path-B point placed by the plan holds its sigma22; the pictures name what they show; an
// envelope folder refuses a rerun with other RVE materials.
#include "test_out.hpp"
#include "test_support.hpp"
#include "../examples/support/materials.hpp"

#include "crackle/experiment/biaxial.hpp"
#include "crackle/experiment/envelope_plot.hpp"
#include "crackle/experiment/envelope_sweep.hpp"
#include "crackle/experiment/path_comparison.hpp"
#include "crackle/specimen/hex_lattice.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace crackle;
using namespace crackle::experiment;

namespace {

bool svg_of_pts_without_rays_has_no_rays(const std::vector<EnvelopePoint>& pts, const std::vector<CriteriaRow>& rows) {
    return envelope_plot(pts, rows, "lattice").svg().find("proportional rays") == std::string::npos;
}

// Runs the case on a fresh lattice and brings its point back through summary.json's text.
EnvelopePoint run_case(const EnvelopeCase& c) {
    auto m = test::breakable_hex_lattice();
    const auto r = run_biaxial_test(m, {.path = c.path, .target = c.target, .strain_per_transit = 2e-4});
    io::JsonSummary js;
    envelope_point(c, r).to_summary(js);
    js.set("complete", r.complete);
    std::vector<std::pair<std::string, std::string>> values;
    for (const auto& [k, v] : io::parse_flat_json(js.str())) values.emplace_back(k, std::isnan(v) ? "null" : fmt::format("{}", v));
    for (const auto& [k, v] : io::parse_flat_json_strings(js.str())) values.emplace_back(k, v);
    const auto p = envelope_point_from_summary(c.id, values);
    CHECK(p.strength == r.strength);
    CHECK(p.sigma22 == r.peak.sigma22);
    CHECK(p.matrix_cracks == r.at_end.matrix_cracks());
    CHECK(p.end == r.end);
    MESSAGE(c.id << ": sigma22 " << p.sigma22 * 1e-6 << " MPa, tau23 " << p.tau23 * 1e-6 << " MPa, "
                 << p.matrix_cracks << " cracks, band " << p.crack_angle_deg << " deg");
    return p;
}

}  // namespace

TEST_CASE("envelope plan: intermediate points between the uniaxial ones; bad fractions refused") {
    const criteria::Strengths s{.Yc = 150e6, .Yt = 30e6, .St = 60e6};
    for (const auto& plan : {EnvelopePlan::quick(), EnvelopePlan::paper()}) {
        const auto cases = intermediate_cases(plan, s, 3);
        CHECK(cases.size() + 3 == plan.points());
        for (const auto& c : cases) {
            CAPTURE(c.id);
            CHECK(c.stage == 2);
            CHECK(c.id.starts_with("s3_"));
            if (c.path == BiaxialPath::path_a) CHECK((c.target > 0.0 && c.target < s.St));
            else CHECK((c.path == BiaxialPath::path_b && c.target > 0.0 && c.target < s.Yc));
        }
    }
    CHECK(EnvelopePlan::paper().points() >= 13);
    CHECK(uniaxial_cases(2).at(2).id == "s2_C3");
    CHECK_THROWS_WITH(intermediate_cases({{1.0}, {}}, s, 1), doctest::Contains("path A fraction of St"));
    CHECK_THROWS_WITH(intermediate_cases({{}, {NAN}}, s, 1), doctest::Contains("nan"));
    CHECK_THROWS_WITH(intermediate_cases({{0.5}, {}}, {.Yc = 150e6, .Yt = 30e6, .St = -1.0}, 1),
                      doctest::Contains("Strengths.St"));
}

TEST_CASE("envelope strengths per RVE: each seed's points are placed from its own C1-C3, the criteria from the mean") {
    auto point = [](std::uint64_t seed, BiaxialPath path, double strength) {
        EnvelopePoint q;
        q.id = fmt::format("s{}_{}", seed, to_string(path));
        q.path = path, q.seed = seed, q.strength = strength, q.complete = true;
        return q;
    };
    using enum BiaxialPath;
    std::vector<EnvelopePoint> pts{point(1, tension, 10e6), point(1, shear, 8e6), point(1, compression, 100e6),
                                   point(2, tension, 14e6), point(2, shear, 12e6), point(2, compression, 200e6)};
    const auto s2 = uniaxial_strengths(pts, 0.22, 2);
    CHECK(s2.Yc == 200e6);
    CHECK(s2.St == 12e6);
    const auto all = uniaxial_strengths(pts);
    CHECK(all.Yt == doctest::Approx(12e6));
    CHECK(all.Yc == doctest::Approx(150e6));
    for (const auto& c : intermediate_cases(EnvelopePlan::paper(), s2, 2)) {
        CAPTURE(c.id);
        CHECK(c.target == doctest::Approx(c.fraction * (c.path == path_a ? 12e6 : 200e6)));
    }
    pts[4].complete = false;  // seed 2's C2 did not finish: no St of its own, not seed 1's
    CHECK_THROWS_WITH_AS(uniaxial_strengths(pts, 0.22, 2), doctest::Contains("St"), InvalidArgument);
}

TEST_CASE("envelope rates: C2 at the shear rate, path A at its own or the shear rate, every other case at the rate") {
    using experiment::BiaxialPath;
    CHECK(experiment::case_rate(BiaxialPath::shear, 3.33e-5, 1.11e-5) == 1.11e-5);
    CHECK(experiment::case_rate(BiaxialPath::path_a, 3.33e-5, 1.11e-5) == 1.11e-5);
    for (const auto p : {BiaxialPath::tension, BiaxialPath::compression, BiaxialPath::path_b, BiaxialPath::proportional})
        CHECK(experiment::case_rate(p, 3.33e-5, 1.11e-5) == 3.33e-5);
    CHECK(experiment::case_rate(BiaxialPath::path_a, 3.33e-5, 0.0) == 3.33e-5);  // none set: one rate
    // Path A's own rate, when set, wins for path A only.
    CHECK(experiment::case_rate(BiaxialPath::path_a, 3.33e-5, 1.11e-5, 3.7e-6) == 3.7e-6);
    CHECK(experiment::case_rate(BiaxialPath::shear, 3.33e-5, 1.11e-5, 3.7e-6) == 1.11e-5);
    CHECK(experiment::case_rate(BiaxialPath::path_b, 3.33e-5, 1.11e-5, 3.7e-6) == 3.33e-5);
    CHECK(experiment::case_rate(BiaxialPath::path_a, 3.33e-5, 0.0, 3.7e-6) == 3.7e-6);
}

TEST_CASE("criteria.csv: a criterion with no envelope at some sigma22 is refused, not written as NaN") {
    const auto dir = test::fresh_test_dir("criteria_csv");
    criteria::Strengths s;
    CHECK_NOTHROW(write_criteria_csv(dir / "ok.csv", criteria_table(s, 11)));
    s.Yc = 6e7, s.Yt = 5e7;  // Puck's plane search has no envelope near uniaxial tension here
    CHECK_THROWS_WITH_AS(write_criteria_csv(dir / "nan.csv", criteria_table(s, 101)),
                         doctest::Contains("Puck (action-plane search) has no envelope at sigma22"), InvalidArgument);
    CHECK_FALSE(std::filesystem::exists(dir / "nan.csv"));
}

TEST_CASE("envelope point from a summary: strength_end read, absent as final_drop (older summaries), bad refused") {
    std::vector<std::pair<std::string, std::string>> v{
        {"path", "path_b"}, {"seed", "1"}, {"target_Pa", "9.6e6"}, {"fraction", "0.1"}, {"sigma22_Pa", "-9.6e6"},
        {"tau23_Pa", "1.0e7"}, {"strength_Pa", "1.0e7"}, {"crack_angle_deg", "null"}, {"debonds", "181"},
        {"matrix_cracks", "0"}, {"fibre_breaks", "0"}, {"complete", "true"}};
    CHECK(envelope_point_from_summary("s1_B0.1", v).end == StrengthEnd::final_drop);
    v.emplace_back("strength_end", "strain_cap");
    const auto p = envelope_point_from_summary("s1_B0.1", v);
    CHECK(p.end == StrengthEnd::strain_cap);
    CHECK(p.complete);
    v.back().second = "plateau";
    CHECK_THROWS_WITH_AS(envelope_point_from_summary("s1_B0.1", v), doctest::Contains("'plateau'"), InvalidArgument);
}

TEST_CASE("envelope point from a summary: a proportional point's drive read, absent as normal (older summaries)") {
    std::vector<std::pair<std::string, std::string>> v{
        {"path", "proportional"}, {"seed", "1"}, {"target_Pa", "-0.684"}, {"fraction", "0"}, {"sigma22_Pa", "-4e7"},
        {"tau23_Pa", "2.7e7"}, {"strength_Pa", "2.7e7"}, {"crack_angle_deg", "48"}, {"debonds", "10"},
        {"matrix_cracks", "3"}, {"fibre_breaks", "0"}, {"complete", "true"}};
    CHECK(envelope_point_from_summary("s1_P", v).drive == ProportionalDrive::normal);
    v.emplace_back("drive", "shear");
    const auto p = envelope_point_from_summary("s1_P", v);
    CHECK(p.drive == ProportionalDrive::shear);
    CHECK(std::string(strength_kind(p.path, p.drive)) == "tau23_on_ray");
    io::JsonSummary js;
    p.to_summary(js);
    CHECK(js.str().find("\"drive\": \"shear\"") != std::string::npos);
    CHECK(js.str().find("\"strength_kind\": \"tau23_on_ray\"") != std::string::npos);
    for (const char* bad : {"automatic", "sideways"}) {
        v.back().second = bad;
        CHECK_THROWS_WITH_AS(envelope_point_from_summary("s1_P", v), doctest::Contains(bad), InvalidArgument);
    }
    // A run's result names the drive it used, never automatic.
    CHECK(resolved_drive(ProportionalDrive::automatic, -0.5) == ProportionalDrive::shear);
    CHECK(resolved_drive(ProportionalDrive::automatic, 0.5) == ProportionalDrive::normal);
    CHECK(resolved_drive(ProportionalDrive::shear, 0.5) == ProportionalDrive::shear);
    CHECK(resolved_drive(ProportionalDrive::normal, -0.5) == ProportionalDrive::normal);
    CHECK_THROWS_WITH_AS(parse_proportional_drive("diagonal"), doctest::Contains("'diagonal'"), InvalidArgument);
}

TEST_CASE("envelope of a lattice: Hashin through its own C1-C3, Puck through C1 and C3; a planned path-B point holds its sigma22, and proportional loading through it its ray") {
    std::vector<EnvelopePoint> pts;
    for (const auto& c : uniaxial_cases(1)) pts.push_back(run_case(c));
    for (const auto& p : pts) CHECK(p.complete);
    const auto s = uniaxial_strengths(pts);
    CHECK(s.Yt == pts[0].strength);  // C1
    CHECK(s.St == pts[1].strength);  // C2
    CHECK(s.Yc == pts[2].strength);  // C3
    CHECK(s.Yc > 2.0 * s.Yt);        // a bonded lattice is stronger in compression
    for (const auto& p : pts) {
        CAPTURE(p.id);
        const auto e = exposures(s, p);
        CHECK(e.hashin == doctest::Approx(1.0));
        // Puck's shear resistance is R_A = Yc / (2 (1 + p)), not St: it passes through C1 and C3 only.
        if (p.path != BiaxialPath::shear) CHECK(e.puck_search == doctest::Approx(1.0).epsilon(1e-3));
        MESSAGE("Puck paper (Eq 35) exposure " << e.puck_paper);
    }
    const auto rows = criteria_table(s, 41);
    CHECK(rows.front().sigma22 == -s.Yc);
    CHECK(rows.back().sigma22 == s.Yt);
    CHECK(*rows.back().hashin == doctest::Approx(0.0).epsilon(1e-6 * s.St));

    // Path B at k = 0.4 (the lattice has no contacts, so path A above 0.25 St can fling a freed
    // edge disc; at k = 0.3 this lattice stands at its strain cap or drops, by 0.1 % of Yc).
    const auto b = intermediate_cases({{}, {0.4}}, s, 1).front();
    const auto pb = run_case(b);
    CHECK(pb.complete);
    CHECK(pb.sigma22 == doctest::Approx(-0.4 * s.Yc).epsilon(0.02));
    CHECK(pb.tau23 > 0.0);
    pts.push_back(pb);

    // Stage 3 (compare_paths): proportional loading along the ray through the path-B point.
    const auto through = proportional_cases_through(pts, 1);
    REQUIRE(through.size() == 1);  // the uniaxial points have no ray of their own
    CHECK(through[0].id == "s1_PB0.4");
    CHECK(through_id(through[0].id) == "s1_B0.4");
    CHECK(through[0].target == doctest::Approx(-pb.tau23 / std::abs(pb.sigma22)));
    CHECK(proportional_cases_through(pts, 2).empty());
    const auto pp = run_case(through[0]);
    CHECK(pp.complete);
    CHECK(pp.drive == ProportionalDrive::shear);
    CHECK(pp.sigma22 < 0.0);
    CHECK(pp.tau23 / pp.sigma22 == doctest::Approx(through[0].target).epsilon(BiaxialTest{}.held_tolerance));
    auto with_ray = pts;
    with_ray.push_back(pp);
    const auto paths = path_comparisons(with_ray);
    REQUIRE(paths.size() == 1);
    CHECK(paths[0].through.id == "s1_B0.4");
    MESSAGE("path B point (" << pb.sigma22 * 1e-6 << ", " << pb.tau23 * 1e-6 << ") MPa, proportional through it ("
                             << pp.sigma22 * 1e-6 << ", " << pp.tau23 * 1e-6 << "): radius ratio " << paths[0].radius_ratio());
    CHECK(paths[0].radius_ratio() == doctest::Approx(std::hypot(pp.sigma22, pp.tau23) / std::hypot(pb.sigma22, pb.tau23)));
    const auto dir = test::fresh_test_dir("envelope_paths");
    write_paths_csv(dir / "paths.csv", paths);
    std::ifstream in(dir / "paths.csv");
    std::string header, row;
    std::getline(in, header), std::getline(in, row);
    CHECK(header.rfind("case,through,through_path,seed,ratio_target,ratio_at_peak,drive,", 0) == 0);
    CHECK(row.rfind("s1_PB0.4,s1_B0.4,path_b,1,", 0) == 0);
    CHECK(row.find(",shear,") != std::string::npos);
    const std::string with_p = envelope_plot(with_ray, rows, "lattice").svg();
    CHECK(with_p.find("DEM proportional") != std::string::npos);
    CHECK(with_p.find("proportional rays") != std::string::npos);
    CHECK(svg_of_pts_without_rays_has_no_rays(pts, rows));

    const std::string svg = envelope_plot(pts, rows, "lattice").svg();
    for (const char* name : {"Hashin", "Puck, paper Eq 35", "Puck, plane search", "DEM C1-C3", "DEM path B"})
        CHECK(svg.find(name) != std::string::npos);
    CHECK(svg.find("DEM path A") == std::string::npos);  // no such point
    CHECK(svg.find("lower bound") == std::string::npos);
    CHECK(svg.find("fill=\"white\"") == std::string::npos);
    // A path-B point that stood at its strain cap is drawn as a ring in a series of its own.
    auto bound = pb;
    bound.id = "s1_B0.4_capped", bound.end = StrengthEnd::strain_cap, bound.tau23 *= 0.9;
    pts.push_back(bound);
    const std::string with_bound = envelope_plot(pts, rows, "lattice").svg();
    CHECK(with_bound.find("DEM path B, no drop by the strain cap (lower bound)") != std::string::npos);
    CHECK(with_bound.find("fill=\"white\" stroke=\"#0072b2\"") != std::string::npos);
    pts.pop_back();
    const auto bars = damage_bars(pts, [](const EnvelopePoint& p) { return p.matrix_cracks; });
    const std::string chart = bar_chart_svg("cracks <per case>", "matrix cracks", bars);
    CHECK(chart.find("s1_B0.4") != std::string::npos);
    CHECK(chart.find("&lt;per case&gt;") != std::string::npos);
    CHECK(chart.find(fmt::format(">{}<", pb.matrix_cracks)) != std::string::npos);
}

// biaxial_envelope's settings.txt carries materials_text: the parameter files, their digests and
// sigma_0. Another sigma_0, or the same folder's matrix.json changed (a recalibration), must be
// other settings, which sweep::claim_folder refuses.
TEST_CASE("envelope folder: a rerun with other materials or another sigma0 is refused") {
    namespace fs = std::filesystem;
    const auto dir = test::fresh_test_dir("envelope_materials");
    fs::copy(specimen::default_parameters_dir(), dir / "parameters");
    const auto text = [&](double sigma0) {
        specimen::RveSpec spec;
        examples::apply_materials({.parameters = (dir / "parameters").string(), .sigma0 = sigma0}, spec);
        return examples::materials_text(spec);
    };
    const std::string first = text(1e6);
    CHECK(first.find("matrix.json") != std::string::npos);
    CHECK(first.find("sigma0 1000000") != std::string::npos);
    // A finished sweep's summary goes when the folder is claimed again: a rerun stopped half-way
    // (new cases half-written) must not keep "complete": true.
    fs::create_directories(dir / "env");
    io::write_file_atomically(dir / "env" / "summary.json", "{\"complete\": true}\n");
    {
        const auto live = sweep::claim_folder(dir / "env", first);
        CHECK_FALSE(fs::exists(dir / "env" / "summary.json"));
        CHECK_THROWS_WITH(io::require_complete_run(dir / "env"), doctest::Contains("the run is going on"));
        // One sweep per folder: a second one while the first holds it is refused with its pid.
        CHECK_THROWS_WITH((void)sweep::claim_folder(dir / "env", first), doctest::Contains("in use by another run"));
    }
    CHECK_NOTHROW((void)sweep::claim_folder(dir / "env", first));  // the same settings resume
    CHECK(text(0.0) != first);
    CHECK_THROWS_WITH((void)sweep::claim_folder(dir / "env", text(0.0)), doctest::Contains("a sweep folder of other settings"));
    std::ofstream(dir / "parameters" / "matrix.json", std::ios::app) << "\n";  // same values, other file
    const std::string recalibrated = text(1e6);
    CHECK(recalibrated != first);
    CHECK_THROWS_WITH((void)sweep::claim_folder(dir / "env", recalibrated), doctest::Contains("other settings"));
}
