#pragma once
// The sample a calibration loads, and its two single tests (protocol/calibration.hpp runs
// them). The sample comes from the specimen pipeline (specimen/bonding.hpp): the packing less
// its rattlers (Rattlers::drop), and each test builds a fresh MatrixModel from it, free of
// walls, bonded at the packed positions with the packing's contact forces locked in (PFC's
// practice) and relaxed until contacts in compression and bonds in tension balance, then
// started from rest: every evaluation starts from the same state.
#include "crackle/protocol/direct_shear.hpp"
#include "crackle/protocol/homogeneous_strain.hpp"
#include "crackle/protocol/uniaxial_compression.hpp"
#include "crackle/specimen/bonding.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace crackle::protocol {

// How each test loads the specimen. The rate is a strain rate: the platens approach at
// rate x gap (each wall at half), the shear boundary at gamma-dot = rate. Given as strain per
// wave transit (strain_rate = 0), rate = strain_per_transit x c / L with c = sqrt(E_c /
// density) (the contact modulus as the stiffness scale) and L the sample height: the
// quasi-static error depends on that number, not on the rate alone; and with the time step a
// fraction of the critical one, a test with E_c scaled is then the same test step for step
// (so ν is exactly independent of E_c and E exactly proportional to it, Fig 6b)
// (bench/time_step_error: on a 16 um sample 3e-5 per transit, 3e3/s, costs E and nu < 0.1 %;
// 1e-4 costs 6-11 %; the peak strength moves ~1 % up to 3e-4).
struct LoadSettings {
    double strain_rate = 0.0;          // 1/s; 0: from strain_per_transit
    double strain_per_transit = 3e-5;  // strain added while a P-wave crosses the sample
    double target_strain = 2e-3;  // platen (or imposed shear) strain at which the run stops
    double dt_factor = 2.0;       // dt / critical step; above 1: density scaling (set_time_step);
                                  // 2 costs < 0.7 % on E, nu and peak (bench), 4 costs 12 % on nu
    double stop_fraction = 0.0;   // 0.8 for strength runs
    double window_lo = 0.5;       // elastic window (fractions of the largest strain before the peak,
    double window_hi = 1.0;       // or of the peak stress after one): the upper half skips the seating
    double rate(double E, double density, double length) const {
        return strain_rate > 0.0 ? strain_rate : strain_per_transit * std::sqrt(E / density) / length;
    }
};

// How the calibration sample is bonded and relaxed.
inline specimen::BondingSpec calibration_bonding(int threads, double damping = 0.7) {
    specimen::BondingSpec s;
    s.gap_ratio = 0.01;
    s.min_bonds = 2;
    s.rattlers = specimen::Rattlers::drop;  // free discs would be shot out by the platens
    s.walls = s.presettle = false;
    s.damping = damping;
    s.relax_ratio = 1e-4;
    s.threads = threads;
    return s;
}

// What every test of one calibration shares.
struct CalibrationSample {
    specimen::Packing packing;  // the packing with sigma_0 installed, less its rattlers
    std::size_t rattlers = 0;   // discs dropped (fewer than min_bonds bonds)
    specimen::BondingSpec bonding;
    specimen::StressInstallReport installed;  // wall stress of the packing before/after sigma_0
    std::filesystem::path run_dir{};  // CSV of every run here when set
};

// PFC's genesis order: sigma_0 installed between the packing's walls (unbonded, in `mat`: the
// first calibration material), floaters dropped, then each test bonds the result.
inline CalibrationSample make_calibration_sample(const specimen::Packing& packed, const specimen::BondingSpec& bonding,
                                                 const specimen::BondedMaterial& mat = {}) {
    CalibrationSample s;
    s.bonding = bonding;
    s.packing = specimen::drop_rattlers(specimen::installed_packing(packed, mat, bonding, &s.installed), bonding,
                                        &s.rattlers);
    return s;
}

// A fresh bonded model of the sample, at rest.
inline specimen::MatrixModel make_calibration_specimen(const CalibrationSample& s, const specimen::BondedMaterial& m) {
    auto model = specimen::make_matrix_specimen(s.packing, m, s.bonding);
    for (auto& v : model.particles().velocity) v.setZero();
    return model;
}

namespace detail {
template <class M>
void set_step(M& model, double factor) {
    if (factor <= 1.0) model.use_critical_fraction(factor);
    else model.set_time_step(factor * model.critical_time_step().dt, {.safety = 1.0, .density_scaling = true});
}
}  // namespace detail

// One compression test of a fresh specimen of `m` (records dropped to keep memory small; they
// are on disk when the sample has a run_dir).
inline CompressionResult compression_test(const CalibrationSample& s, const specimen::BondedMaterial& m,
                                          const LoadSettings& load, const std::string& label,
                                          std::size_t* bonds = nullptr) {
    auto model = make_calibration_specimen(s, m);
    if (bonds) *bonds = model.pair_set<law::ParallelBond>().active_count();
    const double H = s.packing.height;
    UniaxialCompressionOptions c;
    c.axis = 1;
    c.wall_velocity = 0.5 * load.rate(m.contact_modulus, m.density, H) * H;
    c.target_strain = load.target_strain;
    c.stop_fraction = load.stop_fraction;
    c.window_lo = load.window_lo;
    c.window_hi = load.window_hi;
    c.label = label;
    c.progress = c.warn = false;  // the calibration reports through its log
    if (!s.run_dir.empty()) c.csv = s.run_dir / (label + ".csv");
    UniaxialCompression test(model, c);
    detail::set_step(model, load.dt_factor);
    auto r = test.run();
    r.records.clear();
    r.records.shrink_to_fit();
    return r;
}

inline ShearResult shear_test(const CalibrationSample& s, const specimen::BondedMaterial& m, const LoadSettings& load,
                              const std::string& label) {
    auto model = make_calibration_specimen(s, m);
    DirectShearOptions o;
    o.shear_rate = load.rate(m.contact_modulus, m.density, s.packing.height);
    o.target_strain = load.target_strain;
    o.stop_fraction = load.stop_fraction;
    o.window_lo = load.window_lo;
    o.window_hi = load.window_hi;
    o.label = label;
    o.progress = o.warn = false;
    if (!s.run_dir.empty()) o.csv = s.run_dir / (label + ".csv");
    DirectShear test(model, o);
    detail::set_step(model, load.dt_factor);
    auto r = test.run();
    r.records.clear();
    return r;
}

// The small-strain elastic constants of a fresh specimen of `m` (homogeneous_strain.hpp), the
// calibration's elastic measure: at the 1e-3 strains of the platen and shear tests a bonded
// packing with locked-in contact forces is bimodular (contacts open in tension, close in
// compression), so those tests disagree on G = E/(2(1+nu)); the tangent at ~1e-5 does not.
// E and nu of the isotropic part (TangentStiffness::isotropic_part).
struct ElasticProbe {
    double E = NAN, nu = NAN, G = NAN;  // Pa, -, Pa (G = C66, measured, not derived)
    TangentStiffness tangent;
    long steps = 0;
    double wall_seconds = 0.0;
};

// `workers`: probes run side by side (tangent_stiffness), sharing the sample's threads.
inline ElasticProbe elastic_probe(const CalibrationSample& s, const specimen::BondedMaterial& m,
                                  const HomogeneousStrainOptions& o, double dt_factor, int workers = 1) {
    const auto t0 = std::chrono::steady_clock::now();
    auto model = make_calibration_specimen(s, m);
    detail::set_step(model, dt_factor);
    ElasticProbe r;
    r.tangent = tangent_stiffness(model, o, workers);
    const auto& t = r.tangent;
    const auto iso = t.isotropic_part();
    r.E = iso.E, r.nu = iso.nu;
    r.G = t.C66;
    for (const auto& p : t.probes) r.steps += p.relax_steps + o.ramp_steps;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

// The same over several samples (realisations of one size): the mean of each constant, so a
// calibration on it meets the targets on average, not on one seed; `each` gets every sample's.
inline ElasticProbe elastic_probe(std::span<const CalibrationSample> samples, const specimen::BondedMaterial& m,
                                  const HomogeneousStrainOptions& o, double dt_factor,
                                  std::vector<ElasticProbe>* each = nullptr, int workers = 1) {
    if (samples.empty()) throw InvalidArgument("elastic_probe: no samples");
    ElasticProbe mean{0.0, 0.0, 0.0, {}, 0, 0.0};
    mean.tangent.C11 = mean.tangent.C22 = mean.tangent.C12 = mean.tangent.C66 = 0.0;
    if (each) each->clear();
    const double w = 1.0 / static_cast<double>(samples.size());
    for (const auto& s : samples) {
        const auto p = elastic_probe(s, m, o, dt_factor, workers);
        mean.E += w * p.E, mean.nu += w * p.nu, mean.G += w * p.G;
        mean.tangent.C11 += w * p.tangent.C11, mean.tangent.C22 += w * p.tangent.C22;
        mean.tangent.C12 += w * p.tangent.C12, mean.tangent.C66 += w * p.tangent.C66;
        mean.steps += p.steps, mean.wall_seconds += p.wall_seconds;
        if (each) each->push_back(p);
    }
    return mean;
}

}  // namespace crackle::protocol
