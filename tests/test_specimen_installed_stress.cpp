// sigma_0 installed before bonding (specimen/installed_stress.hpp) and the RVE's materials from
// calibration outputs (specimen/rve_materials.hpp).
#include "test_messages.hpp"
#include "test_support.hpp"

#include "crackle/io/run_folder.hpp"
#include "crackle/protocol/calibration_report.hpp"
#include "crackle/specimen/bonding.hpp"
#include "crackle/specimen/rve.hpp"
#include "crackle/specimen/rve_materials.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

using namespace crackle;
using crackle::test::contains;
using crackle::test::message_of;
using namespace crackle::specimen;

namespace {
Packing small_packing() {
    PackingSpec spec;
    spec.width = 12e-6;
    spec.contact_modulus = 3.12e9;
    return pack_radius_expansion(spec);
}

// A finished run folder holding matrix.json and fibre.json as write_parameters writes them.
std::filesystem::path parameters_dir(const char* name, bool matrix_strength = true, bool complete = true,
                                     double matrix_gap = 0.01, double fibre_gap = 0.01) {
    const auto dir = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    protocol::CalibrationResult m;
    m.material = BondedMaterial::tied(2.5e9, 2.45, 87.7e6, 0.5, 1200.0);
    m.strength_calibrated = matrix_strength;
    m.E = 3.12e9, m.nu = 0.259, m.G = 1.2e9, m.strength = 118e6;
    m.bond_gap_ratio = matrix_gap;
    protocol::write_parameters(m, dir / "matrix.json");
    protocol::CalibrationResult f;
    f.material = BondedMaterial::tied(65e9, 1.9, NAN, 0.5, 2560.0);
    f.E = 71.96e9, f.nu = 0.166;
    f.bond_gap_ratio = fibre_gap;
    protocol::write_parameters(f, dir / "fibre.json");
    if (complete) io::write_file_atomically(dir / "summary.json", "{\"complete\": true}\n");
    return dir;
}
}  // namespace

// Two discs of radius r at distance d: overlap / (2r) = (2r - d) / 2r.
TEST_CASE("installed stress: the mean relative overlap of two discs by hand") {
    Packing p;
    p.width = p.height = 10e-6;
    p.position = {{4e-6, 5e-6}, {4.99e-6, 5e-6}};
    p.radius = {0.5e-6, 0.5e-6};
    p.phase = {0, 0};
    CHECK(mean_relative_overlap(p) == doctest::Approx(0.01e-6 / 1e-6).epsilon(1e-9));
    p.position[1].x() = 6e-6;  // apart
    CHECK(mean_relative_overlap(p) == 0.0);
}

TEST_CASE("installed stress: the packing's wall stress is brought to sigma_0 before bonding") {
    const Packing p = small_packing();
    BondingSpec s;
    s.installed.target = 1e6;
    StressInstallReport r;
    const BondedMaterial mat = BondedMaterial::tied(3.12e9, 5.0, INFINITY, 0.5, 1200.0);
    const Packing q = installed_packing(p, mat, s, &r);
    MESSAGE("12 um: wall stress " << r.before * 1e-6 << " -> " << r.after * 1e-6 << " MPa in " << r.iterations
                                  << " scalings, radius factor " << r.radius_factor << ", " << r.steps << " steps");
    CHECK(r.before > 5e6);  // radius expansion leaves tens of MPa on a small box
    CHECK(std::abs(r.after / 1e6 - 1.0) <= s.installed.tolerance);
    CHECK(r.radius_factor < 1.0);
    // The radii shrink by about the packing's strain, wall stress / contact modulus (29 MPa /
    // 3.12 GPa ~ 1 %), less what the rearrangement takes up.
    CHECK(r.radius_factor > 1.0 - 2.0 * r.before / 3.12e9);
    CHECK(q.size() == p.size());
    CHECK(q.radius[0] == doctest::Approx(p.radius[0] * r.radius_factor).epsilon(1e-12));
    // A higher target is met too (radii grow), and 0 leaves the packing as it is.
    s.installed.target = 3e6;
    installed_packing(p, mat, s, &r);
    CHECK(std::abs(r.after / 3e6 - 1.0) <= s.installed.tolerance);
    s.installed.target = 0.0;
    installed_packing(p, mat, s, &r);
    CHECK(r.iterations == 0);
    CHECK(r.radius_factor == 1.0);
}

TEST_CASE("installed stress: bad settings are named") {
    BondingSpec s;
    s.installed.target = NAN;
    CHECK(contains(message_of([&] { installed_packing(small_packing(), {}, s); }), "sigma_0"));
    s.installed.target = 1e6;
    s.installed.max_iterations = 0;
    CHECK(contains(message_of([&] { installed_packing(small_packing(), {}, s); }), "max_iterations"));
    s.installed.max_iterations = 1;
    s.installed.tolerance = 1e-4;  // one scaling cannot land within 0.01 %
    CHECK(contains(message_of([&] { installed_packing(small_packing(), {}, s); }), "max_iterations = 1"));
}

TEST_CASE("rve materials: every micro-parameter from the files, the interface from the fibre and Eq 25") {
    const auto dir = parameters_dir("crackle_test_rve_materials");
    const RveMaterials m = rve_materials_from(dir);
    CHECK(m.matrix.contact_modulus == 2.5e9);
    CHECK(m.matrix.tensile_strength == 87.7e6);
    CHECK(m.matrix.density == 1200.0);
    CHECK(m.fibre.contact_modulus == 65e9);
    CHECK(m.fibre.contact_stiffness_ratio == 1.9);
    CHECK(m.fibre.tensile_strength == fibre_material().tensile_strength);  // not calibrated: the stated default
    CHECK(m.interface.effective_modulus == 65e9);
    CHECK(m.interface.stiffness_ratio == 1.9);
    // c = Y (1 - sin 23) / (2 cos 23) of the file's verified strength, 118 MPa: 39.04 MPa.
    const double phi = 23.0 * std::numbers::pi / 180.0;
    CHECK(m.interface.tensile_strength == doctest::Approx(118e6 * (1 - std::sin(phi)) / (2 * std::cos(phi))).epsilon(1e-12));
    CHECK(m.interface.shear_strength == m.interface.tensile_strength);
    CHECK(contains(m.matrix_file, "matrix.json"));
    CHECK(contains(m.fibre_file, "fibre.json"));
}

TEST_CASE("rve materials: an unfinished run or an uncalibrated matrix strength is refused") {
    CHECK(contains(message_of([] { rve_materials_from(parameters_dir("crackle_test_rve_mat_incomplete", true, false)); }),
                        "not a finished run"));
    CHECK(contains(message_of([] { rve_materials_from(parameters_dir("crackle_test_rve_mat_nostrength", false)); }),
                        "bond_tensile_strength_Pa"));
    CHECK(contains(message_of([] { rve_materials_from("/nonexistent/crackle"); }), "/nonexistent/crackle"));
}

TEST_CASE("rve materials: the bonding rule of the files reaches the RVE; two rules, or another one, are refused") {
    const RveMaterials m = rve_materials_from(parameters_dir("crackle_test_rve_mat_gap", true, true, 0.05, 0.05));
    CHECK(m.bond_gap_ratio == 0.05);
    RveSpec spec;
    CHECK(spec.bonding.gap_ratio == 0.01);
    with_materials(spec, m);
    CHECK(spec.bonding.gap_ratio == 0.05);
    CHECK(spec.materials.matrix_file == m.matrix_file);

    // Materials of one rule with a bonding of another: refused before any work, naming both.
    FibreLayout layout;
    layout.box = 10e-6;
    layout.periodic = false;
    Packing empty;
    empty.width = empty.height = 10e-6;
    const auto other = message_of([&] { assemble_rve(layout, empty, m, BondingSpec{}); });
    CHECK(contains(other, "gap_ratio 0.01"));
    CHECK(contains(other, "0.05"));
    CHECK(contains(other, "matrix.json"));

    // The phases calibrated on different networks: one RVE cannot hold both.
    const auto mixed = message_of([] { rve_materials_from(parameters_dir("crackle_test_rve_mat_gaps", true, true, 0.05, 0.01)); });
    CHECK(contains(mixed, "/bond_gap_ratio"));
    CHECK(contains(mixed, "0.05"));
    CHECK(contains(mixed, "fibre.json"));

    // A file from before the key was bonded at 0.01, as every result on record before 0.05 r became the default.
    const auto dir = parameters_dir("crackle_test_rve_mat_legacy");
    for (const char* f : {"matrix.json", "fibre.json"}) {
        nlohmann::json j = nlohmann::json::parse(io::read_text_file(dir / f));
        j.erase("bond_gap_ratio");
        io::write_file_atomically(dir / f, j.dump());
    }
    CHECK(rve_materials_from(dir).bond_gap_ratio == legacy_bond_gap_ratio);
}

#ifdef CRACKLE_DATA_DIR
TEST_CASE("rve materials: the shipped calibration reads") {
    const auto& m = shipped_rve_materials();
    CHECK(std::isfinite(m.matrix.tensile_strength));
    CHECK(m.interface.effective_modulus == m.fibre.bond_modulus);
}
#endif
