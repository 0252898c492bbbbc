#pragma once
// Mohr-Coulomb relations the paper uses to set strengths (Eqs 25-26): the matrix cohesion
// from its uniaxial compressive strength, which is also the fibre/matrix interface strength.
#include "crackle/core/error.hpp"

#include <cmath>
#include <numbers>
#include <type_traits>

namespace crackle::law {

namespace detail {
// std::sin/std::cos are not constexpr before C++26; a Taylor series is exact to rounding on
// [0, pi/2], which is all a friction angle needs. Used only during constant evaluation.
constexpr double series_sin(double x) {
    double term = x, sum = x;
    for (int k = 1; k < 14; ++k) {
        term *= -x * x / ((2 * k) * (2 * k + 1));
        sum += term;
    }
    return sum;
}
constexpr double series_cos(double x) {
    double term = 1.0, sum = 1.0;
    for (int k = 1; k < 14; ++k) {
        term *= -x * x / ((2 * k - 1) * (2 * k));
        sum += term;
    }
    return sum;
}
}  // namespace detail

// Eq 25: c = Y (1 - sin phi) / (2 cos phi), Y the uniaxial compressive strength (Pa),
// phi the friction angle in radians, in [0, pi/2). Y = 120 MPa, phi = 23 deg gives 39.7 MPa.
constexpr double mohr_coulomb_cohesion(double compressive_strength, double friction_angle_rad) {
    if (!(compressive_strength >= 0.0) || compressive_strength == INFINITY)
        throw_invalid("compressive_strength", compressive_strength, "must be a finite number >= 0");
    if (!(friction_angle_rad >= 0.0 && friction_angle_rad < std::numbers::pi / 2))
        throw_invalid("friction_angle_rad", friction_angle_rad, "must lie in [0, pi/2)");
    const double phi = friction_angle_rad;
    const double s = std::is_constant_evaluated() ? detail::series_sin(phi) : std::sin(phi);
    const double c = std::is_constant_evaluated() ? detail::series_cos(phi) : std::cos(phi);
    return compressive_strength * (1.0 - s) / (2.0 * c);
}

// Eq 26: angle of the fracture plane to the loading plane under uniaxial compression,
// xi = 45 deg + phi/2, in radians.
constexpr double mohr_coulomb_fracture_angle(double friction_angle_rad) {
    return std::numbers::pi / 4 + friction_angle_rad / 2;
}

}  // namespace crackle::law
