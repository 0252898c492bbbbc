#pragma once
// Central-difference (leapfrog) integration of translation and rotation: velocities live
// at half steps, v(t+dt/2) = v(t-dt/2) + F(t)/m dt, x(t+dt) = x(t) + v(t+dt/2) dt.
// Fixed degrees of freedom keep their prescribed velocity and still move with it.
#include "crackle/integrate/damping.hpp"
#include "crackle/storage/concepts.hpp"

#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>

namespace crackle {

// An integrator advances particles [begin, end) by dt and returns the first particle
// whose new state is not finite, or -1.
template <class I, class P>
concept Integrator = ParticleStorage<P> && requires(const I& integ, P& p, double dt, std::size_t b) {
    { integ.advance(p, dt, b, b) } -> std::convertible_to<std::int64_t>;
};

namespace integrate {

template <Damping Dp = damping::Local>
struct Leapfrog {
    Dp damping{};

    template <ParticleStorage P>
    std::int64_t advance(P& p, double dt, std::size_t begin, std::size_t end) const {
        constexpr int D = P::dim;
        // Plain scalar loops over raw pointers: Eigen's packet types may alias anything, so
        // through them the compiler reloads every vector's data pointer each iteration, and
        // mixing per-component stores with packet loads stalls store-to-load forwarding.
        // Both together made this loop eight times slower.
        double* __restrict x = p.position.data()->data();
        double* __restrict v = p.velocity.data()->data();
        const double* __restrict f = p.force.data()->data();
        const double* __restrict fe = p.external_force.data()->data();
        const double* __restrict mass = p.mass.data();
        const double* __restrict inv_mass = p.inv_mass.data();
        const double* __restrict radius = p.radius.data();
        const std::uint8_t* __restrict fixity = p.fixity.data();
        // Two passes, each of which GCC vectorises (with -fno-trapping-math, set by the crackle
        // target): the update, then the stability check. In one loop the mix of the byte-wide
        // fixity and a wide flag defeats the vectoriser; the flag is set by an `if`, the form it
        // turns into a select. The arithmetic is the same, so the states are the same bits.
        const Dp damp = damping;  // a local copy: through `this` GCC does not vectorise the loop
        for (std::size_t i = begin; i < end; ++i) {
            const unsigned fix = fixity[i];
            const double m = mass[i];
            const double scale = inv_mass[i] * dt;
            for (int d = 0; d < D; ++d) {
                const std::size_t k = D * i + d;
                const double free = static_cast<double>(!(fix & (1u << d)));
                const double vn = v[k] + free * damp.damped(f[k] + fe[k], v[k], m) * scale;
                v[k] = vn;
                x[k] += vn * dt;
            }
        }
        std::uint64_t bad = 0;
        for (std::size_t i = begin; i < end; ++i) {
            double step2 = 0.0;
            for (int d = 0; d < D; ++d) {
                const std::size_t k = D * i + d;
                step2 += v[k] * v[k];
                if (!(std::abs(x[k]) <= std::numeric_limits<double>::max())) bad = 1;  // NaN fails too
            }
            // A particle that moves more than its radius in one step has already gone
            // unstable, long before it turns into NaN (a NaN fails the comparison too).
            if (!(step2 * dt * dt < radius[i] * radius[i])) bad = 1;
        }
        if constexpr (P::has_rotation) {
            const double* __restrict inertia = p.inertia.data();
            const double* __restrict inv_inertia = p.inv_inertia.data();
            constexpr int R = SpinTraits<D>::dofs;
            double* __restrict w;
            const double* __restrict t;
            if constexpr (D == 2) {
                w = p.spin.data();
                t = p.torque.data();
            } else {
                w = p.spin.data()->data();
                t = p.torque.data()->data();
            }
            for (std::size_t i = begin; i < end; ++i) {
                const double free = static_cast<double>(!(fixity[i] & fix_rotation));
                const double scale = inv_inertia[i] * dt;
                for (int d = 0; d < R; ++d) {
                    const std::size_t k = R * i + d;
                    const double wn = w[k] + free * damping.damped(t[k], w[k], inertia[i]) * scale;
                    w[k] = wn;
                }
            }
            for (std::size_t k = R * begin; k < R * end; ++k)
                if (!(std::abs(w[k]) * dt < 1.0)) bad = 1;  // more than a radian a step is unstable
        }
        if (!bad) return -1;
        for (std::size_t i = begin; i < end; ++i) {
            const double r = p.radius[i];
            bool ok = p.velocity[i].squaredNorm() * dt * dt < r * r && p.position[i].allFinite() && p.force[i].allFinite();
            if constexpr (P::has_rotation) ok = ok && spin_norm(p.spin[i]) * dt < 1.0;
            if (!ok) return static_cast<std::int64_t>(i);
        }
        return -1;
    }
};

}  // namespace integrate
}  // namespace crackle
