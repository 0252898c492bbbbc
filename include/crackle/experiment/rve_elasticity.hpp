#pragma once
// Effective transverse elasticity of a fibre RVE (paper 4.1, Fig 9): the 2D stiffness tensor from
// the small-strain homogeneous probes (protocol/homogeneous_strain.hpp, the calibration's elastic
// measure), read as a transversely isotropic lamina's E2, nu23, G23:
//  - 2D isotropic part: C = (C11 + C22)/2, E = (C^2 - C12^2)/C, nu = C12/C; G23 = C66 as measured
//    (not derived), with (C - C12)/2 beside it as the isotropy check; Ex/Ey the anisotropy.
//  - Conversion (docs/rve_elasticity.md): the constituents were calibrated to the paper's 2D
//    targets, Eqs 22-23 (nu' = nu/(1+nu), E' = E (1 - nu'^2)); their inverse, nu = nu'/(1 - nu'),
//    E = E'/(1 - nu'^2), gives back Table 1's E_m 3.35 GPa, nu_m 0.35 from the DEM's 3.12, 0.259,
//    so the same inverse turns the RVE's 2D constants into the lamina's. G is the same either way.
//
//   auto r = experiment::rve_elasticity(experiment::rve_elasticity_spec(63, 1));
//   r.elasticity.E2, r.elasticity.nu23, r.elasticity.G23, r.elasticity.anisotropy, r.build_s, r.probe_s
#include "crackle/core/error.hpp"
#include "crackle/protocol/calibration_sample.hpp"
#include "crackle/protocol/homogeneous_strain.hpp"
#include "crackle/specimen/rve.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>

namespace crackle::experiment {

// WWFE-I E-glass/MY750 lamina (reference README 1): E2 [lit], nu23 [check]; G23 from the
// transversely isotropic relation G23 = E2 / (2 (1 + nu23)) (5.79 GPa), not measured.
struct LaminaReference {
    double E2 = 16.2e9, nu23 = 0.40;
    double G23() const { return E2 / (2.0 * (1.0 + nu23)); }
};

// The paper's map, Eqs 22-23 (3D E, nu -> the 2D targets), and its inverse.
struct PlaneConstants {
    double E = NAN, nu = NAN;
};
inline PlaneConstants paper_2d_from_3d(PlaneConstants c) {
    const double n = c.nu / (1.0 + c.nu);
    return {c.E * (1.0 - n * n), n};
}
inline PlaneConstants paper_3d_from_2d(PlaneConstants c) {
    if (!(c.nu < 1.0)) throw_invalid("2D Poisson ratio (paper_3d_from_2d)", c.nu, "must be < 1");
    return {c.E / (1.0 - c.nu * c.nu), c.nu / (1.0 - c.nu)};
}

struct TransverseElasticity {
    double E2 = NAN, nu23 = NAN, G23 = NAN;  // Pa, -, Pa: the lamina's, by paper_3d_from_2d
    double E2_2d = NAN, nu23_2d = NAN;       // the 2D isotropic part, as the DEM gives it
    double Ex = NAN, Ey = NAN, anisotropy = NAN;  // uniaxial stress along x, y; Ex / Ey
    double G_isotropic = NAN;                // (C - C12)/2: equals G23 for an isotropic tensor
};

inline TransverseElasticity transverse_elasticity(const protocol::TangentStiffness& t) {
    for (const double v : {t.C11, t.C22, t.C66})
        if (!(std::isfinite(v) && v > 0.0)) throw_invalid("stiffness C11, C22 or C66 (Pa)", v, "must be finite and > 0");
    if (!std::isfinite(t.C12)) throw_invalid("stiffness C12 (Pa)", t.C12, "must be finite");
    TransverseElasticity e;
    const auto iso = t.isotropic_part();
    e.E2_2d = iso.E, e.nu23_2d = iso.nu;
    e.G23 = t.C66;
    e.G_isotropic = t.isotropic_shear();
    const auto p = paper_3d_from_2d({e.E2_2d, e.nu23_2d});
    e.E2 = p.E, e.nu23 = p.nu;
    const double det = t.C11 * t.C22 - t.C12 * t.C12;
    e.Ex = det / t.C22, e.Ey = det / t.C11;
    e.anisotropy = e.Ex / e.Ey;
    return e;
}

struct RveElasticityOptions {
    protocol::HomogeneousStrainOptions probe{.strain = 1e-5, .relax_ratio = 1e-6};  // as the calibration's
    double dt_factor = 2.0;  // time step / critical; above 1 with density scaling (static probes only)
    int threads = 1;
};

// The probe on a copy of an assembled model (its own time step set from dt_factor).
template <class M>
protocol::TangentStiffness probe_stiffness(M model, const RveElasticityOptions& o) {
    if (!(std::isfinite(o.dt_factor) && o.dt_factor > 0.0 && o.dt_factor <= 4.0))
        throw_invalid("RVE elasticity dt_factor", o.dt_factor, "must lie in (0, 4]");
    if (o.threads < 1) throw_invalid("RVE elasticity threads", o.threads, "must be >= 1");
    model.set_threads(o.threads);
    protocol::detail::set_step(model, o.dt_factor);
    return protocol::tangent_stiffness(model, o.probe);
}

struct RveElasticityResult {
    TransverseElasticity elasticity;
    protocol::TangentStiffness tangent;
    specimen::RveCounts counts;
    double layout_vf = NAN;        // fibre area / box area of the layout
    double build_s = 0.0, probe_s = 0.0;  // wall time: packing + bonding, then the seven probes
    long probe_steps = 0;
};

// RVE #seed of `size_um` with make_rve's settings: the given (calibrated) materials, sigma_0 on the
// packing walls before bonding, walls kept (the probe holds the outer layer, so they carry nothing).
inline specimen::RveSpec rve_elasticity_spec(double size_um, std::uint64_t seed,
                                             const specimen::RveMaterials& materials = specimen::shipped_rve_materials(),
                                             double volume_fraction = materials::fibre_volume_fraction,
                                             double sigma0 = 1e6) {
    if (!(std::isfinite(size_um) && size_um > 0.0 && size_um <= 200.0))
        throw_invalid("RVE size (um)", size_um, "must lie in (0, 200]");
    require_non_negative("RVE installed stress sigma0 (Pa)", sigma0);
    specimen::RveSpec s;
    s.box = size_um * 1e-6;
    s.seed = seed;
    s.volume_fraction = volume_fraction;
    specimen::with_materials(s, materials);
    s.bonding.installed.target = sigma0;
    return s;
}

inline RveElasticityResult rve_elasticity(specimen::RveSpec spec, const RveElasticityOptions& o = {}) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    spec.packing.threads = spec.bonding.threads = o.threads;
    const auto rve = specimen::make_rve(spec);
    const auto t1 = clock::now();
    RveElasticityResult r;
    r.counts = rve.counts;
    r.layout_vf = rve.layout.volume_fraction();
    r.tangent = probe_stiffness(rve.model, o);
    r.elasticity = transverse_elasticity(r.tangent);
    for (const auto& p : r.tangent.probes) r.probe_steps += p.relax_steps + o.probe.ramp_steps;
    r.build_s = std::chrono::duration<double>(t1 - t0).count();
    r.probe_s = std::chrono::duration<double>(clock::now() - t1).count();
    return r;
}

}  // namespace crackle::experiment
