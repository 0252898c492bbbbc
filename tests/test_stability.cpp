// Numerical stress (docs/reliability.md): every case of docs/reliability.md's stability table ends as
// the table says (the table is generated from the same cases, bench/stress_cases.hpp), and
// none drifts silently.
#include "../bench/stress_cases.hpp"

#include <doctest/doctest.h>

#include <map>
#include <string>

using namespace crackle;

TEST_CASE("stability: each stress case is stable, refused up front, or detected; never a silent drift") {
    stress::Limit limit;
    const auto rows = stress::all_cases(12, 3000, limit);
    const std::vector<std::string> expected = {
        "stable", "stable", "refused", "refused", "refused",  // dt sweep, safety 0.8
        "stable", "stable", "stable",                         // density scaling takes any dt
        "stable", "detected", "detected",                     // at, past and far past the measured limit
        "stable", "stable", "detected", "stable",             // overlaps 0.1, 0.5, 0.9 x 2r, coincident disc
        "stable",                                             // the cut band
    };
    REQUIRE(rows.size() == expected.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        CAPTURE(rows[i].scene);
        CAPTURE(rows[i].setting);
        CAPTURE(rows[i].outcome.message);
        CHECK(rows[i].outcome.kind == expected[i]);
        if (rows[i].outcome.kind == "refused") CHECK(rows[i].outcome.message.find("exceeds 0.8 x the critical step") != std::string::npos);
        if (rows[i].outcome.kind == "detected") {
            CHECK(rows[i].outcome.step > 0);
            CHECK(rows[i].outcome.message.find("simulation unstable at step") != std::string::npos);
        }
        if (rows[i].outcome.kind == "stable") CHECK(rows[i].outcome.max_energy_ratio <= stress::energy_bound);
    }
    // The computed step is safe with margin, and not by orders of magnitude: Eq 27 per particle
    // against the whole patch's highest mode (2 / w_max).
    CHECK(limit.measured_f > 1.2);
    CHECK(limit.measured_f < 3.0);
    CHECK(limit.first_unstable_f - limit.measured_f < 0.02);
    // Undamped runs that stay stable conserve energy (leapfrog's bounded oscillation).
    CHECK(rows[0].outcome.max_energy_ratio < 1.05);
    CHECK(rows.back().outcome.max_energy_ratio < 1.2);
}
