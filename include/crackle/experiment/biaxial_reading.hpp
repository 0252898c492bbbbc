#pragma once
// Reading a finished loading path (experiment/biaxial.hpp) into its result: whether the
// preload and final failure were reached, the strength (the largest stress of the last load at
// any step), the stress point and strain there, the failure strain, and for the held paths how
// well the held quantity stayed on its target (a point off its path is not complete).
#include "crackle/experiment/biaxial_options.hpp"
#include "crackle/experiment/loading_path.hpp"
#include "crackle/protocol/load_test_parts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace crackle::experiment {

// What the runner knows of the load beyond the records and stage results.
struct BiaxialReading {
    std::string_view label;
    std::string_view strain_column, stress_column;  // the last load's monitor
    double strain_offset = 0.0;  // the monitor's strain counts from the ramp's start
    double max_strain = 0.0;
    double final_drop = 0.2, held_tolerance = 0.1;
    std::int64_t step0 = 0;      // the model's step when the load test began
};

namespace detail {
// Records [from, to] of column `c`: min and max.
inline HeldBand band_of(const protocol::RecordTable& t, std::size_t from, std::size_t to, std::string_view c,
                        double target) {
    HeldBand b{target, from <= to ? t.at(from, c) : 0.0, 1e300, -1e300, 0};
    for (std::size_t i = from; i <= to && i < t.size(); ++i) {
        const double v = t.at(i, c);
        b.min = std::min(b.min, v), b.max = std::max(b.max, v), ++b.records;
    }
    return b;
}

// Whether the preload and final failure were reached; complete as far as the stages tell.
inline void read_ends(BiaxialResult& r, const LoadingPath& path, const BiaxialReading& in) {
    const auto& fin = r.stages.back();
    r.preload_reached = r.stages.size() == 2 || r.stages.front().stop == protocol::StopReason::target_stress;
    if (!r.preload_reached)
        r.warnings.push_back(fmt::format("[{}] the first stage stopped before its target {:.4g} Pa", in.label,
                                         path.stages.front().target));
    r.failed = fin.stop == protocol::StopReason::post_peak;
    if (!r.failed && path.strain_cap_is_strength && fin.stop == protocol::StopReason::target_strain)
        r.end = StrengthEnd::strain_cap;
    r.complete = (r.failed || r.end == StrengthEnd::strain_cap) && r.preload_reached;
    if (r.end == StrengthEnd::strain_cap)
        r.warnings.push_back(fmt::format("[{}] no {} % drop by its strain cap {}: the strength is the largest stress "
                                         "up to the cap, a lower bound (strength_end strain_cap)",
                                         in.label, 100.0 * in.final_drop, in.max_strain));
    else if (!r.failed)
        r.warnings.push_back(fmt::format("[{}] final failure ({} % below the peak) not reached by strain {}", in.label,
                                         100.0 * in.final_drop, in.max_strain));
}

// The stress point at the peak record pk: the watched component is the strength itself; on a
// ray the servo holds, so the record's other component is scaled with the driven one.
inline void read_peak_point(BiaxialResult& r, const LoadingPath& path, const Watch& w, double rising_at_pk) {
    const bool ray = path.held.what == Held::What::ratio;
    if (w.on == Watch::On::edge_shear) {
        if (ray && rising_at_pk != 0.0) r.peak.sigma22 *= r.strength / rising_at_pk;
        r.peak.tau23 = r.strength;
    } else if (w.on == Watch::On::platens) {
        r.peak.sigma22 = -r.strength;
    } else {
        if (ray && rising_at_pk != 0.0) r.peak.tau23 *= r.strength / rising_at_pk;
        r.peak.sigma22 = w.sign * r.strength;
    }
}

// How far the held quantity strayed over the last load up to the peak, and whether the point
// at the peak is on its path (the held quantity within held_tolerance of its target).
inline void read_held(BiaxialResult& r, const LoadingPath& path, const BiaxialReading& in, std::size_t from,
                      std::size_t pk) {
    using enum Held::What;
    const auto what = path.held.what;
    const double target = path.held.target;
    if (what == nothing) return;
    if (what == tau23) r.held = band_of(r.records, from + 1, pk, "edge_shear_reaction_Pa", target);
    if (what == compression) r.held = band_of(r.records, from + 1, pk, "stress_Pa", target);
    if (what == ratio) {
        r.held = {target, 0.0, 1e300, -1e300, 0};
        for (std::size_t i = from; i <= pk; ++i) {
            const double s = std::abs(r.records.at(i, "sigma22_Pa"));
            if (s < 0.1 * std::abs(r.peak.sigma22)) continue;
            const double q = r.records.at(i, "tau23_Pa") / s;
            if (r.held.records++ == 0) r.held.at_start = q;
            r.held.min = std::min(r.held.min, q), r.held.max = std::max(r.held.max, q);
        }
    }
    const double held_now = what == tau23         ? r.peak.tau23
                            : what == compression ? -r.peak.sigma22
                            : r.peak.sigma22 != 0.0 ? r.peak.tau23 / std::abs(r.peak.sigma22) : 0.0;
    r.held_error_at_peak = std::abs(held_now / target - 1.0);
    if (r.held_error_at_peak > in.held_tolerance) {
        r.complete = false;
        r.warnings.push_back(fmt::format("[{}] off its path at the peak: {} {:.4g} against the target {:.4g} ({:+.1f} %, "
                                         "held_tolerance {:.3g} %)", in.label,
                                         what == tau23 ? "tau23 (Pa)" : what == compression ? "compression (Pa)"
                                                                                            : "tau23/|sigma22|",
                                         held_now, target, 100.0 * (held_now / target - 1.0),
                                         100.0 * in.held_tolerance));
    }
}
}  // namespace detail

// Fills r's outcome from r.records and r.stages (set from the load test's result).
inline void read_biaxial_stages(BiaxialResult& r, const LoadingPath& path, const BiaxialReading& in) {
    detail::read_ends(r, path, in);
    const auto& fin = r.stages.back();
    const auto& ramp = r.stages[r.stages.size() - 2];
    const Watch& watch = path.stages.back().watch;
    const double factor = watch.on == Watch::On::edge_normal ? watch.sign : 1.0;  // the monitor's stress from its column
    auto rising = [&](std::size_t i) { return factor * r.records.at(i, in.stress_column); };
    // The strength: the largest stress of the last load at any step (the ramp's or after it).
    // The other component is read at the last record up to that step: after it the cracking
    // that ends the peak swings sigma22 too (the lattice's C2: -1.6 MPa on the next record,
    // within 0.7 MPa of 0 up to the peak).
    const auto& top = ramp.step_peak_stress > fin.step_peak_stress ? ramp : fin;
    std::size_t pk = ramp.first_record;
    for (std::size_t i = ramp.first_record; i <= fin.last_record; ++i) {
        if (r.records.at(i, "step") <= static_cast<double>(top.step_peak_step)) pk = i;
        r.record_strength = std::max(r.record_strength, rising(i));
    }
    r.strength = top.step_peak_stress;
    r.peak = {r.records.at(pk, "sigma22_Pa"), r.records.at(pk, "tau23_Pa")};
    detail::read_peak_point(r, path, watch, rising(pk));
    r.strain_at_peak = top.step_peak_strain + in.strain_offset;  // the monitor's strain counts from the ramp's start
    for (std::size_t i = pk + 1; i <= fin.last_record; ++i)
        if (rising(i) < (1.0 - in.final_drop) * r.strength) {
            r.failure_strain = r.records.at(i, in.strain_column);
            break;
        }
    r.peak_step = in.step0 + top.step_peak_step;
    detail::read_held(r, path, in, ramp.first_record, pk);
}

}  // namespace crackle::experiment
