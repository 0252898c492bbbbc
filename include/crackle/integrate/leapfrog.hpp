#pragma once
// Central-difference (leapfrog) integration of translation and rotation: velocities live
// at half steps, v(t+dt/2) = v(t-dt/2) + F(t)/m dt, x(t+dt) = x(t) + v(t+dt/2) dt.
// Fixed degrees of freedom keep their prescribed velocity and still move with it.
#include "crackle/integrate/damping.hpp"
#include "crackle/storage/concepts.hpp"

#include <concepts>
#include <cstdint>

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
        std::int64_t bad = -1;
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint8_t fix = p.fixity[i];
            const double m = p.mass[i];
            const double inv_m = p.inv_mass[i];
            Vec<D>& v = p.velocity[i];
            const Vec<D> f = p.force[i] + p.external_force[i];
            for (int d = 0; d < D; ++d) {
                if (!(fix & (1u << d))) v[d] += damping.damped(f[d], v[d], m) * inv_m * dt;
            }
            p.position[i] += v * dt;
            // A particle that moves more than its radius in one step has already gone
            // unstable, long before it turns into NaN.
            const double step2 = v.squaredNorm() * dt * dt;
            bool ok = std::isfinite(p.position[i].squaredNorm()) && step2 < p.radius[i] * p.radius[i];
            if constexpr (P::has_rotation) {
                if (!(fix & fix_rotation)) {
                    if constexpr (D == 2) {
                        p.spin[i] += damping.damped(p.torque[i], p.spin[i], p.inertia[i]) * p.inv_inertia[i] * dt;
                    } else {
                        for (int d = 0; d < 3; ++d)
                            p.spin[i][d] += damping.damped(p.torque[i][d], p.spin[i][d], p.inertia[i]) *
                                            p.inv_inertia[i] * dt;
                    }
                }
                ok = ok && all_finite(p.spin[i]);
            }
            if (!ok && bad < 0) bad = static_cast<std::int64_t>(i);
        }
        return bad;
    }
};

}  // namespace integrate
}  // namespace crackle
