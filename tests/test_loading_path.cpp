// A loading path is a value (experiment/loading_path.hpp): a path the library does not name is
// one function here, run by the same runner as the paper's paths (experiment/biaxial.hpp), on
// the bonded hexagonal test lattice; stopped and resumed from its checkpoint it ends as a run
// never stopped. A malformed path is refused by name before anything runs.
#include "test_out.hpp"
#include "test_support.hpp"

#include "crackle/experiment/biaxial.hpp"
#include "crackle/specimen/hex_lattice.hpp"

#include <doctest/doctest.h>

#include <csignal>
#include <string>

using namespace crackle;
using namespace crackle::experiment;

namespace {

// Stretch then shear: the edges pulled apart to sigma22 = sigma, their normal then fixed while
// they shear to failure. Not one of the paper's paths: the whole definition is here.
LoadingPath stretch_then_shear(double sigma) {
    LoadingPath p{.name = "stretch_then_shear", .max_strain = 0.08, .target = sigma};  // C2's strain cap
    p.stages.push_back({.name = "stretch", .drive = Drive::edge_normal, .watch = {.on = Watch::On::edge_normal},
                        .until = Until::stress, .target = sigma, .strain_cap = 0.03});
    for (auto& s : last_load("stretch_then_shear", {.drive = Drive::edge_shear, .edge_normal = EdgeNormal::fixed,
                                                    .watch = {.on = Watch::On::edge_shear}}))
        p.stages.push_back(s);
    return p;
}

BiaxialTest fast() {
    BiaxialTest t;
    t.strain_per_transit = 2e-4;
    return t;
}

}  // namespace

TEST_CASE("loading path: a path defined in a test runs to failure through its stages") {
    auto m = test::breakable_hex_lattice();
    const double sigma = 10e6;  // about a third of the lattice's C1 strength (32.6 MPa)
    const auto r = run_loading_path(m, stretch_then_shear(sigma), fast());
    for (const auto& w : r.warnings) MESSAGE(w);
    CHECK(r.name == "stretch_then_shear");
    REQUIRE(r.stages.size() == 3);
    CHECK(r.stages[0].name == "stretch");
    CHECK(r.stages[1].name == "ramp");
    CHECK(r.stages[2].name == "stretch_then_shear");
    CHECK(r.preload_reached);
    CHECK(r.failed);
    CHECK(r.complete);
    // The stretch reached its stress; the shear then rose to a peak with the normal fixed.
    const auto end_of_stretch = r.stages[0].last_record;
    CHECK(r.records.at(end_of_stretch, "sigma22_Pa") >= sigma);
    CHECK(r.strength == r.peak.tau23);
    CHECK(r.peak.tau23 > 1e6);
    CHECK(r.failure_strain > r.strain_at_peak);
    CHECK(r.at_end.matrix_cracks() > 0);
    CHECK(r.held.records == 0);  // it holds nothing it reports
}

TEST_CASE("loading path: the named paths are values run by the same runner") {
    auto a = test::breakable_hex_lattice();
    auto b = test::breakable_hex_lattice();
    BiaxialTest t = fast();
    t.path = BiaxialPath::shear;
    const auto named = run_biaxial_test(a, t);
    const auto value = run_loading_path(b, shear_path(), t);
    CHECK(value.strength == named.strength);
    CHECK(value.steps == named.steps);
    CHECK(value.records.size() == named.records.size());
}

namespace {
volatile std::sig_atomic_t stop_requested = 0;
}

TEST_CASE("loading path: stopped in its last load and resumed, a path ends as a run never stopped") {
    const auto dir = test::fresh_test_dir("loading_path_resume");
    const auto path = stretch_then_shear(10e6);
    auto fresh_model = test::breakable_hex_lattice();
    const auto fresh = run_loading_path(fresh_model, path, fast());

    BiaxialTest t = fast();
    t.checkpoint = {.every = 97, .file = dir / "checkpoint.bin", .stop_flag = &stop_requested};
    t.on_progress = [](const protocol::LoadProgress& p) {
        if (p.stage == "stretch_then_shear" && p.step > 50) stop_requested = 1;
    };
    stop_requested = 0;
    auto first_model = test::breakable_hex_lattice();
    const auto first = run_loading_path(first_model, path, t);
    REQUIRE(first.interrupted);

    stop_requested = 0;
    t.on_progress = {};
    t.checkpoint.resume_from = t.checkpoint.file;
    auto resumed_model = test::breakable_hex_lattice();  // built as at the start; the checkpoint replaces its state
    const auto resumed = run_loading_path(resumed_model, path, t);
    CHECK(resumed.resumed_from_step > 0);
    CHECK(resumed.strength == fresh.strength);
    CHECK(resumed.peak_step == fresh.peak_step);
    CHECK(resumed.steps == fresh.steps);
    REQUIRE(resumed.records.size() == fresh.records.size());
    std::size_t rows_differing = 0;
    for (std::size_t i = 0; i < fresh.records.size(); ++i) rows_differing += resumed.records.row(i) != fresh.records.row(i);
    CHECK(rows_differing == 0);
}

TEST_CASE("loading path: a malformed path is refused by name") {
    auto m = test::breakable_hex_lattice();
    LoadingPath no_last_load{.name = "sideways"};
    no_last_load.stages.push_back({.name = "push", .drive = Drive::edge_normal});
    CHECK_THROWS_WITH_AS(run_loading_path(m, no_last_load, fast()), doctest::Contains("'sideways'"), InvalidArgument);
    auto platens_missing = stretch_then_shear(1e6);
    platens_missing.stages[0].watch = {.on = Watch::On::platens};
    CHECK_THROWS_WITH_AS(run_loading_path(m, platens_missing, fast()), doctest::Contains("needs platens"), InvalidArgument);
}
