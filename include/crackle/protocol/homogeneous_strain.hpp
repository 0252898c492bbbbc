#pragma once
// Tangent elastic constants of a 2D specimen from homogeneous strain probes, free of any
// loading protocol: every particle is moved with an affine field (through its velocity over
// `ramp_steps` steps, so incremental shear springs see the motion; spin = the field's
// rotation), then the outer layer is held and the interior relaxed to equilibrium, and the
// average stress of the interior box is read. Each strain is applied at +e and -e on a copy of
// the model; the central difference is the tangent at zero strain and the two one-sided
// secants show how far from linear the specimen is at e (a bonded packing with locked-in
// contact forces is bimodular: contacts with small overlaps open in tension and close in
// compression, which the platen and direct-shear tests feel at their 1e-3 strains).
//
//   auto c = protocol::tangent_stiffness(model, {.strain = 1e-5});   // model: dt set, unloaded
//   c.C11, c.C22, c.C12, c.C66, c.youngs_x, c.poisson_xy, c.isotropy_error()
#include "crackle/core/error.hpp"
#include "crackle/core/task_pool.hpp"
#include "crackle/measure/strain.hpp"
#include "crackle/measure/stress.hpp"
#include "crackle/specimen/radius_expansion.hpp"
#include "crackle/storage/soa_particles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace crackle::protocol {

struct HomogeneousStrainOptions {
    double strain = 1e-5;          // probe amplitude e (eps_xx, eps_yy, gamma_xy = e each)
    double boundary_layer = 0.0;   // m held after the ramp; 0: the largest particle diameter
    double interior_margin = 0.2;  // stress box and strain fit: this fraction of the size in from each side
    int ramp_steps = 100;          // steps over which the affine field is applied
    double relax_ratio = 1e-7;     // unbalanced-force ratio of the relaxed interior
    long relax_steps = 200000;     // more throws IterationLimitError
    // The zero-strain probe: its stress (the locked-in state) is taken off every probe's, which
    // the one-sided secants need; the central differences do not (it cancels), so a caller that
    // wants only C11..C66 can skip it: six probes instead of seven, a third fewer rounds on two
    // workers (the calibration's elastic evaluations). Without it the secants are NaN and each
    // probe's stress is the raw interior stress.
    bool reference_probe = true;
};

struct StrainProbe {
    measure::Tensor<2> applied, strain, stress;  // stress minus the zero-strain probe's (if it ran)
    long relax_steps = 0;
};

struct TangentStiffness {
    double C11 = NAN, C22 = NAN, C12 = NAN, C66 = NAN;  // Pa: sigma_xx = C11 e_xx + C12 e_yy, sigma_xy = C66 gamma
    double youngs_x = NAN, youngs_y = NAN, poisson_xy = NAN, poisson_yx = NAN;  // uniaxial stress along x, y
    double secant_C22_tension = NAN, secant_C22_compression = NAN;             // at +e and -e
    double secant_C66_positive = NAN, secant_C66_negative = NAN;
    std::vector<StrainProbe> probes;  // exx+, exx-, eyy+, eyy-, gamma+, gamma-
    // E and nu of the 2D isotropic part: C = (C11 + C22)/2, E = (C^2 - C12^2)/C, nu = C12/C (the
    // calibration's elastic measure and the RVE's E2, nu23 before the plane-strain conversion).
    struct Isotropic {
        double E = NAN, nu = NAN;
    };
    Isotropic isotropic_part() const {
        const double c = 0.5 * (C11 + C22);
        return {(c * c - C12 * C12) / c, C12 / c};
    }
    // E and nu of the isotropic projection (the nearest isotropic stiffness, C66 included): bulk
    // K = (C11 + C22 + 2 C12)/4, shear mu = (C11 + C22 - 2 C12)/8 + C66/2, E = 4 K mu/(K + mu),
    // nu = (K - mu)/(K + mu). Blind to which axis is stiffer, so a packing's anisotropy, which
    // scatters isotropic_part()'s nu from seed to seed, does not enter it (data/parameters/README.md).
    Isotropic isotropic_projection() const {
        const double K = 0.25 * (C11 + C22 + 2.0 * C12), mu = 0.125 * (C11 + C22 - 2.0 * C12) + 0.5 * C66;
        return {4.0 * K * mu / (K + mu), (K - mu) / (K + mu)};
    }
    // The 2D isotropic relation G = (C11 - C12)/2, with C11 the mean of C11 and C22.
    double isotropic_shear() const { return 0.25 * (C11 + C22) - 0.5 * C12; }
    double isotropy_error() const { return C66 / isotropic_shear() - 1.0; }
};

namespace detail {
template <class M>
std::vector<std::uint8_t> outer_layer(const M& model, double layer) {
    const auto& p = model.particles();
    Vec<2> lo = Vec<2>::Constant(INFINITY), hi = -lo;
    double rmax = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        lo = lo.cwiseMin((p.position[i].array() - p.radius[i]).matrix());
        hi = hi.cwiseMax((p.position[i].array() + p.radius[i]).matrix());
        rmax = std::max(rmax, p.radius[i]);
    }
    const double w = layer > 0.0 ? layer : 2.0 * rmax;
    std::vector<std::uint8_t> in(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec<2>& x = p.position[i];
        const double r = p.radius[i];
        in[i] = x.x() - r < lo.x() + w || x.x() + r > hi.x() - w || x.y() - r < lo.y() + w || x.y() + r > hi.y() - w;
    }
    return in;
}
}  // namespace detail

// One probe on a copy of `model`: displacement gradient H (strain sym H, rotation skew H).
template <class M>
StrainProbe probe_strain(M model, const measure::Tensor<2>& H, const HomogeneousStrainOptions& o) {
    static_assert(M::dim == 2, "probe_strain: written for 2D");
    auto& p = model.particles();
    const auto ref = p.position;
    const auto ids = measure::interior_particles<2>(ref, o.interior_margin);
    auto box = measure::bounding_box<2>(std::span<const Vec<2>>(ref));
    const Vec<2> m = o.interior_margin * box.extent();
    box.lo += m;
    box.hi -= m;
    const Vec<2> c = 0.5 * (box.lo + box.hi);
    const auto held = detail::outer_layer(model, o.boundary_layer);
    const measure::Tensor<2> L = H / (o.ramp_steps * model.dt());
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.fixity[i] = fix_all;
        p.velocity[i] = L * (p.position[i] - c);
        if constexpr (M::has_rotation) p.spin[i] = 0.5 * (L(1, 0) - L(0, 1));
    }
    model.run(o.ramp_steps);
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.velocity[i].setZero();
        if constexpr (M::has_rotation) p.spin[i] = 0.0;
        p.fixity[i] = held[i] ? fix_all : free_dofs;
    }
    StrainProbe r;
    r.applied = 0.5 * (H + H.transpose());
    double ratio = 0.0;
    r.relax_steps = specimen::cycle_until(model, o.relax_ratio, o.relax_steps, 100, &ratio);
    if (!(ratio < o.relax_ratio))
        throw IterationLimitError(fmt::format("probe_strain: interior not relaxed after relax_steps = {} (ratio {:.3g}, "
                                              "criterion {:.3g})", o.relax_steps, ratio, o.relax_ratio));
    r.stress = measure::box_stress(model, box);
    r.strain = measure::affine_fit<2>(std::span<const Vec<2>>(ref), std::span<const Vec<2>>(p.position),
                                      std::span<const std::uint32_t>(ids))
                   .strain;
    return r;
}

// The tangent constants at zero strain (central differences of +-e probes). The seven probes
// (zero strain first) are independent copies of `model`: up to `workers` run at a time
// (core/task_pool.hpp), sharing the model's threads; the result does not depend on `workers`.
template <class M>
TangentStiffness tangent_stiffness(const M& model, const HomogeneousStrainOptions& o = {}, int workers = 1) {
    if (!(std::isfinite(o.strain) && o.strain > 0.0 && o.strain <= 1e-2))
        throw_invalid("homogeneous strain amplitude", o.strain, "must lie in (0, 1e-2]");
    if (o.ramp_steps < 1) throw_invalid("homogeneous strain ramp_steps", o.ramp_steps, "must be >= 1");
    require_non_negative("homogeneous strain boundary_layer (m)", o.boundary_layer);
    require_positive("homogeneous strain relax_ratio", o.relax_ratio);
    if (o.relax_steps < 1) throw_invalid("homogeneous strain relax_steps", static_cast<double>(o.relax_steps), "must be >= 1");
    if (!(model.dt() > 0.0)) throw InvalidArgument("tangent_stiffness: no time step set on the model");
    const double e = o.strain;
    using T = measure::Tensor<2>;
    const T grads[7] = {T::Zero(),         T{{e, 0}, {0, 0}},  T{{-e, 0}, {0, 0}}, T{{0, 0}, {0, e}},
                        T{{0, 0}, {0, -e}}, T{{0, e}, {0, 0}}, T{{0, -e}, {0, 0}}};  // last two: simple shear
    const std::size_t first = o.reference_probe ? 0 : 1;
    const auto share = share_threads(7 - first, workers, model.threads());
    auto probes = run_jobs(7 - first, share.workers, [&](std::size_t k) {
        M copy = model;
        copy.set_threads(share.threads_per_job);
        return probe_strain(std::move(copy), grads[first + k], o);
    });
    TangentStiffness t;
    for (std::size_t k = 1 - first; k < probes.size(); ++k) {
        t.probes.push_back(std::move(probes[k]));
        if (o.reference_probe) t.probes.back().stress -= probes[0].stress;
    }
    const auto d = [&](int k) { return T((t.probes[k].stress - t.probes[k + 1].stress) / (2.0 * e)); };
    const T cx = d(0), cy = d(2), cs = d(4);
    t.C11 = cx(0, 0);
    t.C22 = cy(1, 1);
    t.C12 = 0.5 * (cx(1, 1) + cy(0, 0));
    t.C66 = cs(0, 1);
    const double det = t.C11 * t.C22 - t.C12 * t.C12;
    t.youngs_x = det / t.C22, t.youngs_y = det / t.C11;
    t.poisson_xy = t.C12 / t.C22, t.poisson_yx = t.C12 / t.C11;
    if (!o.reference_probe) return t;  // secants need the zero-strain state
    t.secant_C22_tension = t.probes[2].stress(1, 1) / e;
    t.secant_C22_compression = -t.probes[3].stress(1, 1) / e;
    t.secant_C66_positive = t.probes[4].stress(0, 1) / e;
    t.secant_C66_negative = -t.probes[5].stress(0, 1) / e;
    return t;
}

}  // namespace crackle::protocol
