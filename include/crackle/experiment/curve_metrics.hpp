#pragma once
// What a stress-strain curve to failure says: the peak (strength), the strain there, the
// failure strain (the first record after the peak below (1 - final_drop) x peak: the paper's
// final failure, 20 % below peak) and the modulus (least-squares slope over the records before
// the peak whose stress lies in [window.lo, window.hi] x peak) and, given a lateral strain,
// Poisson's ratio over the same records. Given the load test's per-step peak (StepPeak, from
// protocol::StageResult), the strength is that peak and the peak record the last one up to its
// step: records sample a cracking RVE's stress too coarsely to find its peak.
#include "crackle/core/error.hpp"
#include "crackle/protocol/load_test_common.hpp"
#include "crackle/protocol/record_table.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace crackle::experiment {

struct CurveColumns {
    std::string strain;          // the curve's strain (boundary strain)
    std::string stress;          // the curve's stress, positive under the load
    std::string modulus_strain;  // the strain the modulus is fitted against (may equal strain)
    std::string lateral_strain{};  // if named: Poisson's ratio = -(lateral / modulus_strain) slope
};

struct CurveMetrics {
    double strength = 0.0;  // Pa, peak of the curve (the per-step peak when given)
    double record_strength = 0.0;  // Pa, the largest record after arm_strain (<= strength)
    double strain_at_peak = 0.0;
    std::size_t peak_record = 0;
    bool failed = false;  // the curve dropped final_drop below its peak after it
    double failure_strain = std::numeric_limits<double>::quiet_NaN();
    std::size_t failure_record = 0;
    double modulus = std::numeric_limits<double>::quiet_NaN();  // Pa
    double poisson_ratio = std::numeric_limits<double>::quiet_NaN();
    protocol::LinearFit fit;
    protocol::WindowSelection window;
};

// The largest stress at any step of a stage: protocol::StageResult's step_peak_*.
struct StepPeak {
    double stress = -std::numeric_limits<double>::infinity();
    double step = 0.0;  // as the table's "step" column
    double strain = 0.0;
};

inline CurveMetrics curve_metrics(const protocol::RecordTable& t, const CurveColumns& c, double final_drop,
                                  const protocol::ElasticWindow& window, double quasi_static_threshold,
                                  double arm_strain = 0.0, const StepPeak* step_peak = nullptr) {
    require_in_range("final_drop", final_drop, 1e-3, 0.999);
    protocol::validate(window, "curve");
    CurveMetrics m;
    if (t.empty()) return m;
    const auto ke = t.index(c.strain), ks = t.index(c.stress);
    auto stress = [&](std::size_t i) { return t.row(i)[ks]; };
    // Records before arm_strain (the boundary's start-up spike) cannot be the peak.
    bool any = false;
    for (std::size_t i = 0; i < t.size(); ++i)
        if (t.row(i)[ke] >= arm_strain && (!any || stress(i) > m.strength)) m.strength = stress(i), m.peak_record = i, any = true;
    m.strain_at_peak = t.row(m.peak_record)[ke];
    m.record_strength = m.strength;
    // The modulus window from the records' own peak (as before the per-step peak existed).
    protocol::ElasticWindow w = window;
    w.basis = protocol::ElasticWindowBasis::peak_stress;
    m.window = protocol::select_window(t, 0, m.peak_record, c.modulus_strain, c.stress, "kinetic_over_strain", w,
                                       protocol::StopReason::post_peak, quasi_static_threshold);
    m.fit = protocol::fit_columns(t, m.window.rows, c.modulus_strain, c.stress);
    m.modulus = m.fit.slope;
    if (!c.lateral_strain.empty())
        m.poisson_ratio = -protocol::fit_columns(t, m.window.rows, c.modulus_strain, c.lateral_strain).slope;
    if (step_peak != nullptr && step_peak->stress > m.strength) {
        const auto kt = t.index("step");
        for (std::size_t i = 0; i < t.size() && t.row(i)[kt] <= step_peak->step; ++i)
            if (t.row(i)[ke] >= arm_strain) m.peak_record = i;
        m.strength = step_peak->stress, m.strain_at_peak = step_peak->strain;
    }
    for (std::size_t i = m.peak_record + 1; i < t.size(); ++i)
        if (stress(i) < (1.0 - final_drop) * m.strength) {
            m.failed = true, m.failure_record = i, m.failure_strain = t.row(i)[ke];
            break;
        }
    return m;
}

}  // namespace crackle::experiment
