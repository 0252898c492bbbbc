// The interface's strength per length of perimeter (specimen/interface_perimeter.hpp) on hand-made
// fibres: a ring of pairs around one fibre must own exactly its perimeter, whatever the number
// of pairs; an uneven ring splits it by angle; a gap (a fibre cut by the box) is capped; pairs
// between two fibres keep the pair-width rule.
#include "crackle/specimen/interface_parameters.hpp"
#include "crackle/specimen/interface_perimeter.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

using namespace crackle;
using namespace crackle::specimen;
using doctest::Approx;

namespace {

constexpr double fibre_r = 3e-6, disc_r = 0.2e-6, sigma_c = 40e6, tau_c = 30e6;

law::InterfaceMaterial material() {
    law::InterfaceMaterial m;
    m.effective_modulus = 70e9;
    m.stiffness_ratio = 2.0;
    m.tensile_strength = sigma_c;
    m.shear_strength = tau_c;
    m.softening_ratio = 5.0;
    return m;
}

struct Ring {
    RveModel model;
    FibreLayout layout;
    std::vector<int> fibre_of;
};

// One fibre at the origin; a fibre disc just inside and a matrix disc just outside at each angle,
// bonded by the interface.
Ring ring(const std::vector<double>& angles) {
    RveMaterials mat;
    mat.interface = material();
    Ring r{make_rve_model(mat), {}, {}};
    r.layout.box = 20e-6;
    r.layout.periodic = false;
    r.layout.fibres.push_back({Vec<2>{0.0, 0.0}, fibre_r});
    for (double a : angles) {
        const Vec<2> u{std::cos(a), std::sin(a)};
        const auto i = r.model.add_particle({.position = (fibre_r - disc_r) * u, .radius = disc_r, .density = 2500.0,
                                             .phase = fibre_phase});
        const auto j = r.model.add_particle({.position = (fibre_r + disc_r) * u, .radius = disc_r, .density = 1200.0,
                                             .phase = matrix_phase});
        r.fibre_of.push_back(0), r.fibre_of.push_back(-1);
        r.model.bond<law::SofteningInterface>(i, j);
    }
    return r;
}

std::vector<double> even(int n, double from = 0.0) {
    std::vector<double> a;
    for (int k = 0; k < n; ++k) a.push_back(from + 2.0 * std::numbers::pi * k / n);
    return a;
}

}  // namespace

TEST_CASE("an even ring owns the fibre's perimeter: strength per length c, whatever the number of pairs") {
    for (int n : {6, 12, 40}) {
        Ring r = ring(even(n, 0.3));
        const auto old_force = r.model.pair_set<law::SofteningInterface>().params[0].tensile_force;
        CHECK(old_force == Approx(sigma_c * 2.0 * disc_r));  // the pair-width rule before
        const auto rep = apportion_interface_perimeter(r.model, r.layout, r.fibre_of);
        CHECK(rep.pairs == static_cast<std::size_t>(n));
        CHECK(rep.fibres == 1);
        CHECK(rep.owned == Approx(2.0 * std::numbers::pi * fibre_r).epsilon(1e-12));
        CHECK(rep.perimeter == Approx(2.0 * std::numbers::pi * fibre_r));
        const auto& set = r.model.pair_set<law::SofteningInterface>();
        double tension = 0.0, shear = 0.0;
        for (std::size_t k = 0; k < set.size(); ++k) {
            const auto& q = set.params[k];
            tension += q.tensile_force, shear += q.shear_force;
            CHECK(q.area == Approx(2.0 * std::numbers::pi * fibre_r / n));
            // U still follows the material's rule: softening_ratio x the larger peak displacement.
            CHECK(q.plastic_limit == Approx(5.0 * std::max(q.tensile_force / q.kn, q.shear_force / q.ks)));
        }
        CHECK(tension == Approx(sigma_c * 2.0 * std::numbers::pi * fibre_r).epsilon(1e-12));
        CHECK(shear == Approx(tau_c * 2.0 * std::numbers::pi * fibre_r).epsilon(1e-12));
        CHECK(rep.mean_share_over_width == Approx(2.0 * std::numbers::pi * fibre_r / n / (2.0 * disc_r)));
    }
}

TEST_CASE("stiffness is left as it was: only strengths and the plastic limit change") {
    Ring r = ring(even(10));
    const auto before = r.model.pair_set<law::SofteningInterface>().params[3];
    apportion_interface_perimeter(r.model, r.layout, r.fibre_of);
    const auto after = r.model.pair_set<law::SofteningInterface>().params[3];
    CHECK(after.kn == before.kn);
    CHECK(after.ks == before.ks);
    CHECK(after.rest_distance == before.rest_distance);
    CHECK(after.tensile_force != before.tensile_force);
}

TEST_CASE("an uneven ring splits the perimeter by angle: half the arc to each neighbour") {
    // Four pairs at 0, 60, 180 and 270 degrees: gaps 60, 120, 90, 90 degrees (median 90).
    const double d = std::numbers::pi / 180.0;
    Ring r = ring({0.0, 60 * d, 180 * d, 270 * d});
    apportion_interface_perimeter(r.model, r.layout, r.fibre_of);
    const auto& set = r.model.pair_set<law::SofteningInterface>();
    const double expected_deg[] = {0.5 * (90 + 60), 0.5 * (60 + 120), 0.5 * (120 + 90), 0.5 * (90 + 90)};
    for (int k = 0; k < 4; ++k) CHECK(set.params[k].area == Approx(fibre_r * expected_deg[k] * d));
}

TEST_CASE("a stretch of perimeter with no pairs (a fibre cut by the box) is capped, not collected") {
    // Nine pairs 10 degrees apart on one side; the other 280 degrees hold none.
    std::vector<double> a;
    const double d = std::numbers::pi / 180.0;
    for (int k = 0; k < 9; ++k) a.push_back(k * 10 * d);
    Ring r = ring(a);
    const auto rep = apportion_interface_perimeter(r.model, r.layout, r.fibre_of, 2.0);
    const auto& set = r.model.pair_set<law::SofteningInterface>();
    // Median gap 10 degrees: half arcs capped at 10 degrees. The end pairs own 5 + 10 degrees.
    CHECK(set.params[0].area == Approx(fibre_r * 15 * d));
    CHECK(set.params[8].area == Approx(fibre_r * 15 * d));
    CHECK(set.params[4].area == Approx(fibre_r * 10 * d));
    CHECK(rep.owned == Approx(fibre_r * 100 * d));
    CHECK(rep.owned < 0.3 * rep.perimeter);
}

TEST_CASE("pairs between two fibres keep the pair-width rule; bad input is named") {
    RveMaterials mat;
    mat.interface = material();
    RveModel m = make_rve_model(mat);
    FibreLayout layout;
    layout.box = 20e-6;
    layout.fibres = {{Vec<2>{0.0, 0.0}, fibre_r}, {Vec<2>{2 * fibre_r + 2 * disc_r, 0.0}, fibre_r}};
    const auto i = m.add_particle({.position = {fibre_r - disc_r, 0.0}, .radius = disc_r, .density = 2500.0, .phase = fibre_phase});
    const auto j = m.add_particle({.position = {fibre_r + disc_r, 0.0}, .radius = disc_r, .density = 2500.0, .phase = fibre_phase});
    m.bond<law::SofteningInterface>(i, j);
    const auto before = m.pair_set<law::SofteningInterface>().params[0];
    const auto rep = apportion_interface_perimeter(m, layout, std::vector<int>{0, 1});
    CHECK(rep.pairs == 0);
    CHECK(m.pair_set<law::SofteningInterface>().params[0].tensile_force == before.tensile_force);
    CHECK_THROWS_WITH_AS(apportion_interface_perimeter(m, layout, std::vector<int>{0}),
                         doctest::Contains("fibre_of has 1 entries for 2 particles"), InvalidArgument);
    CHECK_THROWS_WITH_AS(apportion_interface_perimeter(m, layout, std::vector<int>{0, 1}, 0.0),
                         doctest::Contains("half_arc_cap"), InvalidArgument);
}

// ---- the reading as data: DIR/interface.json ------------------------------------------------

TEST_CASE("interface.json: each key read, unknown or ill-typed keys refused by path") {
    const auto r = parse_interface_json(R"({"reading": "ductile", "softening_ratio": 1000, "strength_basis": "fibre_perimeter"})",
                                        "i.json");
    CHECK(r.name == "ductile");
    CHECK(r.softening_ratio == 1000.0);
    CHECK(r.strength_basis == InterfaceStrengthBasis::fibre_perimeter);
    CHECK_FALSE(r.never_fails);
    const auto m = r.applied_to(material());
    CHECK(m.softening_ratio == 1000.0);
    CHECK(m.plastic_displacement_limit == 0.0);
    const auto plastic = parse_interface_json(R"({"never_fails": true})", "p.json").applied_to(material());
    CHECK(std::isinf(plastic.plastic_displacement_limit));
    CHECK(parse_interface_json("{}", "e.json").applied_to(material()).softening_ratio == 5.0);  // the material's own
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"softening_ratoi": 3})", "x.json"),
                         doctest::Contains("x.json: /softening_ratoi: unknown key"), ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"softening_ratio": -1})", "x.json"),
                         doctest::Contains("x.json: /softening_ratio: must be in (0"), ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"softening_ratio": "big"})", "x.json"),
                         doctest::Contains("/softening_ratio: must be a number"), ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"never_fails": 1})", "x.json"),
                         doctest::Contains("/never_fails: must be true or false"), ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"strength_basis": "area"})", "x.json"),
                         doctest::Contains("/strength_basis: must be \"pair_width\" or \"fibre_perimeter\""),
                         ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json(R"({"never_fails": true, "softening_ratio": 10})", "x.json"),
                         doctest::Contains("/never_fails: true together with softening_ratio"), ParametersFileError);
    CHECK_THROWS_WITH_AS(parse_interface_json("[1]", "x.json"), doctest::Contains("must be a JSON object"),
                         ParametersFileError);
}

TEST_CASE("a parameter folder with interface.json builds its RVEs with that reading") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / "crackle_test_interface_reading";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const char* f : {"matrix.json", "fibre.json", "matrix.summary.json", "fibre.summary.json", "summary.json"})
        fs::copy_file(default_parameters_dir() / f, dir / f);
    const auto plain = rve_materials_from(dir);
    CHECK(plain.interface_reading.file.empty());
    CHECK(plain.interface.softening_ratio == 2.0);
    {
        std::ofstream(dir / "interface.json") << R"({"reading": "test", "softening_ratio": 50, "strength_basis": "fibre_perimeter"})";
    }
    const auto read = rve_materials_from(dir);
    CHECK(read.interface_reading.name == "test");
    CHECK(read.interface.softening_ratio == 50.0);
    CHECK(read.interface.tensile_strength == plain.interface.tensile_strength);

    RveSpec spec;
    spec.box = 15e-6;
    with_materials(spec, read);
    const Rve rve = make_rve(spec);
    CHECK(rve.interface_shares.pairs > 50);
    CHECK(rve.interface_shares.owned > 0.85 * rve.interface_shares.perimeter);
    CHECK(rve.interface_shares.owned <= rve.interface_shares.perimeter * (1 + 1e-12));
    // The same RVE by the default reading: the pair-width rule.
    with_materials(spec, plain);
    const Rve rve0 = make_rve(spec);
    CHECK(rve0.interface_shares.pairs == 0);
    const auto& a = rve.model.pair_set<law::SofteningInterface>();
    const auto& b = rve0.model.pair_set<law::SofteningInterface>();
    REQUIRE(a.size() == b.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k) differ += a.params[k].tensile_force != b.params[k].tensile_force;
    CHECK(differ == rve.interface_shares.pairs);
    fs::remove_all(dir);
}

TEST_CASE("a named reading keeps its calibration in another folder (materials_from), never in another reading") {
    namespace fs = std::filesystem;
    const fs::path root = fs::temp_directory_path() / "crackle_test_materials_from";
    fs::remove_all(root);
    fs::create_directories(root / "reading");
    for (const char* f : {"matrix.json", "fibre.json", "matrix.summary.json", "fibre.summary.json", "summary.json"})
        fs::copy_file(default_parameters_dir() / f, root / f);
    { std::ofstream(root / "reading" / "summary.json") << R"({"complete": true})"; }
    { std::ofstream(root / "reading" / "interface.json") << R"({"never_fails": true, "materials_from": ".."})"; }
    const auto m = rve_materials_from(root / "reading");
    const auto base = rve_materials_from(root);
    CHECK(m.matrix.tensile_strength == base.matrix.tensile_strength);
    CHECK(m.matrix_file == base.matrix_file);
    CHECK(std::isinf(m.interface.plastic_displacement_limit));
    CHECK(m.interface.tensile_strength == base.interface.tensile_strength);
    // The shipped reading: the default calibration with a plastic interface.
    const auto shipped = rve_materials_from(default_parameters_dir() / "plastic_interface");
    CHECK(std::isinf(shipped.interface.plastic_displacement_limit));
    CHECK(shipped.matrix_file == shipped_rve_materials().matrix_file);
    // A chain of readings is refused by name; so is a folder that is not there.
    { std::ofstream(root / "interface.json") << R"({"softening_ratio": 3})"; }
    CHECK_THROWS_WITH_AS(rve_materials_from(root / "reading"), doctest::Contains("/materials_from: '"),
                         ParametersFileError);
    { std::ofstream(root / "reading" / "interface.json") << R"({"materials_from": "nowhere"})"; }
    CHECK_THROWS_WITH_AS(rve_materials_from(root / "reading"), doctest::Contains("nowhere"), std::exception);
    { std::ofstream(root / "reading" / "interface.json") << R"({"materials_from": 3})"; }
    CHECK_THROWS_WITH_AS(rve_materials_from(root / "reading"), doctest::Contains("/materials_from: must be a folder path"),
                         ParametersFileError);
    fs::remove_all(root);
}
