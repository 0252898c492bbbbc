#pragma once
// What the engine hands a pair law, and what the law hands back.
// The engine computes geometry once per pair; the law turns it into force.
#include "crackle/core/vector.hpp"

#include <cstdint>

namespace crackle {

// Where a law's pairs come from.
enum class PairSource : std::uint8_t {
    bonds,     // created explicitly (specimen bonding); live until the law breaks them
    contacts,  // found by neighbour search; a pair exists while the particles are near
};

// What happened to a pair in this step. Anything but `none` becomes an event.
enum class PairOutcome : std::uint8_t {
    none = 0,
    yielded,        // reached its strength and began to soften (contact-softening laws)
    broke_tension,  // removed: tensile stress reached its strength
    broke_shear,    // removed: shear stress reached its strength
    failed,         // removed: fully softened (no strength left)
};

constexpr bool removes_pair(PairOutcome o) {
    return o == PairOutcome::broke_tension || o == PairOutcome::broke_shear || o == PairOutcome::failed;
}

constexpr const char* to_string(PairOutcome o) {
    switch (o) {
        case PairOutcome::none: return "none";
        case PairOutcome::yielded: return "yielded";
        case PairOutcome::broke_tension: return "tension";
        case PairOutcome::broke_shear: return "shear";
        case PairOutcome::failed: return "failed";
    }
    return "?";
}

// Kinematics of one pair, particle i -> particle j, at the current step.
template <int D>
struct PairGeometry {
    Vec<D> normal;             // unit vector from i to j
    double distance;           // |x_j - x_i|
    double gap;                // distance - (r_i + r_j); negative means overlap
    double radius_i;
    double radius_j;
    Vec<D> relative_velocity;  // velocity of j's surface point relative to i's, at the contact point
    Spin<D> relative_spin;     // spin_j - spin_i
    double dt;
};

// What a law hands back. Forces act at the contact point (midway through the gap);
// the engine adds the lever-arm torques, so `moment_*` holds only pure couples
// (a parallel bond's bending moment, for example).
template <int D>
struct PairResult {
    Vec<D> force_on_j = Vec<D>::Zero();  // the force on i is its negative
    Spin<D> moment_on_i = zero_spin<D>();
    Spin<D> moment_on_j = zero_spin<D>();
    PairOutcome outcome = PairOutcome::none;
};

// What a law needs to know when a pair is created.
struct PairContext {
    double radius_i;
    double radius_j;
    double distance;        // centre distance at creation
    std::uint16_t phase_i;  // material/phase ids
    std::uint16_t phase_j;
};

// Stiffness a pair adds to each of its particles, for the critical time step (Eq 27).
// The engine turns it into k_tran = normal + shear and k_rot = shear r^2 + bending,
// with r the particle's own lever arm.
struct PairStiffness {
    double normal = 0.0;   // N/m
    double shear = 0.0;    // N/m
    double bending = 0.0;  // N m / rad, pure couple stiffness
};

// Unit tangent in 2D: normal rotated by +90 degrees. The scalar shear force along it
// turns with the pair automatically, which is why 2D laws keep shear as a scalar.
inline Vec<2> tangent_of(const Vec<2>& n) { return {-n.y(), n.x()}; }

}  // namespace crackle
