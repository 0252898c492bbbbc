#pragma once
// The RVE's edge loadings (paper 4.3, 5.1; Fig 17), 2D: the particles of the left and right
// edges (any part of the disc within boundary_layer, default one largest diameter, of the
// discs' bounding box) are the boundary. Each direction of their motion is controlled on its
// own: driven at a constant velocity (the dof is fixed), held at a constant force (free, with
// an external force), or free. Rotation of the edge particles is fixed while any of their
// directions is driven.
//
//   EdgeShear:   drive_shear(v)  - right edge +v, left edge -v along y; the normal direction
//                is left as it is. Pure edge shear needs drive_normal(0) too (paper 4.3): with x
//                free and nothing else holding the block it takes the shear as a rigid rotation
//                (a fibre-free RVE read G 0.20 GPa for 1.56). Not the default: biaxial path B
//                shears with x free on purpose, its platens carrying the edge couple.
//   EdgeNormal:  drive_normal(v) - right edge +v, left edge -v along x (v > 0 tension, < 0 compression)
//   HeldBoundaryForces: hold_shear() / hold_normal() - each edge particle's drive along that
//                direction is replaced by the force it carried at that moment, held constant.
//                A held particle that touches nothing any more (every pair broken: no pair
//                or wall force on it) has its held force dropped for good: it can no longer
//                pass that force to the specimen, only fly off with it (dropped_holds()).
//   proportional: drive_shear(vt) and drive_normal(vn) together (fixed ratio vt / vn)
//
// Stress is the force the boundary applies on the edge particles over the edge length L
// (disc extent in y x unit thickness), averaged over the two edges: along a driven direction
// it is the reaction -(pair + wall force), along a held one the held external force.
// Engineering strain is the relative displacement of the two edges' mean centres over their
// initial separation (exact for an affine field). Tension positive.
//
// Columns: edge_shear_strain, edge_shear_stress_Pa, edge_shear_reaction_Pa, edge_normal_strain,
// edge_normal_stress_Pa, edge_normal_reaction_Pa (reaction: from the pair forces, whatever the
// control; it equals the stress in equilibrium and shows how well a held force is carried).
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/protocol/load_test.hpp"
#include "crackle/storage/soa_particles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace crackle::protocol {

enum class EdgeControl : std::uint8_t { free, velocity, force };

template <class M>
class Edges : public Loading<M> {
public:
    static_assert(M::dim == 2, "Edges: the edge loadings are written for 2D");
    static constexpr int normal_axis = 0, shear_axis = 1;

    explicit Edges(M& model, double boundary_layer = 0.0) : model_(model) {
        require_non_negative("edge boundary_layer (m)", boundary_layer);
        const auto& p = model_.particles();
        if (p.size() < 4) throw InvalidArgument(fmt::format("Edges: the model holds {} particles", p.size()));
        Vec<2> lo = Vec<2>::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
        double rmax = 0.0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            lo = lo.cwiseMin((p.position[i].array() - p.radius[i]).matrix());
            hi = hi.cwiseMax((p.position[i].array() + p.radius[i]).matrix());
            rmax = std::max(rmax, p.radius[i]);
        }
        // A disc that reaches exactly to the layer's inner line is out, on both sides alike
        // (without the margin rounding puts it in on one side of a lattice and not the other).
        const double layer = (boundary_layer > 0.0 ? boundary_layer : 2.0 * rmax) * (1.0 - 1e-9);
        for (std::uint32_t i = 0; i < p.size(); ++i) {
            const bool l = p.position[i].x() - p.radius[i] < lo.x() + layer;
            const bool r = p.position[i].x() + p.radius[i] > hi.x() - layer;
            if (l && r)
                throw InvalidArgument(fmt::format("Edges: particle {} lies in both edge layers (specimen {} m wide, "
                                                  "layer {} m); lower boundary_layer", i, hi.x() - lo.x(), layer));
            if (l) left_.push_back(i);
            if (r) right_.push_back(i);
        }
        length_ = (hi.y() - lo.y()) * Ball<2>::thickness;
        x0_left_ = mean(left_, p.position);
        x0_right_ = mean(right_, p.position);
        separation_ = x0_right_.x() - x0_left_.x();
        time0_ = model_.time();
    }

    const std::vector<std::uint32_t>& left() const { return left_; }
    const std::vector<std::uint32_t>& right() const { return right_; }
    double edge_length() const { return length_; }
    double separation() const { return separation_; }
    EdgeControl control(int axis) const { return control_[axis]; }
    double speed(int axis) const { return speed_[axis]; }  // m/s of a velocity-driven axis (0 otherwise)

    void drive_shear(double v) { drive(shear_axis, v); }
    void drive_normal(double v) { drive(normal_axis, v); }
    void hold_shear() { hold(shear_axis); }
    void hold_normal() { hold(normal_axis); }
    void release(int axis) { set(axis, EdgeControl::free, 0.0); }

    double shear_strain() const { return strain(shear_axis); }
    double normal_strain() const { return strain(normal_axis); }
    double shear_stress() const { return stress(shear_axis, false); }
    double normal_stress() const { return stress(normal_axis, false); }

    // sign = -1 turns a compression (normal_stress < 0) into a rising control quantity.
    Monitor shear_monitor() const { return monitor(shear_axis, 1.0); }
    Monitor normal_monitor(double sign = 1.0) const { return monitor(normal_axis, sign); }

    // Edge particles whose held force was dropped because they touch nothing (see the top).
    std::size_t dropped_holds() const { return dropped_; }

    // A pair-free particle has a force of exactly zero: no pair, contact or wall acts on it.
    void before_step(M&) override {
        if (control_[0] != EdgeControl::force && control_[1] != EdgeControl::force) return;
        auto& p = model_.particles();
        for (const auto* ids : {&left_, &right_})
            for (const auto i : *ids)
                if (p.force[i].isZero(0.0) && !p.external_force[i].isZero(0.0)) {
                    for (int axis = 0; axis < 2; ++axis)
                        if (control_[axis] == EdgeControl::force) p.external_force[i][axis] = 0.0;
                    ++dropped_;
                }
    }

    // For checkpoints: each direction's control and speed, and the holds dropped.
    struct SavedState {
        EdgeControl control[2];
        double speed[2];
        std::size_t dropped;
    };
    void save_state(io::ByteWriter& out) const override {
        out.put(SavedState{{control_[0], control_[1]}, {speed_[0], speed_[1]}, dropped_});
    }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        control_[0] = s.control[0], control_[1] = s.control[1];
        speed_[0] = s.speed[0], speed_[1] = s.speed[1];
        dropped_ = s.dropped;
    }

    void columns(const M&, RecordRow& row) const override {
        row.add("edge_shear_strain", strain(shear_axis));
        row.add("edge_shear_stress_Pa", stress(shear_axis, false));
        row.add("edge_shear_reaction_Pa", stress(shear_axis, true));
        row.add("edge_normal_strain", strain(normal_axis));
        row.add("edge_normal_stress_Pa", stress(normal_axis, false));
        row.add("edge_normal_reaction_Pa", stress(normal_axis, true));
    }

private:
    static Vec<2> mean(const std::vector<std::uint32_t>& ids, const std::vector<Vec<2>>& x) {
        Vec<2> s = Vec<2>::Zero();
        for (const auto i : ids) s += x[i];
        return s / static_cast<double>(ids.size());
    }

    void drive(int axis, double v) {
        require_finite(axis == shear_axis ? "edge shear velocity (m/s)" : "edge normal velocity (m/s)", v);
        set(axis, EdgeControl::velocity, v);
    }
    // The force each particle carries now along `axis`, then held.
    void hold(int axis) {
        if (control_[axis] != EdgeControl::velocity)
            throw InvalidArgument(fmt::format("Edges: hold along axis {} needs a driven direction to take the force from", axis));
        auto& p = model_.particles();
        for (const auto* ids : {&left_, &right_})
            for (const auto i : *ids) p.external_force[i][axis] = -p.force[i][axis];
        set(axis, EdgeControl::force, 0.0);
    }
    void set(int axis, EdgeControl c, double v) {
        auto& p = model_.particles();
        const std::uint8_t bit = axis == 0 ? fix_x : fix_y;
        for (const auto* ids : {&left_, &right_}) {
            const double sv = ids == &right_ ? v : -v;
            for (const auto i : *ids) {
                if (c == EdgeControl::velocity) {
                    p.fixity[i] |= bit;
                    p.velocity[i][axis] = sv;
                    p.external_force[i][axis] = 0.0;
                } else {
                    p.fixity[i] &= static_cast<std::uint8_t>(~bit);
                    if (c == EdgeControl::free) p.external_force[i][axis] = 0.0;
                }
            }
        }
        control_[axis] = c;
        speed_[axis] = c == EdgeControl::velocity ? v : 0.0;
        const bool driven = control_[0] == EdgeControl::velocity || control_[1] == EdgeControl::velocity;
        for (const auto* ids : {&left_, &right_})
            for (const auto i : *ids) {
                if (driven) p.fixity[i] |= fix_rotation;
                else p.fixity[i] &= static_cast<std::uint8_t>(~fix_rotation);
                if constexpr (M::has_rotation)
                    if (driven) p.spin[i] = 0.0;
            }
    }

    double strain(int axis) const {
        const auto& x = model_.particles().position;
        const double du = (mean(right_, x)[axis] - x0_right_[axis]) - (mean(left_, x)[axis] - x0_left_[axis]);
        return du / separation_;
    }
    double stress(int axis, bool reaction) const {
        const auto& p = model_.particles();
        auto applied = [&](std::uint32_t i) {
            return reaction || control_[axis] == EdgeControl::velocity ? -p.force[i][axis]
                                                                       : p.external_force[i][axis];
        };
        double fr = 0.0, fl = 0.0;
        for (const auto i : right_) fr += applied(i);
        for (const auto i : left_) fl += applied(i);
        return 0.5 * (fr - fl) / length_;
    }
    Monitor monitor(int axis, double sign) const {
        Monitor m;
        m.strain = [this, axis, sign] { return sign * strain(axis); };
        m.stress = [this, axis, sign] { return sign * stress(axis, false); };
        // Both edges move at the speed: the separation changes by 2 v per unit time.
        m.steps_to = [this, axis, sign](double target, double dt) {
            const double rate = sign * 2.0 * speed_[axis] / separation_;
            return rate > 0.0 ? target / (rate * dt) : std::numeric_limits<double>::infinity();
        };
        m.strain_column = axis == shear_axis ? "edge_shear_strain" : "edge_normal_strain";
        m.stress_column = axis == shear_axis ? "edge_shear_stress_Pa" : "edge_normal_stress_Pa";
        return m;
    }

    M& model_;
    std::vector<std::uint32_t> left_, right_;
    Vec<2> x0_left_ = Vec<2>::Zero(), x0_right_ = Vec<2>::Zero();
    double length_ = 0.0, separation_ = 0.0, time0_ = 0.0;
    EdgeControl control_[2] = {EdgeControl::free, EdgeControl::free};
    double speed_[2] = {0.0, 0.0};
    std::size_t dropped_ = 0;
};

}  // namespace crackle::protocol
