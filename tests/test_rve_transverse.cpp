// Transverse compression and shear of small RVEs to failure (experiment/transverse_test.hpp):
// pinned strength and modulus of a seeded RVE, a linear curve when nothing can break, the
// matrix shear modulus from a fibre-free RVE, damage counts that never decrease, bad input.
// RVEs are tests/rve_fixture.hpp's: 15 um at V_f 0.4, shipped materials, sigma_0 1 MPa.
#include "rve_fixture.hpp"
#include "test_out.hpp"
#include "crackle/experiment/transverse_test.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

using namespace crackle;
using namespace crackle::specimen;
using Test = experiment::TransverseTest<RveModel>;

namespace {

RveSpec small(std::uint64_t seed = 1) { return test::small_loaded_rve_spec(seed); }

// A fast, not converged rate: these tests pin behaviour, not the quasi-static strength.
Test fast(experiment::TransverseKind kind) {
    Test t;
    t.kind = kind;
    t.strain_per_transit = 2e-4;
    t.dt_factor = 2.0;
    return t;
}

const experiment::TransverseResult& compression1() {
    static const auto r = [] {
        auto rve = make_rve(small(1));
        return experiment::run_transverse_test(rve.model, fast(experiment::TransverseKind::compression));
    }();
    return r;
}

}  // namespace

TEST_CASE("rve compression: a seeded RVE fails with the strength and modulus it had when pinned") {
    const auto& r = compression1();
    REQUIRE(r.complete);
    CHECK(r.removed_walls == 4);
    // Pinned from this run (2e-4 per transit, dt 2 x critical) on the calibrated materials with
    // sigma_0 1 MPa (Table 2 placeholders gave 94.05 MPa, 8.727 GPa; the fibre calibrated on seed 1
    // alone 106.56 MPa, 6.913 GPa). The tolerance is a regression
    // band, not physics: 3 % admits a change of record spacing or summation order, not of a law.
    // Summation order (a bonded pair's contact in its bond's pass, engine/pair_links.hpp) moved
    // them from 104.05 MPa, 6.757 GPa. The peak watched at every step, not only at records,
    // then from 104.48 MPa (the largest record, which it still is). The shipped set bonded at
    // 0.05 r (the default; data/parameters/README.md) from 104.48 / 104.73 MPa, 6.746 GPa: more
    // bonds and interface pairs, a stiffer RVE (+13 %), nearly the same peak.
    MESSAGE("compression: strength ", r.curve.strength, " (largest record ", r.curve.record_strength, ") E ", r.curve.modulus);
    CHECK(r.curve.record_strength <= r.curve.strength);
    CHECK(r.curve.record_strength == doctest::Approx(105.63e6).epsilon(0.03));
    CHECK(r.curve.strength == doctest::Approx(105.75e6).epsilon(0.03));
    CHECK(r.curve.modulus == doctest::Approx(7.641e9).epsilon(0.03));
    CHECK(r.curve.strain_at_peak > 0.0);
    CHECK(r.curve.failure_strain > r.curve.strain_at_peak);
    // The failure record really lies 20 % below the peak, and none before it after the peak.
    const auto stress = r.records.column("stress_Pa");
    CHECK(stress[r.curve.failure_record] < 0.8 * r.curve.strength);
    for (std::size_t i = r.curve.peak_record; i < r.curve.failure_record; ++i) CHECK(stress[i] >= 0.8 * r.curve.strength);
    // E of an RVE lies between the matrix's and the fibre's effective moduli (4 and 70 GPa).
    CHECK(r.curve.modulus > 4e9);
    CHECK(r.curve.modulus < 70e9);
}

// The defaults are the converged settings (docs/rve_experiments.md, "Rate and step convergence"): compression on
// true masses at 0.8 x critical, shear at the critical step with the limiting masses scaled.
TEST_CASE("rve transverse: a test left at its defaults steps as its kind converges") {
    for (const auto kind : {experiment::TransverseKind::compression, experiment::TransverseKind::shear}) {
        CAPTURE(experiment::to_string(kind));
        auto rve = make_rve(small(1));
        Test t;
        t.kind = kind;
        t.max_strain = 1e-4;  // a few thousand steps: the step is set before the load starts
        t.arm_strain = 5e-5;
        const auto r = experiment::run_transverse_test(rve.model, t);
        const bool comp = kind == experiment::TransverseKind::compression;
        CHECK(r.dt == doctest::Approx((comp ? 0.8 : 1.0) * r.critical_dt).epsilon(1e-12));
        if (comp) CHECK(r.max_mass_factor == 1.0);
        else CHECK(r.max_mass_factor > 1.0);
        CHECK_FALSE(r.complete);  // stopped at max_strain, not failed
    }
}

TEST_CASE("rve compression: damage counts never decrease along the run") {
    const auto& r = compression1();
    std::size_t total = 0;
    for (const char* c : {"debonds", "matrix_tensile_cracks", "matrix_shear_cracks", "fibre_breaks", "interface_yields"}) {
        CAPTURE(c);
        const auto v = r.records.column(c);
        for (std::size_t i = 1; i < v.size(); ++i) CHECK(v[i] >= v[i - 1]);
        total += static_cast<std::size_t>(v.back());
    }
    CHECK(total > 0);  // it failed, so something broke
    // The table's last row and the result's count of the whole run agree.
    CHECK(r.records.column("debonds").back() == static_cast<double>(r.at_end.debondings()));
    CHECK(r.records.column("matrix_shear_cracks").back() ==
          static_cast<double>(r.at_end[DamageType::matrix_crack_shear]));
    CHECK(r.at_peak.debondings() <= r.at_end.debondings());
}

TEST_CASE("rve compression: with unbreakable bonds and interfaces the curve stays linear to the end") {
    auto spec = small(1);
    const double inf = std::numeric_limits<double>::infinity();
    for (auto* m : {&spec.materials.matrix, &spec.materials.fibre}) m->tensile_strength = m->shear_strength = inf;
    spec.materials.interface.tensile_strength = spec.materials.interface.shear_strength = inf;
    auto rve = make_rve(spec);
    auto t = fast(experiment::TransverseKind::compression);
    t.max_strain = 0.01;
    const auto r = experiment::run_transverse_test(rve.model, t);
    CHECK_FALSE(r.failed);
    CHECK_FALSE(r.complete);  // never failing is not a finished failure test
    CHECK(r.at_end.by_type == DamageCounts{}.by_type);
    // Tangent modulus (stress against platen strain) over the second fifth of the run and over
    // the last: a softening of more than 3 % would be damage or contacts opening. (The curve
    // stiffens instead, by about 10 % here: the platens keep seating on the rough particle
    // surface; so the check is one-sided.)
    const auto e = r.records.column("platen_strain"), s = r.records.column("stress_Pa");
    auto slope = [&](double lo, double hi) {
        std::vector<double> x, y;
        for (std::size_t i = 0; i < e.size(); ++i)
            if (e[i] >= lo * e.back() && e[i] <= hi * e.back()) x.push_back(e[i]), y.push_back(s[i]);
        return protocol::fit_line(x, y).slope;
    };
    CHECK(slope(0.8, 1.0) >= 0.97 * slope(0.2, 0.4));
    CHECK(slope(0.8, 1.0) <= 1.15 * slope(0.2, 0.4));
}

namespace {

// A fibre-free (matrix only) sample of the RVE's packing, W x H: matrix bonds on every pair,
// the packing walls kept (the runner releases them) as make_rve does.
RveModel matrix_only(double width, double height, std::uint64_t seed) {
    const auto spec = small(seed);
    auto ps = spec.packing;
    ps.width = width, ps.height = height, ps.seed = seed;
    const auto packing = pack_radius_expansion(ps);
    RveModel m = make_rve_model(spec.materials);
    add_packing(m, packing, [&](std::uint16_t) { return spec.materials.matrix.density; },
                wall_stiffness(spec.bonding, spec.materials.matrix));
    BondingReport rep;
    presettle_and_install(m, width, height, spec.bonding, rep.installed, "unbonded matrix sample");
    bond_settled(m, width, height, spec.bonding, [&](std::uint32_t i, std::uint32_t j) { m.bond<law::ParallelBond>(i, j); },
                 rep);
    return m;
}

struct MatrixModuli {
    double e = 0.0, nu = 0.0, g = 0.0;
    double g_iso() const { return e / (2.0 * (1.0 + nu)); }
};

// E and nu in platen compression, G in edge shear, of the same sample (copies of it).
MatrixModuli matrix_moduli(const RveModel& sample) {
    auto tc = fast(experiment::TransverseKind::compression);
    tc.strain_per_transit = 1e-5;  // slower than fast() and fitted over the later part: the start is dynamic
    tc.max_strain = 2e-3;
    tc.window = {0.4, 0.95};
    auto model = sample;
    const auto c = experiment::run_transverse_test(model, tc);
    auto ts = tc;
    ts.kind = experiment::TransverseKind::shear;
    ts.max_strain = 3e-3;
    model = sample;
    const auto s = experiment::run_transverse_test(model, ts);
    return {c.curve.modulus, c.curve.poisson_ratio, s.curve.modulus};
}

}  // namespace

// The shear fix: with the edges' x free (drive_shear alone, before the fix) the block took the
// imposed shear as a rigid rotation and the square sample read G = 0.20 GPa, 13 % of
// E / (2 (1 + nu)). Driven, it reads 61 % (square) and 69 % (15 x 30 um) on the calibrated
// matrix in pure shear (the runner's default; with x fixed 63 and 71 %, so
// -4.2 and -3.4 % in G: the fixed edges' confinement stiffened it; 71 and 76 % fixed on Table
// 2's placeholder matrix). What remains is not the
// protocol's rotation: free top and bottom (O(W / H): -6 % at H / W = 2.9 on a lattice,
// test_loading_edges) and the packing being bimodular - contacts push but do not pull, so the
// same square driven by its edges reads E 3.83 GPa in tension and 4.77 in compression (y held),
// and simple shear stretches half its pairs while E here comes from compression
// (docs/rve_experiments.md). Bounds: 0.55-1.0 of G_iso (the free rotation read 0.13), the
// taller sample no lower.
TEST_CASE("rve shear: a fibre-free RVE gives the matrix shear modulus, closer on a taller sample") {
    const auto square = matrix_moduli(matrix_only(15e-6, 15e-6, 2));
    const auto tall = matrix_moduli(matrix_only(15e-6, 30e-6, 2));
    MESSAGE("square E ", square.e, " nu ", square.nu, " G ", square.g, " G_iso ", square.g_iso());
    MESSAGE("tall   E ", tall.e, " nu ", tall.nu, " G ", tall.g, " G_iso ", tall.g_iso());
    for (const auto* m : {&square, &tall}) {
        CHECK(m->g > 0.55 * m->g_iso());
        CHECK(m->g < 1.0 * m->g_iso());
    }
    CHECK(tall.g / tall.g_iso() > square.g / square.g_iso());
}

// The runner drives the edges' x itself (the normal servo, or drive_normal(0)); Edges::drive_shear leaves the normal
// direction alone, because biaxial path B shears with x free on purpose. This pins that
// contract: a default that fixed x would silently confine path B's lateral expansion.
TEST_CASE("edges: drive_shear leaves the normal direction as it was") {
    auto m = matrix_only(10e-6, 10e-6, 3);
    protocol::Edges<RveModel> edges(m);
    edges.drive_shear(1e-3);
    CHECK(edges.control(protocol::Edges<RveModel>::normal_axis) == protocol::EdgeControl::free);
    for (const auto i : edges.left()) CHECK((m.particles().fixity[i] & fix_x) == 0);
    protocol::Edges<RveModel> e2(m);
    e2.drive_normal(2e-3);
    e2.drive_shear(1e-3);
    for (const auto i : e2.right()) CHECK(m.particles().velocity[i].x() == doctest::Approx(2e-3));
}

// Pure shear (the default): the edges' x servoed so that sigma22 stays at 0. With x fixed (the
// paper's boundary) the shear band's dilatancy is confined: sigma22 builds up in compression and
// the confinement raises tau. At this fast rate the servo (proportional) lags the dilatancy by a
// steady error of about rate x 2 E_ref tau / s, -0.12 MPa here: 0.8 % of tau at the peak (fixed: -11.8 MPa, 60 %); it
// shrinks with the rate (1e-5 per transit: 20x less).
TEST_CASE("rve shear: the normal servo keeps sigma22 near 0 at the peak, a fixed normal does not") {
    auto run = [](bool pure) {
        auto rve = make_rve(small(1));
        auto t = fast(experiment::TransverseKind::shear);
        t.pure_shear = pure;
        return experiment::run_transverse_test(rve.model, t);
    };
    const auto pure = run(true), fixed = run(false);
    MESSAGE("pure: tau ", pure.curve.strength, " (largest record ", pure.curve.record_strength, ") sigma22 ",
            pure.sigma22_at_peak, " G ", pure.curve.modulus);
    MESSAGE("fixed: tau ", fixed.curve.strength, " (largest record ", fixed.curve.record_strength, ") sigma22 ",
            fixed.sigma22_at_peak, " G ", fixed.curve.modulus);
    REQUIRE(pure.complete);
    REQUIRE(fixed.complete);
    CHECK(std::abs(pure.sigma22_at_peak) < 0.05 * pure.curve.strength);
    CHECK(std::abs(fixed.sigma22_at_peak) > 0.05 * fixed.curve.strength);
    CHECK(fixed.sigma22_at_peak < 0.0);
    CHECK(fixed.curve.strength > pure.curve.strength);
    for (const auto* r : {&pure, &fixed}) {
        CHECK(r->sigma22_at_peak == r->records.at(r->curve.peak_record, "sigma22_Pa"));
        CHECK(r->sigma22_at_peak == r->records.at(r->curve.peak_record, "edge_normal_stress_Pa"));
    }
    // The servo lets the edges move apart (the band dilates); fixed, they never move along x.
    CHECK(pure.records.at(pure.curve.peak_record, "edge_normal_strain") > 0.0);
    for (const double e : fixed.records.column("edge_normal_strain")) CHECK(e == 0.0);
    // Pinned from these runs (2e-4 per transit, dt 2): 3 % regression bands, as compression's.
    // The fibre's recalibration on three seeds (E_c 71.96 -> 72.38 GPa, alpha 1.2467 -> 1.2250)
    // moved them from 15.14 / 17.95 MPa: a small RVE's peak turns on single cascades. Summation
    // order (a bonded pair's contact in its bond's pass) then from 15.47 / 19.68 MPa, and the
    // peak watched at every step from 15.43 / 19.60 MPa (the largest records, as they still are).
    // The shipped set bonded at 0.05 r (the default) from 15.47 / 19.62 MPa (-13 / -17 %; its matrix
    // bonds are 25 % weaker for the same Y_mc). Not the 63 um trend at converged rates, where shear
    // rose 13 % (docs/rve_experiments.md, sessions 17-18): a pin of this RVE, not a result.
    CHECK(pure.curve.strength == doctest::Approx(13.49e6).epsilon(0.03));
    CHECK(fixed.curve.strength == doctest::Approx(16.27e6).epsilon(0.03));
    for (const auto* r : {&pure, &fixed}) CHECK(r->curve.record_strength <= r->curve.strength);
}

// The adaptive rate (experiment/rate_control.hpp): fast until the first broken pair, then the
// slow rate to the end; the record table shows which speed each record was taken at.
TEST_CASE("rve compression: the adaptive rate runs fast while nothing is broken and slow from the first break on") {
    CHECK_FALSE(compression1().rate_switch.switched);  // off by default: constant rate
    CHECK(compression1().fast_velocity == 0.0);
    auto rve = make_rve(small(1));
    auto t = fast(experiment::TransverseKind::compression);
    t.adaptive.fast_per_transit = 3.0 * t.strain_per_transit;
    t.adaptive.check_every = 1;  // records here are a few steps apart: no lag between a break and the switch
    t.max_strain = 0.006;
    const auto r = experiment::run_transverse_test(rve.model, t);
    REQUIRE(r.rate_switch.switched);
    CHECK(r.fast_velocity == doctest::Approx(3.0 * r.boundary_velocity));
    // Each record at one of the two speeds, fast ones first; none of the fast ones but the last
    // (the state is checked every check_every steps) shows a broken pair.
    const auto v = r.records.column("boundary_velocity_m_s");
    std::size_t before = 0, after = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        const bool fast_phase = v[i] == doctest::Approx(r.fast_velocity);
        CHECK((fast_phase || v[i] == doctest::Approx(r.boundary_velocity)));
        if (!fast_phase) { ++after; continue; }
        CHECK(after == 0);
        ++before;
        if (i + 1 < v.size() && v[i + 1] == doctest::Approx(r.fast_velocity))
            for (const char* c : {"debonds", "matrix_tensile_cracks", "matrix_shear_cracks", "fibre_breaks"})
                CHECK(r.records.at(i, c) == 0.0);
    }
    // The switch strain lies between the last fast record's and the first slow one's.
    const auto e = r.records.column("platen_strain");
    CHECK(r.rate_switch.strain >= e[before - 1]);
    CHECK(r.rate_switch.strain <= e[before]);
    CHECK(before > 2);
    CHECK(after > 2);
}

TEST_CASE("rve compression: stopped with a checkpoint and resumed, the run ends as one never stopped") {
    namespace fs = std::filesystem;
    const auto dir = test::fresh_test_dir("rve_checkpoint");
    const auto& ref = compression1();
    volatile std::sig_atomic_t stop = 0;
    int maps = 0;
    auto t = fast(experiment::TransverseKind::compression);
    t.maps_at = {0.005};
    t.on_map = [&](const experiment::Trigger&, const RveModel&) { ++maps; };
    t.checkpoint.file = dir / "checkpoint.bin";
    t.checkpoint.stop_flag = &stop;
    t.on_progress = [&](const protocol::LoadProgress& p) {
        if (p.step >= ref.steps * 2 / 3) stop = 1;  // past the map's strain, before the peak
    };
    {
        auto rve = make_rve(small(1));
        const auto r = experiment::run_transverse_test(rve.model, t);
        REQUIRE(r.interrupted);
        CHECK(r.steps < ref.steps);
        CHECK(maps == 1);
        CHECK(fs::exists(experiment::start_checkpoint(t.checkpoint.file)));
    }
    stop = 0;
    t.on_progress = {};
    t.checkpoint.resume_from = t.checkpoint.file;
    auto rve = make_rve(small(1));
    const auto r = experiment::run_transverse_test(rve.model, t);
    CHECK(r.resumed_from_step > 0);
    CHECK_FALSE(r.interrupted);
    CHECK(maps == 1);  // fired before the stop: not again
    REQUIRE(r.maps.size() == 1);
    CHECK(r.maps[0].step > 0);
    CHECK(r.steps == ref.steps);
    CHECK(r.curve.strength == ref.curve.strength);
    CHECK(r.release_steps == ref.release_steps);
    CHECK(r.warnings == ref.warnings);
    REQUIRE(r.records.size() == ref.records.size());
    for (std::size_t i = 0; i < r.records.size(); ++i)
        CHECK(std::memcmp(r.records.row(i).data(), ref.records.row(i).data(), r.records.row(i).size() * sizeof(double)) == 0);

    auto elsewhere = t;
    elsewhere.checkpoint.resume_from = dir / "none" / "checkpoint.bin";
    auto fresh = make_rve(small(1));
    CHECK_THROWS_WITH_AS(experiment::run_transverse_test(fresh.model, elsewhere),
                         doctest::Contains("none/checkpoint_start.bin': no such file"), io::CheckpointError);
}

TEST_CASE("rve test: bad settings are refused, naming the setting and the value") {
    auto rve = make_rve(small(1));
    auto t = fast(experiment::TransverseKind::compression);
    auto message = [&](Test bad) {
        try {
            experiment::run_transverse_test(rve.model, bad);
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string("(nothing thrown)");
    };
    auto bad = t;
    bad.strain_per_transit = std::nan("");
    CHECK(message(bad).find("strain_per_transit") != std::string::npos);
    bad.strain_per_transit = -1e-5;
    CHECK(message(bad).find("-1e-05") != std::string::npos);
    // 0 (the default) is each kind's converged rate; a set rate is used as given.
    Test d;
    CHECK(d.loading_rate() == 1.11e-5);
    CHECK(d.time_step_factor() == 0.8);
    d.kind = experiment::TransverseKind::shear;
    CHECK(d.loading_rate() == 1.11e-5);
    CHECK(d.time_step_factor() == 1.0);
    d.strain_per_transit = 2e-4;
    d.dt_factor = 2.0;
    CHECK(d.loading_rate() == 2e-4);
    CHECK(d.time_step_factor() == 2.0);
    bad = t;
    bad.dt_factor = -1.0;
    CHECK(message(bad).find("dt_factor") != std::string::npos);
    bad.dt_factor = std::nan("");
    CHECK(message(bad).find("dt_factor") != std::string::npos);
    CHECK(message(bad).find("nan") != std::string::npos);
    bad = t;
    bad.maps_at = {0.01, std::numeric_limits<double>::infinity() * 0.0};
    CHECK(message(bad).find("maps_at") != std::string::npos);
    bad = t;
    bad.adaptive.energy_ratio = std::nan("");
    CHECK(message(bad).find("energy_ratio") != std::string::npos);
    bad = t;
    bad.final_drop = 1.5;
    CHECK(message(bad).find("final_drop") != std::string::npos);
    bad = t;
    bad.normal_servo_transits = std::nan("");
    CHECK(message(bad).find("normal_servo_transits") != std::string::npos);
}
