#pragma once
// Dimension-generic vector and spin types. Everything in crackle is written
// against Vec<D> and Spin<D>; only the few helpers below know what D is.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace crackle {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

// Angular quantities: a scalar about the out-of-plane axis in 2D, a vector in 3D.
template <int D>
struct SpinTraits;

template <>
struct SpinTraits<2> {
    using type = double;
    static constexpr int dofs = 1;
};

template <>
struct SpinTraits<3> {
    using type = Eigen::Vector3d;
    static constexpr int dofs = 3;
};

template <int D>
using Spin = typename SpinTraits<D>::type;

template <int D>
inline Spin<D> zero_spin() {
    if constexpr (D == 2) return 0.0;
    else return Spin<D>::Zero();
}

// Velocity of a point at offset r from the centre of a body spinning at w.
inline Vec<2> spin_velocity(double w, const Vec<2>& r) { return {-w * r.y(), w * r.x()}; }
inline Vec<3> spin_velocity(const Vec<3>& w, const Vec<3>& r) { return w.cross(r); }

// Moment of force f applied at offset r.
inline double moment_of(const Vec<2>& r, const Vec<2>& f) { return r.x() * f.y() - r.y() * f.x(); }
inline Vec<3> moment_of(const Vec<3>& r, const Vec<3>& f) { return r.cross(f); }

inline double spin_norm(double w) { return std::abs(w); }
inline double spin_norm(const Vec<3>& w) { return w.norm(); }

inline bool all_finite(double x) { return std::isfinite(x); }
template <class Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& v) { return v.allFinite(); }

// Shape of one particle: a disc of unit thickness in 2D, a sphere in 3D.
template <int D>
struct Ball;

template <>
struct Ball<2> {
    static constexpr double thickness = 1.0;  // m: the paper's unit-thickness discs
    static double volume(double r) { return std::numbers::pi * r * r * thickness; }
    static double inertia_factor() { return 0.5; }  // I = f m r^2
};

template <>
struct Ball<3> {
    static double volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }
    static double inertia_factor() { return 0.4; }
};

}  // namespace crackle
