// The RVE loadings on the load-test pipeline (protocol/loading/*.hpp) on a bonded hexagonal
// lattice: edge tension gives the closed-form E, edge shear a G checked against the closed
// form, a servo platen holds its target while the specimen is sheared (path B), a held
// boundary force stays constant while the normal load rises (path A); the run loop refuses
// absurd step estimates and foreign walls, and keeps header and rows in step.
#include "test_support.hpp"

#include "crackle/protocol/load_test.hpp"
#include "crackle/protocol/loading/edges.hpp"
#include "crackle/protocol/loading/servo_platens.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace crackle;
using namespace crackle::protocol;
using crackle::test::rel_diff;

namespace {

using LatticeModel = test::BondModel<damping::Local>;
constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4.0e9, ks = 0.8e9, speed = 5e-3;

void build(LatticeModel& m, int nx, int ny) {
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    m = test::bonded_hex_lattice(nx, ny, radius, rho, b);
}

// Modulus: slope of stress against strain over the records of stage k, strain in [0.1, 0.5] x max.
double modulus(const LoadTestResult& r, std::size_t k, const Monitor& m) {
    const auto& s = r.stages[k];
    const auto sel = select_window(r.records, s.first_record, s.peak_record, m.strain_column, m.stress_column,
                                   "kinetic_over_strain", {0.1, 0.5, ElasticWindowBasis::max_strain},
                                   StopReason::target_strain, 1e-2);
    CHECK(sel.quasi_static);
    return fit_columns(r.records, sel.rows, m.strain_column, m.stress_column).slope;
}

}  // namespace

// 16 discs wide, 24 rows: the edge length (disc extent) is 0.6 % above the rows' load-carrying
// height ny sqrt(3) r; free zigzag top and bottom edges add an O(1/ny) disturbance. Tolerance 3 %.
TEST_CASE("loading: edge tension of a hex lattice gives the closed-form E") {
    LatticeModel m;
    build(m, 16, 24);
    Edges<LatticeModel> edges(m);
    CHECK(edges.left().size() == 24);  // one disc per row on each side
    CHECK(edges.right().size() == 24);
    Stage<LatticeModel> st{"tension", edges.normal_monitor(), {.target_strain = 1e-3}};
    st.begin = [&](LatticeModel&) { edges.drive_normal(speed); };
    m.use_critical_fraction(0.5);
    const auto r = run_load_test(m, {.label = "tension"}, {&edges}, {st});
    const double E = modulus(r, 0, edges.normal_monitor());
    const auto ref = specimen::hex_lattice_elasticity(kn, ks);
    MESSAGE("E " << E << " closed form " << ref.youngs_modulus << " (" << r.steps << " steps)");
    CHECK(r.complete);
    CHECK(r.stages[0].stop == StopReason::target_strain);
    CHECK(rel_diff(E, ref.youngs_modulus) < 0.015);  // measured +0.4 %
    CHECK(r.records.at(r.records.size() - 1, "edge_normal_stress_Pa") > 0.0);  // tension positive
    CHECK(r.warnings.empty());
}

// The top and bottom of the specimen are free, so the shear stress falls to zero there over
// about a width W: the edge shear modulus reads low by O(W / H) and approaches the closed form
// as the specimen gets taller (H / W = 2.9 and 5.8 here; measured -5.9 % and +0.4 %).
double edge_shear_modulus(int nx, int ny) {
    LatticeModel m;
    build(m, nx, ny);
    Edges<LatticeModel> edges(m);
    Stage<LatticeModel> st{"shear", edges.shear_monitor(), {.target_strain = 1e-3}};
    st.begin = [&](LatticeModel&) {
        edges.drive_shear(speed);
        edges.drive_normal(0.0);  // the paper's edges are fixed: no normal motion
    };
    m.use_critical_fraction(0.5);
    const auto r = run_load_test(m, {.label = "edge_shear"}, {&edges}, {st});
    CHECK(r.complete);
    return modulus(r, 0, edges.shear_monitor());
}

TEST_CASE("loading: edge shear of a hex lattice approaches the closed-form G as it gets taller") {
    const double ref = specimen::hex_lattice_elasticity(kn, ks).shear_modulus;
    const double g40 = edge_shear_modulus(12, 40), g80 = edge_shear_modulus(12, 80);
    MESSAGE("G " << g40 << " (12 x 40), " << g80 << " (12 x 80), closed form " << ref);
    CHECK(g40 < ref);
    CHECK(rel_diff(g40, ref) < 0.08);
    CHECK(rel_diff(g80, ref) < 0.015);
    CHECK(rel_diff(g80, ref) < 0.5 * rel_diff(g40, ref));
}

TEST_CASE("loading: path B, a servo platen holds its target while the edges shear") {
    LatticeModel m;
    build(m, 14, 20);
    const double target = 2e6;  // Pa, a strain of about 4e-4
    ServoPlatens<LatticeModel> servo(m, {.axis = 1, .label = "servo"}, {.target_stress = target, .max_speed = 0.01});
    Edges<LatticeModel> edges(m);
    Stage<LatticeModel> load{"servo", servo.monitor(), {.target_stress = target, .max_steps = 200000, .record_every = 20}};
    Stage<LatticeModel> shear{"shear", edges.shear_monitor(), {.target_strain = 1e-3}};
    shear.begin = [&](LatticeModel&) {
        edges.drive_shear(speed);
        edges.drive_normal(0.0);
    };
    m.use_critical_fraction(0.5);
    const auto r = run_load_test(m, {.label = "path_b"}, {&servo, &edges}, {load, shear});
    REQUIRE(r.complete);
    CHECK(r.stages[0].stop == StopReason::target_stress);
    const auto& s = r.stages[1];
    double lo = 1e300, hi = -1e300;
    const std::size_t from = s.first_record + (s.last_record - s.first_record) / 5;  // after the first fifth
    for (std::size_t i = from; i <= s.last_record; ++i) {
        lo = std::min(lo, r.records.at(i, "stress_Pa"));
        hi = std::max(hi, r.records.at(i, "stress_Pa"));
    }
    MESSAGE("servo stress in [" << lo << ", " << hi << "] for target " << target << "; shear stress at the end "
                                << r.records.at(s.last_record, "edge_shear_stress_Pa"));
    CHECK(lo > 0.97 * target);
    CHECK(hi < 1.03 * target);
    CHECK(r.records.at(s.last_record, "edge_shear_stress_Pa") > 1e6);  // the specimen was sheared meanwhile
    CHECK(r.records.at(s.last_record, "stage") == 1.0);
}

TEST_CASE("loading: path A, a held boundary force stays constant while the normal load rises") {
    LatticeModel m;
    build(m, 14, 20);
    Edges<LatticeModel> edges(m);
    const double tau = 2e6;
    Stage<LatticeModel> shear{"shear", edges.shear_monitor(), {.target_stress = tau, .max_steps = 100000, .record_every = 20}};
    shear.begin = [&](LatticeModel&) {
        edges.drive_shear(speed);
        edges.drive_normal(0.0);
    };
    Stage<LatticeModel> tension{"tension", edges.normal_monitor(), {.target_strain = 5e-4}};
    tension.begin = [&](LatticeModel&) {
        edges.hold_shear();
        edges.drive_normal(speed);
    };
    m.use_critical_fraction(0.5);
    const auto r = run_load_test(m, {.label = "path_a"}, {&edges}, {shear, tension});
    REQUIRE(r.complete);
    CHECK(edges.control(Edges<LatticeModel>::shear_axis) == EdgeControl::force);
    CHECK((m.particles().fixity[edges.right().front()] & fix_y) == 0);  // the held direction moves freely
    const auto& s = r.stages[1];
    const double held = r.records.at(s.first_record + 1, "edge_shear_stress_Pa");
    CHECK(held >= tau);
    CHECK(held < 1.1 * tau);
    double worst = 0.0;
    const std::size_t from = s.first_record + (s.last_record - s.first_record) / 5;
    for (std::size_t i = from; i <= s.last_record; ++i) {
        CHECK(r.records.at(i, "edge_shear_stress_Pa") == doctest::Approx(held).epsilon(1e-12));
        worst = std::max(worst, std::abs(r.records.at(i, "edge_shear_reaction_Pa") / held - 1.0));
    }
    const double sigma = r.records.at(s.last_record, "edge_normal_stress_Pa");
    MESSAGE("held tau " << held << ", reaction within " << worst << ", normal stress rose to " << sigma);
    CHECK(sigma > held);   // the normal load rose past the held shear
    CHECK(worst < 0.03);   // and the pairs carry the held force throughout
    CHECK(edges.dropped_holds() == 0);
}

// A held edge particle whose bonds all break would keep its force and fly off with it.
TEST_CASE("loading: a held force is dropped from an edge particle that touches nothing") {
    LatticeModel m;
    build(m, 14, 20);
    Edges<LatticeModel> edges(m);
    Stage<LatticeModel> shear{"shear", edges.shear_monitor(), {.target_stress = 2e6, .max_steps = 100000, .record_every = 20}};
    shear.begin = [&](LatticeModel&) {
        edges.drive_shear(speed);
        edges.drive_normal(0.0);
    };
    m.use_critical_fraction(0.5);
    REQUIRE(run_load_test(m, {.label = "shear"}, {&edges}, {shear}).complete);
    edges.hold_shear();
    const std::uint32_t lone = edges.right()[edges.right().size() / 2];
    auto& p = m.particles();
    REQUIRE(p.external_force[lone].y() != 0.0);
    auto& bonds = m.pair_set<law::ParallelBond>();
    for (std::size_t k = 0; k < bonds.size(); ++k)
        if (bonds.first[k] == lone || bonds.second[k] == lone) bonds.mark_removed(k);
    const Vec<2> x0 = p.position[lone];
    for (int s = 0; s < 400; ++s) {
        edges.before_step(m);
        m.step();
    }
    CHECK(edges.dropped_holds() == 1);
    CHECK(p.external_force[lone].y() == 0.0);
    CHECK(p.external_force[edges.right().front()].y() != 0.0);  // the others still hold theirs
    CHECK((p.position[lone] - x0).norm() < 0.05 * radius);  // it coasts; with its force kept it flies 1.6 r
}

TEST_CASE("load test: absurd estimates, foreign walls and bad rules are refused") {
    LatticeModel m;
    build(m, 8, 8);
    Edges<LatticeModel> edges(m);
    Stage<LatticeModel> slow{"slow", edges.normal_monitor(), {.target_strain = 1e-2}};
    slow.begin = [&](LatticeModel&) { edges.drive_normal(1e-12); };  // m/s: ~1e13 steps
    m.use_critical_fraction(0.5);
    CHECK_THROWS_WITH_AS(run_load_test(m, {}, {&edges}, {slow}), doctest::Contains("step_limit"), InvalidArgument);
    Stage<LatticeModel> unpaced{"unpaced", edges.shear_monitor(), {.target_stress = 1e6}};
    CHECK_THROWS_WITH_AS(run_load_test(m, {}, {&edges}, {unpaced}), doctest::Contains("record_every"), InvalidArgument);
    Stage<LatticeModel> nan{"nan", edges.shear_monitor(), {.target_strain = std::nan("")}};
    CHECK_THROWS_WITH_AS(run_load_test(m, {}, {&edges}, {nan}), doctest::Contains("NaN"), InvalidArgument);
    m.add_wall(make_wall<2>("packing_bottom", Vec<2>(0.0, -1e-6), Vec<2>(0.0, 1.0), kn));
    CHECK_THROWS_WITH_AS(Platens<LatticeModel>(m, {}), doctest::Contains("packing_bottom"), InvalidArgument);
    Platens<LatticeModel> p(m, {.remove_existing_walls = true});
    CHECK(m.walls().size() == 2);
    CHECK(m.walls()[0].name == "platens_lower");
}

TEST_CASE("load test: the peak is watched at every step, between records too") {
    LatticeModel m;
    build(m, 4, 4);
    m.use_critical_fraction(0.5);
    // A monitor whose stress rises slowly and spikes at step 137 only: records every 50 steps
    // never see the spike, the per-step watch does, with its step and strain.
    Monitor spiky;
    spiky.stress = [&m] { return m.step_count() == 137 ? 5.0 : 1e-3 * static_cast<double>(m.step_count()); };
    spiky.strain = [&m] { return 1e-6 * static_cast<double>(m.step_count()); };
    spiky.strain_column = "strain", spiky.stress_column = "stress";
    Stage<LatticeModel> st{"spiky", spiky, {.max_steps = 300, .record_every = 50}};
    const auto r = run_load_test(m, {}, {}, {st});
    const auto& sr = r.stages.back();
    CHECK(sr.step_peak_stress == 5.0);
    CHECK(sr.step_peak_step == 137);
    CHECK(sr.step_peak_strain == doctest::Approx(137e-6));
    CHECK(sr.peak_stress == doctest::Approx(0.3));  // the largest record: step 300
    CHECK(r.records.at(sr.peak_record, "step") == 300.0);
}

TEST_CASE("record table: the header is named once and rows must follow it") {
    RecordTable t;
    auto a = t.new_row();
    a.add("x", 1.0);
    a.add("y", 2.0);
    t.append(std::move(a));
    auto b = t.new_row();
    b.add("x", 3.0);
    CHECK_THROWS_AS(b.add("z", 4.0), std::logic_error);
    auto c = t.new_row();
    c.add("x", 5.0);
    CHECK_THROWS_AS(t.append(std::move(c)), std::logic_error);  // a column short
    CHECK(t.column("y") == std::vector<double>{2.0});
    CHECK_THROWS_AS(t.index("nope"), InvalidArgument);
}
