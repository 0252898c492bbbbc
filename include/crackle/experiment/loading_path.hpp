#pragma once
// A loading path of an RVE as a value: the boundary it needs and a list of stages, each a
// drive with what it holds and a stop rule. run_loading_path (biaxial.hpp) runs any path; the
// paper's paths (C1-C3, paths A and B, proportional loading) are functions returning one
// (biaxial_paths.hpp). A new path is a new function; the runner does not change.
//
//   LoadingPath p{.name = "tension_then_shear", .stages = {...}};
//   auto r = experiment::run_loading_path(rve.model, p, options);
//
// The boundary: the left and right edge particles always (protocol::Edges: their columns are
// on every record, sigma22 and tau23 read from them), and two platens along x when the path
// compresses between platens (sigma22 is then the platens' stress). A stage:
//  - drive: what it brings up to the loading speed (soft-started over soft_start_transits); the
//    drive of an earlier stage keeps its speed unless the stage holds it;
//  - what it holds: each edge particle's shear force as it is (hold_shear_force), the edges'
//    normal while they shear (EdgeNormal), the stress ratio on a ray (a servo on the axis not
//    driven);
//  - watch: the strain and stress its stop rule reads, and the last stage's strength is the
//    peak of;
//  - until: a stress target, the arming strain (the start-up wave must not trip the drop
//    rule), or final failure (the drop after the peak, or the strain cap).
#include "crackle/experiment/biaxial_options.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace crackle::experiment {

// What a stage brings up to the loading speed v.
enum class Drive : std::uint8_t {
    none,         // nothing new: the drives already moving keep moving
    edge_shear,   // right edge +v, left edge -v along y
    edge_normal,  // the edges apart at sign x v along x (sign < 0: together)
    platens,      // the platens toward each other at v
};

// The edges' normal while a stage shears them (paper 4.3: left free, the edge couple turns the RVE).
enum class EdgeNormal : std::uint8_t {
    as_is,        // whatever drives it already (or free)
    fixed,        // driven at 0
    zero_stress,  // driven at the speed that keeps sigma22 at 0 (NormalServo: pure shear)
};

// A servo that keeps the stress point on the ray tau23 = ratio x |sigma22|.
enum class RayServo : std::uint8_t {
    none,
    shear_follows,   // the normal is driven; the edge shear follows (RatioServo)
    normal_follows,  // the shear is driven; the edge normal follows (RayNormalServo)
};

// The strain and stress a stage watches. sign: of the edge normal (-1: compression rises).
struct Watch {
    enum class On : std::uint8_t { edge_normal, edge_shear, platens } on = On::edge_normal;
    double sign = 1.0;
};

enum class Until : std::uint8_t {
    stress,   // the watched stress reaches `target` (Pa); a preload
    armed,    // arm_transits of the load (or a quarter of max_strain): then the drop rule is armed
    failure,  // the drop after the peak (final_drop), or max_strain
};

struct PathStage {
    std::string name{};
    Drive drive = Drive::none;
    EdgeNormal edge_normal = EdgeNormal::as_is;  // while a drive of this stage shears the edges
    bool hold_shear_force = false;  // each edge particle's shear force held as it is when the stage begins
    RayServo ray = RayServo::none;  // started when the stage begins
    // Strains of this stage and the ones after it count from its start (a new load).
    bool new_load = false;
    Watch watch{};
    Until until = Until::failure;
    double target = std::numeric_limits<double>::infinity();  // Until::stress: Pa
    double strain_cap = std::numeric_limits<double>::infinity();  // Until::stress: give up at this strain
};

// The quantity a path holds while the last load rises, checked at the peak against its target.
struct Held {
    enum class What : std::uint8_t { nothing, tau23, compression, ratio } what = What::nothing;
    double target = 0.0;  // Pa, or tau23 / |sigma22|
};

// Platens along x: none (the edges carry sigma22), at the loading speed, or servo-held at a stress.
enum class PlatensOnX : std::uint8_t { none, constant_speed, servo };

struct LoadingPath {
    std::string name{};                 // the label by default; start states of another path are refused
    PlatensOnX platens = PlatensOnX::none;  // servo: held at sigma22 = -platen_target
    double platen_target = 0.0;         // Pa, compression > 0
    double ratio = 0.0;                 // tau23 / |sigma22| of the ray servo (its sign: the normal's side)
    std::vector<PathStage> stages{};    // the last two: the last load's arming and its run to failure
    Held held{};
    // Reaching max_strain without the drop still counts as complete (a lower-bound strength):
    // under held compression friction on closed cracks can keep the shear rising.
    bool strain_cap_is_strength = false;
    double max_strain = 0.03;           // of the last load, when the options leave it 0
    double target = 0.0;                // the number a resume must find again (BiaxialTest::target)
    int post_peak_records = 3;          // records below the drop in a row that end the last stage
};

}  // namespace crackle::experiment
