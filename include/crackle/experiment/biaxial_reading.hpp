#pragma once
// Reading a finished biaxial load test (experiment/biaxial.hpp) into its result: whether the
// preload and final failure were reached, the strength (the largest stress of the last load at
// any step), the stress point and strain there, the failure strain, and for the held paths how
// well the held quantity stayed on its target (a point off its path is not complete).
#include "crackle/experiment/biaxial_options.hpp"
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
    double sign = 1.0;          // of the normal drive (proportional loading toward compression: -1)
    bool shear_driven = false;  // proportional loading that drives the shear
    std::string_view strain_column, stress_column;  // the last load's monitor
    double strain_offset = 0.0;  // the monitor's strain counts from the ramp's start
    double max_strain = 0.0;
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
}  // namespace detail

// Fills r's outcome from r.records and r.stages (set from the load test's result).
inline void read_biaxial_stages(BiaxialResult& r, const BiaxialTest& opt, const BiaxialReading& in) {
    using enum BiaxialPath;
    using detail::band_of;
    const auto& fin = r.stages.back();
    r.preload_reached = r.stages.size() == 2 || r.stages.front().stop == protocol::StopReason::target_stress;
    if (!r.preload_reached)
        r.warnings.push_back(fmt::format("[{}] the first stage stopped before its target {:.4g} Pa", in.label, opt.target));
    r.failed = fin.stop == protocol::StopReason::post_peak;
    if (!r.failed && (opt.path == path_b || in.shear_driven) && fin.stop == protocol::StopReason::target_strain)
        r.end = StrengthEnd::strain_cap;
    r.complete = (r.failed || r.end == StrengthEnd::strain_cap) && r.preload_reached;
    if (r.end == StrengthEnd::strain_cap)
        r.warnings.push_back(fmt::format("[{}] no {} % drop by its strain cap {}: the strength is the largest stress "
                                         "up to the cap, a lower bound (strength_end strain_cap)",
                                         in.label, 100.0 * opt.final_drop, in.max_strain));
    else if (!r.failed)
        r.warnings.push_back(fmt::format("[{}] final failure ({} % below the peak) not reached by strain {}", in.label,
                                         100.0 * opt.final_drop, in.max_strain));
    const auto& ramp = r.stages[r.stages.size() - 2];
    const double factor = opt.path == compression || in.shear_driven ? 1.0 : in.sign;  // the monitor's stress from its column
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
    switch (opt.path) {
        case shear:
        case path_b: r.peak.tau23 = r.strength; break;
        case compression: r.peak.sigma22 = -r.strength; break;
        case proportional:  // on the ray the servo holds: the record's other component scaled with the driven one
            if (in.shear_driven) {
                if (rising(pk) != 0.0) r.peak.sigma22 *= r.strength / rising(pk);
                r.peak.tau23 = r.strength;
                break;
            }
            if (rising(pk) != 0.0) r.peak.tau23 *= r.strength / rising(pk);
            [[fallthrough]];
        default: r.peak.sigma22 = in.sign * r.strength; break;
    }
    r.strain_at_peak = top.step_peak_strain + in.strain_offset;  // the monitor's strain counts from the ramp's start
    for (std::size_t i = pk + 1; i <= fin.last_record; ++i)
        if (rising(i) < (1.0 - opt.final_drop) * r.strength) {
            r.failure_strain = r.records.at(i, in.strain_column);
            break;
        }
    if (opt.path == path_a) r.held = band_of(r.records, ramp.first_record + 1, pk, "edge_shear_reaction_Pa", opt.target);
    if (opt.path == path_b) r.held = band_of(r.records, ramp.first_record + 1, pk, "stress_Pa", opt.target);
    if (opt.path == proportional) {
        r.held = {std::abs(opt.target), 0.0, 1e300, -1e300, 0};
        for (std::size_t i = ramp.first_record; i <= pk; ++i) {
            const double s = std::abs(r.records.at(i, "sigma22_Pa"));
            if (s < 0.1 * std::abs(r.peak.sigma22)) continue;
            const double q = r.records.at(i, "tau23_Pa") / s;
            if (r.held.records++ == 0) r.held.at_start = q;
            r.held.min = std::min(r.held.min, q), r.held.max = std::max(r.held.max, q);
        }
    }
    r.peak_step = in.step0 + top.step_peak_step;
    // A point off its path is not that path's point: the held quantity at the peak must be on target.
    if (opt.path == path_a || opt.path == path_b || opt.path == proportional) {
        const double held_now = opt.path == path_a   ? r.peak.tau23
                                : opt.path == path_b ? -r.peak.sigma22
                                : r.peak.sigma22 != 0.0 ? r.peak.tau23 / std::abs(r.peak.sigma22) : 0.0;
        const double target = opt.path == proportional ? std::abs(opt.target) : opt.target;
        r.held_error_at_peak = std::abs(held_now / target - 1.0);
        if (r.held_error_at_peak > opt.held_tolerance) {
            r.complete = false;
            r.warnings.push_back(fmt::format("[{}] off its path at the peak: {} {:.4g} against the target {:.4g} ({:+.1f} %, "
                                             "held_tolerance {:.3g} %)", in.label,
                                             opt.path == path_a ? "tau23 (Pa)" : opt.path == path_b ? "compression (Pa)"
                                                                                                   : "tau23/|sigma22|",
                                             held_now, target, 100.0 * (held_now / target - 1.0),
                                             100.0 * opt.held_tolerance));
        }
    }
}

}  // namespace crackle::experiment
