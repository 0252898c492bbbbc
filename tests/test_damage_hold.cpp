// The damage hold (experiment/damage_hold.hpp) on a small RVE in transverse compression: the
// platens stand still from a break until the RVE is calm and move at the set speed otherwise.
// RVEs as in test_rve_transverse (tests/rve_fixture.hpp).
#include "rve_fixture.hpp"
#include "crackle/experiment/transverse_test.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace crackle;
using namespace crackle::specimen;
using Test = experiment::TransverseTest<RveModel>;

namespace {

RveSpec small() { return test::small_loaded_rve_spec(1); }

const Rve& rve() {
    static const Rve r = make_rve(small());
    return r;
}

experiment::TransverseResult compress(double per_transit, bool hold, double dt_factor = 2.0) {
    Test t;
    t.strain_per_transit = per_transit;
    t.dt_factor = dt_factor;
    t.hold.enabled = hold;
    t.hold.check_every = 1;
    auto model = rve().model;
    return experiment::run_transverse_test(model, t);
}

}  // namespace

TEST_CASE("damage hold: the platens stand still while pairs break and move at the set speed otherwise") {
    const auto r = compress(2e-4, true);
    REQUIRE(r.complete);
    CHECK(r.hold.holds > 0);
    CHECK(r.hold.held_steps > 0);
    CHECK(r.hold.forced_resumes == 0);
    const auto v = r.records.column("boundary_velocity_m_s");
    const auto held = r.records.column("holding");
    const auto e = r.records.column("platen_strain");
    const auto broken = r.records.column("broken_pairs");
    std::size_t moving = 0, holding = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (held[i] != 0.0) {
            ++holding;
            CHECK(v[i] == 0.0);
        } else {
            ++moving;
            CHECK(v[i] == doctest::Approx(r.boundary_velocity));
        }
        // A pair that broke since the last record holds the platens at this one: a record is
        // taken far less than a calm window (one transit) after the step it follows.
        if (i > 0 && broken[i] > broken[i - 1]) CHECK(held[i] != 0.0);
    }
    CHECK(moving > 10);
    CHECK(holding > 10);
    // The platens moved only on the steps not held: each at v, so the gap closed by 2 v dt per
    // moving step (give or take a step per hold, where the speed changes).
    const double moving_steps = static_cast<double>(r.steps - r.hold.held_steps);
    CHECK(e.back() == doctest::Approx(2.0 * r.boundary_velocity * r.dt * moving_steps / r.loaded_length).epsilon(0.01));
    CHECK(static_cast<double>(r.hold.held_steps) > 0.1 * static_cast<double>(r.steps));
}

TEST_CASE("damage hold: bad settings are refused by name") {
    auto message = [](Test bad) {
        try {
            auto model = rve().model;
            experiment::run_transverse_test(model, bad);
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string("(nothing thrown)");
    };
    Test t;
    t.hold.enabled = true;
    auto bad = t;
    bad.hold.calm_transits = std::nan("");
    CHECK(message(bad).find("calm_transits") != std::string::npos);
    bad = t;
    bad.hold.energy_ratio = -1.0;
    CHECK(message(bad).find("energy_ratio") != std::string::npos);
    bad = t;
    bad.hold.max_hold_transits = 0.5;
    CHECK(message(bad).find("max_hold_transits") != std::string::npos);
    bad = t;
    bad.adaptive.fast_per_transit = 10.0 * t.loading_rate();
    CHECK(message(bad).find("exclusive") != std::string::npos);
}
