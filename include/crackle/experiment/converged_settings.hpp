#pragma once
// Whether a transverse test runs inside the settings its convergence checks cover
// (docs/rve_experiments.md: at 1.11e-5 strain per wave transit, dt factor 0.8 on true masses for
// compression and 1 for shear, local damping 0.7 and a constant rate, RVE #1's strength is within
// 1 % of a run 3x slower at half the step). Outside them a run still works, but its strength is
// not one the checks vouch for (15 um at 2e-4 per transit and dt 10: 205 MPa against 136 at the
// default step), so the run says so and its summary records "converged_settings": false.
//
//   for (const auto& line : experiment::outside_converged_settings(test)) warn(line);
#include "crackle/experiment/transverse_test.hpp"

#include <fmt/format.h>

#include <string>
#include <vector>

namespace crackle::experiment {

inline constexpr double checked_damping = 0.7;

// One line per setting outside the checks, naming the option, its value and the limit.
template <class M>
std::vector<std::string> outside_converged_settings(const TransverseTest<M>& t) {
    std::vector<std::string> out;
    const auto note = [&](const char* option, double value, const char* what, double limit) {
        out.push_back(fmt::format("{} {:g} is outside the convergence checks on record ({} {:g}, "
                                  "docs/rve_experiments.md): the strength is not one they vouch for",
                                  option, value, what, limit));
    };
    const double rate = default_strain_per_transit(t.kind), dt = default_dt_factor(t.kind);
    if (t.loading_rate() > rate) note("--strain-per-transit", t.loading_rate(), "at most", rate);
    if (t.time_step_factor() > dt)
        note("--dt-factor", t.time_step_factor(), t.kind == TransverseKind::compression ? "true masses, at most" : "at most",
             dt);
    if (t.damping != checked_damping) note("--damping", t.damping, "checked at", checked_damping);
    if (t.adaptive.enabled(t.loading_rate()))
        note("--fast-per-transit", t.adaptive.fast_per_transit, "checked at a constant rate, 0 =", 0.0);
    return out;
}

// The envelope's rates on record (docs/envelope.md, --paper at 63 um): C1, C3 and path B within
// about 1 % of 3x slower at 3.33e-5 strain per transit and dt factor 1, C2 at 1.11e-5, path A at
// 3.7e-6 (the slowest checked; path A still scatters by up to 3.7 % with the rate there).
struct EnvelopeRates {
    double rate = 0.0, shear_rate = 0.0, path_a_rate = 0.0, dt_factor = 0.0;  // as the cases run
};
inline std::vector<std::string> outside_converged_settings(const EnvelopeRates& r) {
    std::vector<std::string> out;
    const auto note = [&](const char* option, double value, double limit) {
        if (value > limit)
            out.push_back(fmt::format("{} {:g} is outside the convergence checks on record (at most {:g}, "
                                      "docs/envelope.md): the strengths are not ones they vouch for",
                                      option, value, limit));
    };
    note("--rate", r.rate, 3.33e-5);
    note("--shear-rate", r.shear_rate, 1.11e-5);
    note("--path-a-rate", r.path_a_rate, 3.7e-6);
    note("--dt-factor", r.dt_factor, 1.0);
    return out;
}

}  // namespace crackle::experiment
