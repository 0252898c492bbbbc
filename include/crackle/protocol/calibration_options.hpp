#pragma once
// What a calibration is asked (CalibrationOptions) and what it returns (CalibrationResult, one
// Evaluation per test, CalibrationError when a stage misses its target), and the sample it
// loads; protocol/calibration.hpp runs the stages.
#include "crackle/core/error.hpp"
#include "crackle/protocol/calibration_sample.hpp"
#include "crackle/protocol/calibration_targets.hpp"
#include "crackle/specimen/spatial_order.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::protocol {

enum class CalibrationStage { poisson, modulus, strength };
inline const char* to_string(CalibrationStage s) {
    switch (s) {
        case CalibrationStage::poisson: return "nu";
        case CalibrationStage::modulus: return "E";
        case CalibrationStage::strength: return "strength";
    }
    return "?";
}

struct CalibrationOptions {
    Targets targets = matrix_targets();
    double tolerance = 0.005;     // relative, on ν and on E (the aim is 1 %)
    double alpha_lo = 2.0, alpha_hi = 4.0;     // first bracket of α
    double alpha_min = 1.0, alpha_max = 64.0;  // limits of the outward search
    double initial_modulus = 0.0;  // first E_c; 0: the target E
    double friction = 0.5;
    int max_evaluations = 12;      // of ν(α)
    int max_rescales = 3;          // E rescale + verify rounds
    // The tangent alone (no zero-strain probe): E, nu and C66 need no secants.
    HomogeneousStrainOptions probe{.strain = 1e-5, .relax_ratio = 1e-6, .reference_probe = false};
    double probe_dt_factor = 2.0;   // dt / critical step of the probes (density scaling above 1)
    double installed_stress = 1e6;  // Pa, sigma_0 on the packing's walls before bonding; 0: as packed
    // Bond pairs with gap < this x the smaller radius (specimen::BondingSpec::gap_ratio): the
    // specimens the parameters are for must be bonded alike (make_rve: 0.01).
    double bond_gap_ratio = 0.01;
    bool comparison_tests = true;  // direct shear and the platen test below (compared only: off, G is
                                   // the probe's C66 alone; they cost most of a large sample's calibration)
    LoadSettings elastic{};        // the platen test of the calibrated parameters (compared only)
    LoadSettings shear{};
    LoadSettings strength{0.0, 3e-4, 0.15, 2.0, 0.8, 0.1, 0.5};
    // The first strength run is at σ̄c = target / expected_strength_ratio: a run within the
    // tolerance of the target is the calibration, so a good guess ends the stage after one run.
    // 0: the ratio measured at this bond_gap_ratio (expected_strength_ratio_for, below).
    // first_bond_strength > 0 overrides both.
    double expected_strength_ratio = 0.0;
    double first_bond_strength = 0.0;  // σ̄c of the first strength run; 0: from expected_strength_ratio
    // When the first run misses, σ̄c* is predicted by the line through it whose intercept is
    // strength_intercept_share x the target (Y(σ̄c) does not pass through the origin: friction
    // carries load after bonds break). Measured shares (lines through the runs of one calibration):
    // 0.041 on the 63 um matrix sample (seed 1, curve order), 0.072 on the 10 um regression
    // sample; 0 gives the prediction through the origin. With 0.06 a run at 72 MPa predicts σ̄c*
    // 0.7 % high and 2.3 % low on those two samples (through the origin: 1.4 % and 15 % low).
    double strength_intercept_share = 0.06;
    // x that prediction, run side by side: a run within the tolerance is the result, else they
    // and the first run are fitted by a line and its root verified.
    std::vector<double> strength_factors{0.98, 1.02};
    double strength_tolerance = 0.02;  // relative, on the verified strength
    int max_strength_iterations = 2;   // extra fit + verify rounds
    double damping = 0.7;
    int threads = 1;               // in all: tests side by side share them (concurrent_tests)
    // Tests that do not depend on each other's results run this many at a time, each on an
    // equal share of `threads` (core/task_pool.hpp): the probes of each elastic evaluation;
    // the first strength run, direct shear and the platen test; the strength_factors runs. The
    // results and the evaluations' order do not depend on it (each test is its own model).
    int concurrent_tests = 1;
    // The sample's particles renumbered along a space-filling curve before sigma_0 is installed
    // (specimen/spatial_order.hpp): the same discs, 1.25x faster steps on one thread and 2.6x
    // on two on the 63 um sample; off reproduces calibrations made before it (last bits).
    bool spatial_order = true;
    std::function<void(std::string_view)> log{};  // one line per test; empty: silent; called from one thread at a time
    std::filesystem::path run_dir{};  // CSV of every run here when set
};

struct Evaluation {  // one test
    CalibrationStage stage;
    specimen::BondedMaterial material;
    // Strength stage: the compression test (records dropped; on disk via run_dir). Elastic
    // stages: a probe; youngs_modulus, poisson_ratio, steps, wall_seconds are the probe's.
    CompressionResult result;
};

struct CalibrationResult {
    specimen::BondedMaterial material;  // calibrated (tied: one modulus, ratio and strength)
    double E = NAN, nu = NAN, G = NAN, strength = NAN;  // of the calibrated parameters; E, nu by the probe,
                                                        // G by direct shear
    double G_probe = NAN;        // C66 of the probe at the calibrated parameters
    double G_isotropic = NAN;    // E / (2 (1 + nu)) of the probe's E and nu
    CompressionResult platen;    // platen test at o.elastic, calibrated parameters (records dropped)
    TangentStiffness tangent;    // of the calibrated parameters (the mean over the samples)
    std::vector<ElasticProbe> per_sample;  // the calibrated parameters on each sample (realisation)
    bool elastic_converged = false;  // E and nu both within the tolerance
    bool strength_calibrated = false;  // the verified strength within strength_tolerance
    LinearFit strength_line;  // peak stress against bond strength
    double cohesion = NAN;    // Eq 25 of the strength target
    bool spatial_order = false;  // the sample renumbered along a space-filling curve (CalibrationOptions)
    double bond_gap_ratio = 0.01;  // the samples' bonding rule (CalibrationOptions): the RVE must bond alike
    std::vector<Evaluation> evaluations;
    ShearResult shear;
    bool all_quasi_static = true;
    std::vector<std::string> warnings;  // what the caller should show; never fatal
    double wall_seconds = 0.0;
    std::size_t particles = 0, bonds = 0, rattlers = 0;
    specimen::StressInstallReport installed;  // sigma_0 on the sample's packing walls
    Targets targets;
};

// A stage missed its target: the message says which and by how much; result() holds every
// evaluation so far, for the caller's diagnostics.
class CalibrationError : public std::runtime_error {
public:
    CalibrationError(const std::string& what, CalibrationResult r) : std::runtime_error(what), result_(std::move(r)) {}
    const CalibrationResult& result() const { return result_; }

private:
    CalibrationResult result_;
};

// Y_mc / σ̄c of the 63 um matrix sample (seed 1) calibrated to 120 MPa: bonded at 0.01 r 1.212
// (placement order) and 1.249 (curve order), where 1.23 lands both within 2 %; bonded at 0.05 r
// 1.601 (placement order, data/parameters: 118.2 MPa at 73.85). Linear in the gap ratio between
// the two, constant outside: a first guess, which the strength chain corrects when it misses.
// The guess matters for the cost: at 0.05 r, 1.23 took five strength runs where 1.60 needs one.
inline double expected_strength_ratio_for(double bond_gap_ratio) {
    constexpr double narrow_gap = 0.01, narrow_ratio = 1.23, wide_gap = 0.05, wide_ratio = 1.60;
    const double t = std::clamp((bond_gap_ratio - narrow_gap) / (wide_gap - narrow_gap), 0.0, 1.0);
    return narrow_ratio + t * (wide_ratio - narrow_ratio);
}

inline void check(const CalibrationOptions& o) {
    require_positive("target E (Pa)", o.targets.youngs_modulus);
    require_in_range("target nu", o.targets.poisson_ratio, 1e-3, 0.999);
    require_in_range("calibration tolerance", o.tolerance, 1e-6, 0.2);
    require_in_range("calibration strength_tolerance", o.strength_tolerance, 1e-6, 0.5);
    if (o.expected_strength_ratio != 0.0)  // 0: from the gap; else a ratio a strength run could give
        require_in_range("calibration expected_strength_ratio (0: from the gap)", o.expected_strength_ratio,
                         0.01, 100.0);
    require_in_range("calibration strength_intercept_share", o.strength_intercept_share, 0.0, 0.5);
    for (const double f : o.strength_factors) require_positive("calibration strength_factors", f);
    require_non_negative("calibration first_bond_strength (Pa)", o.first_bond_strength);
    require_non_negative("calibration installed_stress (Pa)", o.installed_stress);
    require_in_range("calibration bond_gap_ratio", o.bond_gap_ratio, 0.0, 1.0);
    if (o.threads < 1) throw_invalid("calibration threads", o.threads, "must be >= 1");
    if (o.concurrent_tests < 1) throw_invalid("calibration concurrent_tests", o.concurrent_tests, "must be >= 1");
    if (!(0.0 < o.alpha_min && o.alpha_min <= o.alpha_lo && o.alpha_lo < o.alpha_hi && o.alpha_hi <= o.alpha_max))
        throw InvalidArgument(fmt::format("calibration: need 0 < alpha_min <= alpha_lo < alpha_hi <= alpha_max, got "
                                          "{} {} {} {}", o.alpha_min, o.alpha_lo, o.alpha_hi, o.alpha_max));
}

// The calibration's first material (E_c, alpha 5), the one sigma_0 is installed in: the sample
// belongs to the packing, not to the material later probed on it, so probing the calibrated
// parameters on the calibration's own seed reproduces its E and nu (a check on other seeds
// then measures the spread over realisations, not the install material's 3 % on nu).
inline specimen::BondedMaterial first_material(const CalibrationOptions& o, double density) {
    return specimen::BondedMaterial::tied(o.initial_modulus > 0.0 ? o.initial_modulus : o.targets.youngs_modulus, 5.0,
                                          INFINITY, o.friction, density);
}
inline CalibrationSample calibration_sample(const specimen::Packing& packed, double density, const CalibrationOptions& o) {
    auto bonding = calibration_bonding(o.threads, o.damping);
    bonding.installed.target = o.installed_stress;
    bonding.gap_ratio = o.bond_gap_ratio;
    auto s = make_calibration_sample(o.spatial_order ? specimen::spatially_ordered(packed) : packed, bonding,
                                     first_material(o, density));
    s.run_dir = o.run_dir;
    return s;
}

}  // namespace crackle::protocol
