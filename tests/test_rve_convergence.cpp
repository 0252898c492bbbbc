// The quasi-static convergence of the RVE strength as a regression: at its defaults a transverse compression of the small RVE
// (tests/rve_fixture.hpp) reads the strength of three times slower loading at half the step
// within 2 %. Measured (2026-12-24): 90.03 against 89.97 MPa, 665k and 3.94M steps, about 3 min
// on one core. It fails a rate-inflated default: 1e-4 per transit at dt 2 reads 98.29 against
// 90.33 (+8.8 %). It does not tell the old default (3.33e-5 at dt 1 with density scaling: 90.31
// against 90.04) from today's: at 15 um that one is converged too; it read 4.8-8.1 % high at
// 63 um only (docs/rve_experiments.md, where the 30 and 63 um checks are).
#include "rve_fixture.hpp"
#include "crackle/experiment/transverse_test.hpp"

#include <doctest/doctest.h>

using namespace crackle;
using Test = experiment::TransverseTest<specimen::RveModel>;

namespace {

experiment::TransverseResult compress(const Test& t) {
    auto rve = specimen::make_rve(test::small_loaded_rve_spec(1));
    return experiment::run_transverse_test(rve.model, t);
}

}  // namespace

TEST_CASE("rve compression: the defaults read the strength of 3x slower loading at half the step within 2 %") {
    const Test defaults;
    Test slow;
    slow.strain_per_transit = defaults.loading_rate() / 3.0;
    slow.dt_factor = defaults.time_step_factor() / 2.0;
    const auto d = compress(defaults);
    const auto s = compress(slow);
    REQUIRE(d.complete);
    REQUIRE(s.complete);
    MESSAGE("defaults ", d.curve.strength * 1e-6, " MPa in ", d.steps, " steps; 3x slower at half the step ",
            s.curve.strength * 1e-6, " MPa in ", s.steps, " steps");
    CHECK(d.curve.strength == doctest::Approx(s.curve.strength).epsilon(0.02));
    CHECK(s.steps > 5 * d.steps);  // the reference really is slower
    // The default steps on true masses: no density scaling to inflate the strength.
    CHECK(d.max_mass_factor == 1.0);
}
