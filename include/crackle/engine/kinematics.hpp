#pragma once
// Raw views of the particle fields that pair geometry reads, and the geometry of one pair.
// The hot loops take one view before they start: through Eigen's packet stores (which may
// alias anything) the compiler would otherwise reload every vector's data pointer per pair.
#include "crackle/core/vector.hpp"
#include "crackle/law/pair_types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace crackle {

template <int D, bool Rotation>
struct Kinematics {
    const Vec<D>* __restrict x;
    const Vec<D>* __restrict v;
    const double* __restrict r;
    const Spin<D>* __restrict w;  // null without rotation

    // Centre distance, normal and gap: all a contact law needs to know that a pair is apart.
    struct Separation {
        Vec<D> normal;
        double distance;
        double gap;
    };
    [[gnu::always_inline]] Separation separation(std::uint32_t i, std::uint32_t j) const {
        Separation s;
        const Vec<D> dx = x[j] - x[i];
        const double d2 = dx.squaredNorm();
        if (d2 > 0.0) {
            const double inv = 1.0 / std::sqrt(d2);
            s.distance = d2 * inv;
            s.normal = dx * inv;
        } else {
            s.distance = 0.0;
            s.normal = Vec<D>::UnitX();
        }
        s.gap = s.distance - r[i] - r[j];
        return s;
    }

    PairGeometry<D> geometry(std::uint32_t i, std::uint32_t j, double dt) const {
        return geometry(i, j, dt, separation(i, j));
    }
    // The rest of the geometry from a separation already computed (the same numbers). Both are
    // forced inline: GCC's inliner otherwise outlines them from some pair loops as they grow.
    [[gnu::always_inline]] PairGeometry<D> geometry(std::uint32_t i, std::uint32_t j, double dt,
                                                    const Separation& s) const {
        PairGeometry<D> g;
        g.distance = s.distance;
        g.normal = s.normal;
        g.radius_i = r[i];
        g.radius_j = r[j];
        g.gap = s.gap;
        if constexpr (Rotation && D == 2) {
            // The general lines below written out in scalars, the same operations in the same
            // order (the same bits): through Eigen's two-lane packets GCC spent 3-5 % of a step's
            // instructions on shuffles here (docs/benchmarks.md, "The 2D pair geometry in scalars").
            const double li = g.radius_i + 0.5 * g.gap, lj = g.radius_j + 0.5 * g.gap;
            const double nx = s.normal.x(), ny = s.normal.y();
            const double wi = w[i], wj = w[j];
            const double sjx = -wj * (-lj * ny), sjy = wj * (-lj * nx);  // spin_velocity(w_j, -l_j n)
            const double six = -wi * (li * ny), siy = wi * (li * nx);    // spin_velocity(w_i, l_i n)
            const double dvx = v[j].x() - v[i].x(), dvy = v[j].y() - v[i].y();
            g.relative_velocity = Vec<D>(dvx + (sjx - six), dvy + (sjy - siy));
            g.relative_spin = wj - wi;
        } else if constexpr (Rotation) {
            g.relative_velocity = v[j] - v[i];
            const double li = g.radius_i + 0.5 * g.gap, lj = g.radius_j + 0.5 * g.gap;
            g.relative_velocity +=
                spin_velocity(w[j], (-lj * g.normal).eval()) - spin_velocity(w[i], (li * g.normal).eval());
            g.relative_spin = w[j] - w[i];
        } else {
            g.relative_velocity = v[j] - v[i];
            g.relative_spin = zero_spin<D>();
        }
        g.dt = dt;
        return g;
    }
};

template <class Particles>
Kinematics<Particles::dim, Particles::has_rotation> kinematics_of(const Particles& p) {
    const Spin<Particles::dim>* w = nullptr;
    if constexpr (Particles::has_rotation) w = p.spin.data();
    return {p.position.data(), p.velocity.data(), p.radius.data(), w};
}

// The torque array the force loops write, null without rotation.
template <class Particles>
Spin<Particles::dim>* torque_data(Particles& p) {
    if constexpr (Particles::has_rotation) return p.torque.data();
    else return nullptr;
}

// Forces (and torques) to zero before the loops add to them.
template <class Particles>
void zero_forces(Particles& p) {
    std::fill(p.force.begin(), p.force.end(), Vec<Particles::dim>::Zero());
    if constexpr (Particles::has_rotation) std::fill(p.torque.begin(), p.torque.end(), zero_spin<Particles::dim>());
}

// Torques from a pair force acting at the contact point, plus the law's couples.
template <int D>
inline void pair_torques(const PairGeometry<D>& g, const PairResult<D>& r, Spin<D>& ti, Spin<D>& tj) {
    const double li = g.radius_i + 0.5 * g.gap, lj = g.radius_j + 0.5 * g.gap;
    const Spin<D> nf = moment_of(g.normal, r.force_on_j);
    ti = -li * nf + r.moment_on_i;
    tj = -lj * nf + r.moment_on_j;
}

}  // namespace crackle
