#pragma once
// What a biaxial test of a fibre RVE is asked and what it returns (paper 5.1, Fig 17), for
// run_biaxial_test (biaxial.hpp). The sigma22 axis is x (the left and right edges carry both
// loads), tension positive; tau23 is the edge shear stress (along y on those edges).
//
// Paths, and the strength each reports (the peak of the stress increased in the last stage,
// watched at every step, not only at records; the other component as it was at the last
// record up to the peak; final failure: (1 - final_drop) x peak):
//   tension (C1)      edges pulled apart along x, shear direction free      peak sigma22 > 0
//   shear (C2)        edges driven along y, their normal motion fixed       peak tau23 (sigma22: the reaction)
//   compression (C3)  two frictionless platens along x at constant speed    peak |sigma22|, sigma22 < 0
//   path_a            shear to tau23 = target as C2, then each edge particle's shear force held
//                     and the edges pulled apart along x                   peak sigma22, tau23 held
//   path_b            servo platens along x to sigma22 = -target, held by the servo, then
//                     edge shear                                           peak tau23, sigma22 held
//   proportional      on the ray tau23 = |target| x |sigma22|, tension (target > 0) or compression
//                     (< 0) along x; one stress is driven, the other servoed to follow it
//                     (ProportionalDrive): normal driven                  peak |sigma22|, its tau23
//                                          shear driven                   peak tau23, its sigma22
#include "crackle/core/error.hpp"
#include "crackle/damage.hpp"
#include "crackle/experiment/rve_test_run.hpp"
#include "crackle/measure/crack_angle.hpp"
#include "crackle/protocol/load_test.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::experiment {

enum class BiaxialPath : std::uint8_t { tension, shear, compression, path_a, path_b, proportional };

// Proportional loading: which stress the edges drive at the loading speed; a servo makes the
// other follow the ray. The driven one must be the one that fails: a servoed stress that cannot
// rise any more (the shear, near a shear failure under compression) lets the driven one run on
// past the point, off the ray (30 um RVE #1, ratio -0.684 with the normal driven: the peak on
// ratio 0.40). automatic: the shear on the compression side (compression can always follow a
// rising shear) and on shear-dominated tension rays (tau23 > sigma22), the normal on the others.
// On the test lattice (Yt 32.6, St 13.2 MPa, 2e-4 per transit) the ratio at the peak missed its
// target by, normal / shear driven: 0.5: 4.5 / 9.8 %, 1: 4.3 / 25 %, 2: 13 / 4.2 %, 4: 44 / 18 %
// (near the shear axis neither holds it there within 10 %), -1.5: 44 / 6 %.
enum class ProportionalDrive : std::uint8_t { automatic, normal, shear };

constexpr const char* to_string(ProportionalDrive d) {
    return d == ProportionalDrive::normal ? "normal" : d == ProportionalDrive::shear ? "shear" : "automatic";
}

inline ProportionalDrive parse_proportional_drive(std::string_view s) {
    for (auto d : {ProportionalDrive::automatic, ProportionalDrive::normal, ProportionalDrive::shear})
        if (s == to_string(d)) return d;
    throw InvalidArgument(fmt::format("unknown proportional drive '{}' (automatic, normal, shear)", s));
}

// The drive a proportional test at `ratio` (BiaxialTest::target) uses.
constexpr ProportionalDrive resolved_drive(ProportionalDrive d, double ratio) {
    if (d != ProportionalDrive::automatic) return d;
    return ratio < 0.0 || ratio > 1.0 ? ProportionalDrive::shear : ProportionalDrive::normal;
}

constexpr const char* to_string(BiaxialPath p) {
    switch (p) {
        case BiaxialPath::tension: return "tension";
        case BiaxialPath::shear: return "shear";
        case BiaxialPath::compression: return "compression";
        case BiaxialPath::path_a: return "path_a";
        case BiaxialPath::path_b: return "path_b";
        case BiaxialPath::proportional: return "proportional";
    }
    return "?";
}

// Which stress the strength is the peak of (a proportional test's: its driven stress, on the ray).
constexpr const char* strength_kind(BiaxialPath p, ProportionalDrive drive = ProportionalDrive::normal) {
    if (p == BiaxialPath::proportional && drive == ProportionalDrive::shear) return "tau23_on_ray";
    switch (p) {
        case BiaxialPath::tension:
        case BiaxialPath::path_a: return "sigma22_tension";
        case BiaxialPath::shear:
        case BiaxialPath::path_b: return "tau23";
        case BiaxialPath::compression: return "sigma22_compression";
        case BiaxialPath::proportional: return "sigma22_on_ray";
    }
    return "?";
}

// How the last stage ended. final_drop: the stress fell `final_drop` below its peak (paper 5.1).
// strain_cap: a path_b case (or a shear-driven proportional one) reached max_strain still standing. Under held compression, friction
// on the closed cracks can keep the shear stress rising with no peak. The strength is then the
// largest stress up to the cap: a lower bound, flagged in every table and plot.
enum class StrengthEnd : std::uint8_t { final_drop, strain_cap };

constexpr const char* to_string(StrengthEnd e) { return e == StrengthEnd::strain_cap ? "strain_cap" : "final_drop"; }

inline BiaxialPath parse_biaxial_path(std::string_view s) {
    for (auto p : {BiaxialPath::tension, BiaxialPath::shear, BiaxialPath::compression, BiaxialPath::path_a,
                   BiaxialPath::path_b, BiaxialPath::proportional})
        if (s == to_string(p)) return p;
    throw InvalidArgument(fmt::format("unknown biaxial path '{}' (tension, shear, compression, path_a, path_b, "
                                      "proportional)", s));
}

struct BiaxialTest {
    BiaxialPath path = BiaxialPath::tension;
    // path_a: tau23 to reach and hold (Pa, > 0); path_b: compression to reach and hold (Pa, > 0,
    // sigma22 = -target); proportional: tau23 / |sigma22| (> 0 tension side, < 0 compression side).
    double target = 0.0;
    double strain_per_transit = 1e-4;  // loading rate: strain per elastic wave transit of the RVE
    double wave_modulus = 16e9;        // Pa, E of the wave speed c = sqrt(E / rho) (about the lamina's E2)
    double dt_factor = 1.0;            // dt = dt_factor x critical (density scaling above 0.8)
    double damping = 0.7;              // local damping alpha
    double final_drop = 0.2;           // final failure this far below the peak [paper 5.1]
    // Of the last stage; 0: 0.03 tension, path_a and proportional, 0.06 compression, 0.08 shear,
    // 0.03 path_b (its strain cap, see StrengthEnd; more than twice the peak strain of the 63 um
    // path-B cases that did drop). Reached without the drop, only path_b and a shear-driven
    // proportional test (compression rising with the shear, as path B's held one) are complete.
    double max_strain = 0.0;
    double soft_start_transits = 2.0;  // each drive reaches its speed linearly over this many transits
    double arm_transits = 5.0;         // the drop rule is armed after this many transits of the last load
    double servo_alpha = 0.5;          // path_b and proportional: relaxation factor of the servo
    double servo_speed_factor = 2.0;   // the servo's speed cap, x the loading speed
    // proportional: the ratio servo's cap, x the loading speed. The edge shear must outrun the
    // normal load by about ratio x E2/G23 (30 um RVE #1 at ratio 0.68: 1.8x), and at 2x the
    // servo lagged there: the case peaked on ratio 0.18.
    double ratio_servo_speed_factor = 10.0;
    ProportionalDrive proportional_drive = ProportionalDrive::automatic;
    // path_a, path_b, proportional: the held quantity at the peak (tau23, sigma22, or the ratio
    // tau23/|sigma22|) within this fraction of its target, or the point is not on its path and
    // the run is incomplete.
    double held_tolerance = 0.1;
    // C2: the edges' normal servoed to sigma22 = 0 (pure shear, the C2 point on the tau23
    // axis); false: fixed, as the paper's boundary particles driven at a constant velocity
    // (the shear band's dilatancy then loads sigma22 in compression). Path A fixes it.
    bool pure_shear = true;
    double normal_servo_transits = 0.5;  // the normal servo's time constant in wave transits
    std::int64_t records = 500;        // records aimed at per stage (up to max_strain)
    double step_limit = 5e8;
    double band_width = 0.0;           // m, of the crack band; 0: two mean radii
    double relax_ratio = 1e-3;         // unbalanced-force ratio after the packing walls are removed
    long relax_max_steps = 20000;
    std::filesystem::path csv{};       // the record table as it is written
    std::string label{};               // default: the path's name
    protocol::ProgressCallback on_progress{};
    protocol::CheckpointOptions checkpoint{};  // as the transverse test's (experiment/start_state.hpp)
};

// The options any loading path runs with (rate, time step, servos, records); validate() adds
// what the named path asks of its target.
inline void validate_loading(const BiaxialTest& t) {
    require_positive("strain_per_transit", t.strain_per_transit);
    require_positive("wave_modulus (Pa)", t.wave_modulus);
    require_in_range("dt_factor", t.dt_factor, 1e-3, 10.0);
    require_in_range("damping", t.damping, 0.0, 1.0);
    require_in_range("final_drop", t.final_drop, 1e-3, 0.999);
    require_non_negative("max_strain", t.max_strain);
    require_non_negative("soft_start_transits", t.soft_start_transits);
    require_non_negative("arm_transits", t.arm_transits);
    require_positive("normal_servo_transits", t.normal_servo_transits);
    require_in_range("servo_alpha", t.servo_alpha, 1e-6, 1.0);
    require_in_range("servo_speed_factor", t.servo_speed_factor, 1.0, 1e3);
    require_in_range("ratio_servo_speed_factor", t.ratio_servo_speed_factor, 1.0, 1e3);
    require_in_range("held_tolerance", t.held_tolerance, 1e-6, 1.0);
    if (t.records < 10) throw_invalid("records", static_cast<double>(t.records), "must be >= 10");
    require_positive("step_limit", t.step_limit);
    require_non_negative("band_width (m)", t.band_width);
    require_positive("relax_ratio", t.relax_ratio);
}

inline void validate(const BiaxialTest& t) {
    using enum BiaxialPath;
    require_finite("biaxial target", t.target);
    if ((t.path == path_a || t.path == path_b) && !(t.target > 0.0))
        throw_invalid(t.path == path_a ? "path_a target tau23 (Pa)" : "path_b target compression (Pa)", t.target,
                      "must be > 0");
    if (t.path == proportional && t.target == 0.0)
        throw_invalid("proportional target tau23/|sigma22|", t.target, "must be non-zero (use tension or compression)");
    validate_loading(t);
}

struct Stress22 {
    double sigma22 = 0.0;  // Pa, tension positive
    double tau23 = 0.0;    // Pa
};

// The held component over the last stage up to the peak (path_a: the pairs' reaction to the
// held shear force; path_b: the servo's stress; proportional: tau23 / |sigma22| once |sigma22|
// passed 10 % of its peak). Empty (count 0) for the uniaxial paths.
struct HeldBand {
    double target = 0.0, at_start = 0.0, min = 0.0, max = 0.0;
    std::size_t records = 0;
    double worst_relative() const {
        if (records == 0 || target == 0.0) return 0.0;
        return std::max(std::abs(min / target - 1.0), std::abs(max / target - 1.0));
    }
};

// The shared numbers (records, warnings, damage counts since loading began, the release, the
// rate and the time step, the peak's step): RveTestRun (rve_test_run.hpp).
struct BiaxialResult : RveTestRun {
    std::string name;               // of the path run (LoadingPath::name)
    BiaxialPath path = BiaxialPath::tension;  // run_biaxial_test: the path named
    ProportionalDrive drive = ProportionalDrive::normal;  // proportional: the one it used (never automatic)
    std::vector<protocol::StageResult> stages;  // records: sigma22_Pa, tau23_Pa on every one
    Stress22 peak;            // the stress state at the strength (peak of the last stage)
    double strength = 0.0;    // Pa, the peak itself (|sigma22| or tau23, see strength_kind)
    double record_strength = 0.0;  // Pa, the largest of the same stress on a record (<= strength)
    double strain_at_peak = 0.0, failure_strain = std::numeric_limits<double>::quiet_NaN();
    HeldBand held;
    bool failed = false;          // final failure reached in the last stage
    StrengthEnd end = StrengthEnd::final_drop;  // strain_cap: path_b, not failed, strength a lower bound
    bool preload_reached = true;  // path_a / path_b: the first stage reached its target
    bool complete = false;        // preload reached and failed (path_b: or reached its strain cap), on its path
    double held_error_at_peak = 0.0;  // path_a, path_b, proportional: |held at the peak / target - 1|
    measure::CrackAngleResult band;  // crack events up to final failure, angles from +x (the sigma22 axis)
    std::size_t band_events = 0;
};

}  // namespace crackle::experiment
