#pragma once
// Damping policies, applied per degree of freedom to the unbalanced force before the
// velocity update. Local (non-viscous) damping is PFC's: it opposes motion with a fixed
// fraction of the unbalanced force, so it damps without a frequency scale and vanishes at
// equilibrium. Viscous damping is mass-proportional.
#include "crackle/core/error.hpp"

#include <cmath>
#include <concepts>

namespace crackle {

template <class Dp>
concept Damping = requires(const Dp& d, double force, double velocity, double mass) {
    { d.damped(force, velocity, mass) } -> std::convertible_to<double>;
};

namespace damping {

struct None {
    constexpr double damped(double f, double, double) const { return f; }
};

struct Local {
    double alpha = 0.7;
    Local() = default;
    explicit Local(double a) : alpha(require_in_range("local damping alpha", a, 0.0, 1.0)) {}
    double damped(double f, double v, double) const {
        // f - alpha |f| sign(v), sign(0) = 0; written with copysign so it stays branch-free.
        return f - std::copysign(alpha * std::abs(f), v) * static_cast<double>(v != 0.0);
    }
};

// F_d = -rate * m * v; `rate` in 1/s (2 zeta omega for a chosen mode).
struct Viscous {
    double rate = 0.0;
    Viscous() = default;
    explicit Viscous(double r) : rate(require_non_negative("viscous damping rate", r)) {}
    double damped(double f, double v, double m) const { return f - rate * m * v; }
};

struct LocalAndViscous {
    Local local;
    Viscous viscous;
    double damped(double f, double v, double m) const { return viscous.damped(local.damped(f, v, m), v, m); }
};

}  // namespace damping

static_assert(Damping<damping::None> && Damping<damping::Local> && Damping<damping::Viscous>);

}  // namespace crackle
