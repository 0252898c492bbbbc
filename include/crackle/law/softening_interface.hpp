#pragma once
// Fibre/matrix interface: PFC's contact-softening model as the paper describes it (Eqs 12-18,
// Fig 3), a cohesive law between two bonded particles. Elastic (K^n, K^s) until the resultant
// of the tensile normal force and the shear force exceeds
//     F_max = (1 - 2a/pi) F_c^n + (2a/pi) F_c^s            (Eq 14)
// with a the angle between that force and the branch vector. Past it the displacement splits
// into elastic and plastic parts (Eqs 17-18) and both strengths fall linearly with the
// accumulated plastic displacement u_p, reaching zero at u_p = U (the plastic displacement
// limit). Then the pair has failed, carries nothing, and the engine removes it; where the
// particles touch, the model's contact law (a no-tension frictional contact) takes over.
//
// Choices the paper leaves open (tested in tests/test_softening_interface.cpp):
//  - Compression is a contact: a compressive normal force is elastic and unlimited, and only
//    the shear force is checked, against F_c^s (a = pi/2 in Eq 14). In tension a is measured
//    from the tensile normal force and the shear force. The surface is continuous at Fn = 0.
//    No pressure-dependent friction here: that belongs to the contact law.
//  - Flow: backward-Euler return at fixed a. The limited force (tensile normal, shear) is
//    scaled by lambda in [0, 1]; the plastic increment is the elastic displacement it loses,
//    (1 - lambda) (f_n / K^n, f_s / K^s); u_p accumulates the norm of these increments.
//    Strength (1 - u_p/U) F_max(a) is linear in u_p, so lambda solves a linear equation and a
//    monotonic path gives the same answer whatever the step size.
//  - Unloading: elastic with K^n, K^s towards the plastic displacement, which is kept (Fig 3).
//    Closing past the plastic opening is contact compression.
//  - If a step would need more plastic displacement than is left (a large step, or U shorter
//    than the elastic displacement at peak: snap-back), the pair fails in that step.
//  - Outcomes: `yielded` on the first step past F_max, `failed` on the step the strength runs
//    out; a step that does both reports `failed` only.
#include "crackle/core/error.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/law/phase_table.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace crackle::law {

// Interface material. 2D, unit thickness t = 1 m; contact "area" A = 2 R t, R = lambda min(r_i, r_j).
// Stiffness, the first non-zero wins:
//  - effective_modulus E* (Pa): K^n = E* A / (r_i + r_j), the rule ParallelBond uses, so an
//    interface given the fibre's E* is exactly as stiff as a fibre bond (paper 4.1); for equal
//    radii and lambda = 1 this is K^n = E* t;
//  - normal_stiffness K^n (N/m), the same for every pair.
// Strength, per mode: a force (N) wins over a stress (Pa) times A. The paper sets both
// stresses to the matrix cohesion, 39.7 MPa (see mohr_coulomb.hpp).
// Softening: plastic_displacement_limit U (m), the accumulated plastic displacement at which
// the strength is zero. The paper gives none. If 0 (default) it is derived per pair as
// softening_ratio x max(F_c^n / K^n, F_c^s / K^s), the larger elastic displacement at peak,
// so the default is size-independent. With the default ratio 2 that mode softens with slope
// -K (failure at twice the peak displacement), and the work to fail it in pure mode is
// (1/2) F_c U, twice the elastic energy at peak. Fracture energy per unit area in pure
// mode I is G = (1/2) sigma_c U, i.e. U = 2 G / sigma_c if G is known.
// INFINITY for U gives a perfectly plastic interface that never fails (so does a derived U
// when one strength is INFINITY).
struct InterfaceMaterial {
    double effective_modulus = 0.0;           // E*, Pa
    double normal_stiffness = 0.0;            // K^n, N/m
    double stiffness_ratio = 1.0;             // K^n / K^s
    double tensile_strength = 0.0;            // sigma_c, Pa: F_c^n = sigma_c A
    double shear_strength = 0.0;              // tau_c, Pa: F_c^s = tau_c A
    double peak_tensile_force = 0.0;          // F_c^n, N, used instead of tensile_strength if > 0
    double peak_shear_force = 0.0;            // F_c^s, N, used instead of shear_strength if > 0
    double radius_multiplier = 1.0;           // lambda
    double plastic_displacement_limit = 0.0;  // U, m; 0: softening_ratio x elastic peak displacement
    double softening_ratio = 2.0;             // U / max elastic peak displacement, when U is 0
};

enum class InterfacePhase : std::uint8_t { elastic, softening, failed };

constexpr const char* to_string(InterfacePhase p) {
    switch (p) {
        case InterfacePhase::elastic: return "elastic";
        case InterfacePhase::softening: return "softening";
        case InterfacePhase::failed: return "failed";
    }
    return "?";
}

struct SofteningInterface {
    static constexpr PairSource source = PairSource::bonds;
    static constexpr bool produces_torque = true;  // through the shear force's lever arm only
    static constexpr bool can_break = true;
    static constexpr const char* name = "softening_interface";

    struct Params {
        double kn;                  // K^n, N/m
        double ks;                  // K^s, N/m
        double tensile_force;       // F_c^n, N
        double shear_force;         // F_c^s, N
        double plastic_limit;       // U, m
        double area;                // A = 2 R t
        double rest_distance;       // centre distance when bonded: the interface starts unloaded
    };
    struct State {
        double normal_force = 0.0;          // compression positive, on j along n
        double shear_force = 0.0;           // on j along the tangent
        double plastic_normal = 0.0;        // u_p^n, m, opening positive
        double plastic_shear = 0.0;         // u_p^s, m, slide of j relative to i along the tangent
        double plastic_displacement = 0.0;  // u_p, m: accumulated norm of the plastic increments
        InterfacePhase phase = InterfacePhase::elastic;
    };

    SofteningInterface() = default;
    explicit SofteningInterface(InterfaceMaterial all)
        : materials_("SofteningInterface", "interface material", validated(all)) {}

    void set_material(std::uint16_t a, std::uint16_t b, InterfaceMaterial m) { materials_.set(a, b, validated(m)); }
    const InterfaceMaterial& material(std::uint16_t a, std::uint16_t b) const { return materials_.at(a, b); }
    const PhasePairTable<InterfaceMaterial>& materials() const { return materials_; }

    static Params params_for(const InterfaceMaterial& m, double ri, double rj, double distance) {
        Params p{};
        constexpr double t = 1.0;  // unit thickness (2D)
        p.area = 2.0 * m.radius_multiplier * std::min(ri, rj) * t;
        p.kn = m.effective_modulus > 0.0 ? m.effective_modulus * p.area / (ri + rj) : m.normal_stiffness;
        p.ks = p.kn / m.stiffness_ratio;
        p.tensile_force = m.peak_tensile_force > 0.0 ? m.peak_tensile_force : m.tensile_strength * p.area;
        p.shear_force = m.peak_shear_force > 0.0 ? m.peak_shear_force : m.shear_strength * p.area;
        p.plastic_limit = plastic_limit_for(m, p);
        p.rest_distance = distance;
        return p;
    }

    // U of a pair with these peak forces and springs: the material's, or softening_ratio x the
    // larger elastic displacement at peak.
    static double plastic_limit_for(const InterfaceMaterial& m, const Params& p) {
        return m.plastic_displacement_limit > 0.0
                   ? m.plastic_displacement_limit
                   : m.softening_ratio * std::max(p.tensile_force / p.kn, p.shear_force / p.ks);
    }

    Params make_params(const PairContext& c) const {
        return params_for(material(c.phase_i, c.phase_j), c.radius_i, c.radius_j, c.distance);
    }

    // Eq 14 with the undamaged strengths; a in [0, pi/2]. Written so that an infinite strength
    // of one mode does not give inf x 0 at the other end.
    static double peak_strength(const Params& p, double angle) {
        const double w = 2.0 * angle / std::numbers::pi;
        return (w < 1.0 ? (1.0 - w) * p.tensile_force : 0.0) + (w > 0.0 ? w * p.shear_force : 0.0);
    }
    // Fraction of the strength left, 1 - u_p / U.
    static double residual(const Params& p, const State& s) {
        return s.phase == InterfacePhase::failed ? 0.0 : std::max(0.0, 1.0 - s.plastic_displacement / p.plastic_limit);
    }
    // Eq 14's angle of a tensile part ft >= 0 and a shear force fs: 0 pure tension, pi/2 shear or
    // compression. With no tension and some shear atan2 gives exactly pi/2: skip the call.
    static double force_angle(double ft, double fs) {
        return ft == 0.0 && fs != 0.0 ? 0.5 * std::numbers::pi : std::atan2(std::abs(fs), ft);
    }
    // F_max now (N): Eq 14 at the angle of the forces the last step left, times the residual.
    // Computed on demand, for output and tests: the step itself needs it only near the strength.
    static double strength_now(const Params& p, const State& s) {
        return peak_strength(p, force_angle(std::max(-s.normal_force, 0.0), s.shear_force)) * residual(p, s);
    }

    template <int D>
    [[gnu::always_inline]] PairResult<D> compute(const PairGeometry<D>& g, const Params& p, State& s) const {
        static_assert(D == 2, "SofteningInterface: 3D needs a rotated shear vector; only 2D is implemented");
        PairResult<D> r;
        if (s.phase == InterfacePhase::failed) return r;
        const Vec<2> t = tangent_of(g.normal);
        // Trial forces with the plastic displacement frozen. Normal in total form from the rest
        // distance (tension positive here), shear incremental along the scalar tangent.
        const double fn = p.kn * (g.distance - p.rest_distance - s.plastic_normal);
        double fs = s.shear_force - p.ks * g.relative_velocity.dot(t) * g.dt;
        // Only the tensile part of the normal force is limited (compression is a contact's).
        double ft = std::max(fn, 0.0);
        // Eq 14 blends the two strengths, so it is never below the smaller one. A force clearly
        // inside that (the margin is far above rounding, so the branch taken is the one the
        // exact test below would take) is elastic without the angle: most interfaces, most steps.
        const double res = residual(p, s);
        const double weakest = std::min(p.tensile_force, p.shear_force) * res;
        if (ft * ft + fs * fs <= (1.0 - 1e-12) * (weakest * weakest)) return store_and_apply(g, fn, ft, fs, s);
        // ft = 0: hypot gives exactly |fs|; skip the call (force_angle skips atan2 likewise).
        const double f = ft == 0.0 ? std::abs(fs) : std::hypot(ft, fs);
        const double peak = peak_strength(p, force_angle(ft, fs));
        const double strength = peak * res;
        if (f > strength) {  // Eq 16
            // Elastic displacement of the limited force, and the strength lost if all of it
            // turned plastic. If that is all that is left, the interface cannot hold: it fails.
            const double e = std::hypot(ft / p.kn, fs / p.ks);
            const double h = peak * e / p.plastic_limit;
            if (strength <= h) {
                const double up = s.plastic_displacement;
                s = State{};
                s.plastic_displacement = std::max(up, p.plastic_limit);
                s.phase = InterfacePhase::failed;
                r.outcome = PairOutcome::failed;
                return r;
            }
            // lambda f = (1 - (u_p + (1 - lambda) e) / U) peak, solved for lambda in (0, 1).
            const double lambda = (strength - h) / (f - h);
            s.plastic_normal += (1.0 - lambda) * ft / p.kn;
            s.plastic_shear -= (1.0 - lambda) * fs / p.ks;  // fs = -K^s (slide - plastic slide)
            s.plastic_displacement += (1.0 - lambda) * e;
            ft *= lambda;
            fs *= lambda;
            if (s.phase == InterfacePhase::elastic) r.outcome = PairOutcome::yielded;
            s.phase = InterfacePhase::softening;
        }
        return store_and_apply(g, fn, ft, fs, s, r.outcome);
    }

    // Elastic stiffness also in softening: the tangent there is negative, and unloading and
    // the time step both see K.
    PairStiffness stiffness(const Params& p, const State& s) const {
        if (s.phase == InterfacePhase::failed) return {};
        return {p.kn, p.ks, 0.0};
    }

    // Energy in the elastic part only (the plastic work is dissipated).
    double strain_energy(const Params& p, const State& s) const {
        if (s.phase == InterfacePhase::failed) return 0.0;
        return 0.5 * (s.normal_force * s.normal_force / p.kn + s.shear_force * s.shear_force / p.ks);
    }

    // Current strengths of the two modes (N), for output and tests.
    static double tensile_strength_now(const Params& p, const State& s) { return p.tensile_force * residual(p, s); }
    static double shear_strength_now(const Params& p, const State& s) { return p.shear_force * residual(p, s); }

private:
    PhasePairTable<InterfaceMaterial> materials_{"SofteningInterface", "interface material"};

    // The forces (ft, fs: within the strength, or limited to it) stored in the state and applied.
    template <int D>
    [[gnu::always_inline]] static PairResult<D> store_and_apply(const PairGeometry<D>& g, double fn, double ft, double fs,
                                                                State& s, PairOutcome outcome = PairOutcome::none) {
        PairResult<D> r;
        r.outcome = outcome;
        s.normal_force = fn > 0.0 ? -ft : -fn;
        s.shear_force = fs;
        r.force_on_j = s.normal_force * g.normal + s.shear_force * tangent_of(g.normal);
        return r;
    }

    static InterfaceMaterial validated(const InterfaceMaterial& m) {
        require_non_negative("interface effective_modulus", m.effective_modulus);
        require_non_negative("interface normal_stiffness", m.normal_stiffness);
        if (m.effective_modulus == 0.0 && m.normal_stiffness == 0.0)
            throw InvalidArgument("interface stiffness: set effective_modulus (Pa) or normal_stiffness (N/m) "
                                  "(both are 0)");
        require_positive("interface stiffness_ratio", m.stiffness_ratio);
        require_positive("interface radius_multiplier", m.radius_multiplier);
        // Strengths may be INFINITY (that mode never yields) but not negative or NaN.
        auto strength = [](const char* stress, double sv, const char* force, double fv) {
            if (!(sv >= 0.0)) throw_invalid(fmt::format("interface {}", stress), sv, "must be >= 0");
            if (!(fv >= 0.0)) throw_invalid(fmt::format("interface {}", force), fv, "must be >= 0");
            if (sv == 0.0 && fv == 0.0)
                throw InvalidArgument(
                    fmt::format("interface strength: set {} (Pa) or {} (N) (both are 0)", stress, force));
        };
        strength("tensile_strength", m.tensile_strength, "peak_tensile_force", m.peak_tensile_force);
        strength("shear_strength", m.shear_strength, "peak_shear_force", m.peak_shear_force);
        if (!(m.plastic_displacement_limit >= 0.0))
            throw_invalid("interface plastic_displacement_limit", m.plastic_displacement_limit,
                          "must be >= 0 (0: derived from softening_ratio)");
        require_positive("interface softening_ratio", m.softening_ratio);
        return m;
    }
};

static_assert(BondLaw<SofteningInterface, 2>);

}  // namespace crackle::law
