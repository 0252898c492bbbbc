#pragma once
// Automated calibration of the bonded-disc micro-parameters to macro targets (paper 3.2-3.3,
// Figs 6-7), the step the paper did by hand.
//
// Parameterisation (one modulus, one ratio, as Eq 24 ties particles and bonds):
//   E_c  contact modulus, Pa. Particle kn = 2 E_c t (N/m, t = 1 m), so the series contact of two
//        particles is E_c t (Eqs 3-4); bond effective_modulus = E_c, i.e. k̄n = E_c / (r_i + r_j)
//        (PFC's deformability rule; k̄n A = E_c t for equal radii). `kn` in the outputs is E_c.
//   α    kn/ks of the particles and of the bonds (Eq 24).
//   σ̄c = τ̄c, the bond strength (3.3). Contact friction 0.5 (not calibrated).
// Procedure:
//  1. ν: measured ν(α) rises monotonically with α (Fig 6a) and does not depend on E_c (Fig 6b),
//     so α is the root of ν(α) - ν_target, found by Brent's method (numeric/root_finding.hpp)
//     on a bracket that is widened outward until ν changes sign, to |ν - ν_t| <= tol ν_t.
//  2. E: at fixed α the macro E is proportional to E_c (every stiffness scales with it), so
//     E_c <- E_c E_target / E(α*) and one verification run; repeated (rarely) while the error is
//     above tol.
//  3. G: a direct shear test (protocol/direct_shear.hpp) with the calibrated parameters predicts
//     G, compared with the experimental 1.24 GPa of the matrix (not a calibration target).
//  4. Strength (matrix): compression to failure (stop at 80 % post-peak) for a few bond strengths,
//     a least-squares line Y(σ̄c), σ̄c* = (Y_target - b)/a, and one verification run.
// Each test runs on a fresh model built from the same packing (so every evaluation starts
// from the same state), bonded where discs touch and relaxed to equilibrium (release_packing).
#include "crackle/core/error.hpp"
#include "crackle/integrate/damping.hpp"
#include "crackle/integrate/leapfrog.hpp"
#include "crackle/law/linear_contact.hpp"
#include "crackle/law/mohr_coulomb.hpp"
#include "crackle/law/parallel_bond.hpp"
#include "crackle/model.hpp"
#include "crackle/neighbour/cell_list.hpp"
#include "crackle/numeric/root_finding.hpp"
#include "crackle/protocol/direct_shear.hpp"
#include "crackle/protocol/uniaxial_compression.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace crackle::protocol {

// The paper's matrix/fibre composition: linear contact and parallel bond in parallel.
using BondedDiscModel = Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact, law::ParallelBond>,
                              integrate::Leapfrog<damping::Local>>;

struct MicroParameters {
    double contact_modulus = 4e9;  // E_c, Pa (the outputs' kn)
    double alpha = 5.0;            // kn/ks of particles and bonds
    double bond_strength = INFINITY;  // σ̄c = τ̄c, Pa
    double friction = 0.5;
    double radius_multiplier = 1.0;
    double particle_kn() const { return 2.0 * contact_modulus * Ball<2>::thickness; }  // N/m
};

// Macro targets. Eqs 22-23 as the paper applies them to Table 1 (see reference README §2:
// they are the inverse of the plane-strain map; consistent 2D constants would be
// E' = E/(1-ν²), ν' = ν/(1-ν), i.e. 3.82 GPa and 0.54 for the epoxy, beyond any disc packing).
struct Targets {
    double youngs_modulus = NAN;  // Pa
    double poisson_ratio = NAN;
    double shear_modulus = NAN;   // Pa, compared only
    double strength = NAN;        // Pa, uniaxial compressive strength; NaN: not calibrated
    double paper_E = NAN, paper_nu = NAN, paper_G = NAN;  // the paper's DEM values (Table 3)
    bool paper_targets = true;  // false once E or nu is overridden: the paper's errors then do not apply
};
inline double paper_plane_nu(double nu) { return nu / (1.0 + nu); }             // Eq 22
inline double paper_plane_E(double E, double nu) { return E * (1.0 - paper_plane_nu(nu) * paper_plane_nu(nu)); }  // Eq 23
inline Targets matrix_targets() { return {3.12e9, 0.259, 1.24e9, 120e6, 3.16e9, 0.262, 1.21e9}; }
inline Targets fibre_targets() { return {71.96e9, 0.166, NAN, NAN, 72.2e9, 0.170, NAN}; }

// How each test loads the specimen. The rate is a strain rate: the platens approach at
// rate x gap (each wall at half), the shear boundary at gamma-dot = rate. Given as strain per
// wave transit (strain_rate = 0), rate = strain_per_transit x c / L with c = sqrt(E_c /
// density) (the contact modulus as the stiffness scale) and L the sample height: the
// quasi-static error depends on that number, not on the rate alone; and with the time step a
// fraction of the critical one, a test with E_c scaled is then the same test step for step
// (so ν is exactly independent of E_c and E exactly proportional to it, Fig 6b) (bench/time_step_error: on a 16 um sample 3e-5 per transit, 3e3/s, costs E and
// nu < 0.1 %; 1e-4 costs 6-11 %; the peak strength moves ~1 % up to 3e-4).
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

struct CalibrationOptions {
    Targets targets = matrix_targets();
    double tolerance = 0.005;     // relative, on ν and on E (the aim is 1 %)
    double alpha_lo = 2.0, alpha_hi = 4.0;     // first bracket of α
    double alpha_min = 1.0, alpha_max = 64.0;  // limits of the outward search
    double initial_modulus = 0.0;  // first E_c; 0: the target E
    double friction = 0.5;
    int max_evaluations = 12;      // of ν(α)
    int max_rescales = 3;          // E rescale + verify rounds
    LoadSettings elastic{};
    LoadSettings shear{};
    LoadSettings strength{0.0, 3e-4, 0.15, 2.0, 0.8, 0.1, 0.5};
    std::vector<double> strength_factors{1.0, 1.15};  // x the first prediction of σ̄c* (through the origin)
    double strength_tolerance = 0.02;  // relative, on the verified strength
    int max_strength_iterations = 2;   // extra fit + verify rounds
    double first_bond_strength = 0.0;  // σ̄c of the first strength run; 0: 0.6 x target strength
    bool release = false;          // true: release the packing before bonding (see release_packing)
    double relax_ratio = 1e-4;     // without release: unbalanced-force ratio after bonding
    double relax_overlap = 1e-4;   // release until every overlap is below this x a radius
    long relax_steps = 20000;
    double bond_gap = 0.01;        // bond pairs closer than this x the smallest radius
    double damping = 0.7;
    int threads = 1;
    bool progress = true;
    std::filesystem::path run_dir{};  // CSV of every run here when set
};

struct Evaluation {  // one compression test
    std::string stage;  // "nu", "E", "strength"
    MicroParameters micro;
    CompressionResult result;  // records dropped to keep memory small (kept on disk via run_dir)
};

struct CalibrationResult {
    MicroParameters micro;  // calibrated
    double E = NAN, nu = NAN, G = NAN, strength = NAN;  // of the calibrated parameters
    bool elastic_converged = false;  // E and nu both within the tolerance
    bool strength_calibrated = false;
    LinearFit strength_line;  // peak stress against bond strength
    double cohesion = NAN;    // Eq 25 of the strength target, φ = 23°
    std::vector<Evaluation> evaluations;
    ShearResult shear;
    bool all_quasi_static = true;
    double wall_seconds = 0.0;
    std::size_t particles = 0, bonds = 0;
    Targets targets;
};

// A packing ready for bonding: the pairs to bond are those touching in the packed state
// (closer than bond_gap x the smallest radius); discs with fewer than two bonds are dropped.
// Positions: by default the packed ones, with the packing's contact forces locked in (PFC's
// practice): each test's fresh model is relaxed after bonding (relax_ratio) until contacts in
// compression and bonds in tension balance, a self-stressed state that stays put. With
// `release`, the packing is first cycled free of its walls until the overlaps vanish (no
// locked-in force), which leaves contacts only touching: they close in compression and open in
// tension, and the measured nu comes out far higher (0.57 at alpha = 2 against 0.22 locked-in,
// 20 um sample), well above the paper's 0.26 at alpha = 5.
struct BondedPacking {
    specimen::Packing packing;     // released positions
    std::vector<IndexPair> pairs;  // to bond
    std::size_t rattlers = 0;      // discs of the packing with fewer than 2 bonds, dropped
};

inline BondedPacking release_packing(const specimen::Packing& pk, double modulus, double density,
                                     const CalibrationOptions& o) {
    law::BondMaterial unused;  // no bonds yet: the composition only needs a material
    unused.effective_modulus = modulus;
    BondedDiscModel model{law::LinearContact({2.0 * modulus, 0.0, 0.0}), law::ParallelBond(unused)};
    model.integrator().damping = damping::Local(o.damping);
    model.set_threads(o.threads);
    for (std::size_t i = 0; i < pk.size(); ++i) model.add_particle({pk.position[i], pk.radius[i], density});
    model.use_critical_fraction(0.8);
    // Quenched relaxation: free of walls, with zero force there is no local damping, so the
    // discs would fly apart; velocities are zeroed every few steps instead, so each disc only
    // moves down its own force until the overlaps are gone.
    long used = 0;
    for (; o.release && used < o.relax_steps; used += 10) {
        model.run(10);
        for (auto& v : model.particles().velocity) v.setZero();
        if (used % 500 == 0) {
            const auto& set = model.pair_set<law::LinearContact>();
            double fmax = 0.0;
            for (std::size_t k = 0; k < set.size(); ++k) fmax = std::max(fmax, set.state[k].normal_force);
            if (fmax < o.relax_overlap * 2.0 * modulus * pk.radius.front()) break;
        }
    }
    if (o.progress) fmt::print(stderr, "[calibrate] packing released from its walls: {} steps\n", used);
    BondedPacking out{pk, {}, 0};
    double rmin = INFINITY;
    for (const double r : pk.radius) rmin = std::min(rmin, r);
    const auto pairs = specimen::pairs_within(pk, o.bond_gap * rmin);
    // Discs without a bond (rattlers of the packing) are dropped: free, they would be shot
    // out by the platens and dominate the kinetic energy of the quasi-static check ...
    // ... and so are discs held by a single bond, repeatedly: they swing about it when a
    // platen touches them (a mechanism, not elasticity).
    std::vector<char> keep(pk.size(), 1);
    for (bool changed = true; changed;) {
        std::vector<int> z(pk.size(), 0);
        for (const auto& [i, j] : pairs)
            if (keep[i] && keep[j]) ++z[i], ++z[j];
        changed = false;
        for (std::size_t i = 0; i < pk.size(); ++i)
            if (keep[i] && z[i] < 2) keep[i] = 0, changed = true;
    }
    std::vector<std::int64_t> index(pk.size(), -1);
    auto& q = out.packing;
    q.position.clear(), q.radius.clear(), q.phase.clear();
    for (std::size_t i = 0; i < pk.size(); ++i) {
        if (!keep[i]) continue;
        index[i] = static_cast<std::int64_t>(q.position.size());
        q.position.push_back(model.particles().position[i]);
        q.radius.push_back(pk.radius[i]);
        q.phase.push_back(pk.phase.empty() ? std::uint16_t{0} : pk.phase[i]);
    }
    for (const auto& [i, j] : pairs)
        if (index[i] >= 0 && index[j] >= 0)
            out.pairs.push_back({static_cast<std::uint32_t>(index[i]), static_cast<std::uint32_t>(index[j])});
    out.rattlers = pk.size() - q.size();
    return out;
}

// A fresh bonded model (bonds unloaded at the released positions).
inline BondedDiscModel make_specimen(const BondedPacking& bp, const MicroParameters& m, double density,
                                     const CalibrationOptions& o) {
    law::ContactMaterial c{m.particle_kn(), m.particle_kn() / m.alpha, m.friction};
    law::BondMaterial b;
    b.effective_modulus = m.contact_modulus;
    b.stiffness_ratio = m.alpha;
    b.tensile_strength = b.shear_strength = m.bond_strength;
    b.radius_multiplier = m.radius_multiplier;
    BondedDiscModel model{law::LinearContact(c), law::ParallelBond(b)};
    model.integrator().damping = damping::Local(o.damping);
    model.set_threads(o.threads);
    const auto& pk = bp.packing;
    for (std::size_t i = 0; i < pk.size(); ++i)
        model.add_particle({pk.position[i], pk.radius[i], density, pk.phase.empty() ? std::uint16_t{0} : pk.phase[i]});
    for (const auto& [i, j] : bp.pairs) model.bond<law::ParallelBond>(i, j);
    if (!o.release) {
        model.use_critical_fraction(0.8);
        double ratio = 0.0;
        const long used = specimen::cycle_until(model, o.relax_ratio, o.relax_steps, 100, &ratio);
        if (o.progress) fmt::print(stderr, "[calibrate] bonded specimen relaxed: {} steps, ratio {:.3g}\n", used, ratio);
        for (auto& v : model.particles().velocity) v.setZero();
    }
    return model;
}

namespace detail {
template <class M>
void set_step(M& model, double factor) {
    if (factor <= 1.0) model.use_critical_fraction(factor);
    else model.set_time_step(factor * model.critical_time_step().dt, {.safety = 1.0, .density_scaling = true});
}
inline std::size_t bond_count(const BondedDiscModel& m) { return m.pair_set<law::ParallelBond>().active_count(); }
}  // namespace detail

// One compression test of a fresh specimen with `m`.
inline CompressionResult compression_test(const BondedPacking& pk, const MicroParameters& m, double density,
                                          const LoadSettings& load, const CalibrationOptions& o,
                                          const std::string& label, std::size_t* bonds = nullptr) {
    auto model = make_specimen(pk, m, density, o);
    if (bonds) *bonds = detail::bond_count(model);
    UniaxialCompressionOptions c;
    c.axis = 1;
    c.wall_velocity = 0.5 * load.rate(m.contact_modulus, density, pk.packing.height) * pk.packing.height;
    c.target_strain = load.target_strain;
    c.stop_fraction = load.stop_fraction;
    c.window_lo = load.window_lo;
    c.window_hi = load.window_hi;
    c.label = label;
    c.progress = o.progress;
    c.warn = o.progress;
    if (!o.run_dir.empty()) c.csv = o.run_dir / (label + ".csv");
    UniaxialCompression test(model, c);
    detail::set_step(model, load.dt_factor);
    auto r = test.run();
    r.records.clear();
    r.records.shrink_to_fit();
    return r;
}

inline ShearResult shear_test(const BondedPacking& pk, const MicroParameters& m, double density,
                              const LoadSettings& load, const CalibrationOptions& o, const std::string& label) {
    auto model = make_specimen(pk, m, density, o);
    DirectShearOptions s;
    s.shear_rate = load.rate(m.contact_modulus, density, pk.packing.height);
    s.target_strain = load.target_strain;
    s.stop_fraction = load.stop_fraction;
    s.window_lo = load.window_lo;
    s.window_hi = load.window_hi;
    s.label = label;
    s.progress = o.progress;
    s.warn = o.progress;
    if (!o.run_dir.empty()) s.csv = o.run_dir / (label + ".csv");
    DirectShear test(model, s);
    detail::set_step(model, load.dt_factor);
    auto r = test.run();
    r.records.clear();
    return r;
}

inline void check(const CalibrationOptions& o) {
    require_positive("target E (Pa)", o.targets.youngs_modulus);
    require_in_range("target nu", o.targets.poisson_ratio, 1e-3, 0.999);
    require_in_range("calibration tolerance", o.tolerance, 1e-6, 0.2);
    if (!(0.0 < o.alpha_min && o.alpha_min <= o.alpha_lo && o.alpha_lo < o.alpha_hi && o.alpha_hi <= o.alpha_max))
        throw InvalidArgument(fmt::format("calibration: need 0 < alpha_min <= alpha_lo < alpha_hi <= alpha_max, got "
                                          "{} {} {} {}", o.alpha_min, o.alpha_lo, o.alpha_hi, o.alpha_max));
    if (o.targets.poisson_ratio >= 1.0 / 3.0)
        fmt::print(stderr, "note: target nu = {} is at or above 1/3, the hexagonal-lattice limit (ks -> 0); a random "
                           "disc packing may exceed it a little but the search may fail\n", o.targets.poisson_ratio);
}

struct RootEvaluationPoint {
    double distance, alpha, nu;
};

// Steps 1-2: α for ν, then E_c for E. Evaluations are appended to `res`.
inline void calibrate_elastic(const BondedPacking& pk, double density, const CalibrationOptions& o,
                              CalibrationResult& res) {
    const auto& t = o.targets;
    MicroParameters m;
    m.contact_modulus = o.initial_modulus > 0.0 ? o.initial_modulus : t.youngs_modulus;
    m.friction = o.friction;
    auto run = [&](const MicroParameters& mp, const std::string& stage) -> const CompressionResult& {
        const auto label = fmt::format("{}_{:02d}", stage, res.evaluations.size());
        auto r = compression_test(pk, mp, density, o.elastic, o, label, &res.bonds);
        if (o.progress)
            fmt::print(stderr, "[calibrate] {}: alpha = {:.5g}, E_c = {:.5g} GPa -> E = {:.5g} GPa, nu = {:.5f} "
                               "({:.1f} s{})\n", label, mp.alpha, mp.contact_modulus * 1e-9, r.youngs_modulus * 1e-9,
                       r.poisson_ratio, r.wall_seconds, r.quasi_static ? "" : ", NOT quasi-static");
        res.all_quasi_static = res.all_quasi_static && r.quasi_static;
        res.evaluations.push_back({stage, mp, std::move(r)});
        return res.evaluations.back().result;
    };
    const auto nu_root = numeric::find_root_expanding(
        [&](double alpha) {
            m.alpha = alpha;
            return run(m, "nu").poisson_ratio - t.poisson_ratio;
        },
        o.alpha_lo, o.alpha_hi, o.alpha_min, o.alpha_max,
        {.f_tolerance = o.tolerance * t.poisson_ratio, .x_tolerance = 1e-4, .max_evaluations = o.max_evaluations});
    m.alpha = nu_root.root;
    // The evaluation at the root gives E at this α. Then rounds of E_c <- E_c E_t / E, with a
    // secant step of α on ν (slope from the two ν-stage points nearest the root) when the
    // verification shows ν drifted out of tolerance (it moves slightly with E_c through the
    // loading rate relative to the wave speed).
    double E = NAN, nu = NAN, slope = NAN;
    std::vector<RootEvaluationPoint> pts;
    for (const auto& e : res.evaluations) {
        if (e.micro.alpha == m.alpha && e.micro.contact_modulus == m.contact_modulus)
            E = e.result.youngs_modulus, nu = e.result.poisson_ratio;
        if (e.stage == "nu") pts.push_back({std::abs(e.micro.alpha - m.alpha), e.micro.alpha, e.result.poisson_ratio});
    }
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.distance < b.distance; });
    for (std::size_t k = 1; k < pts.size() && !std::isfinite(slope); ++k)
        if (pts[k].alpha != pts[0].alpha) slope = (pts[k].nu - pts[0].nu) / (pts[k].alpha - pts[0].alpha);
    const auto ok = [&](double v, double target) { return std::abs(v / target - 1.0) <= o.tolerance; };
    for (int k = 0; k < o.max_rescales && !(ok(E, t.youngs_modulus) && ok(nu, t.poisson_ratio)); ++k) {
        if (!ok(nu, t.poisson_ratio) && std::isfinite(slope) && slope > 0.0)
            m.alpha = std::clamp(m.alpha + (t.poisson_ratio - nu) / slope, o.alpha_min, o.alpha_max);
        m.contact_modulus *= t.youngs_modulus / E;
        const auto& r = run(m, "E");
        E = r.youngs_modulus, nu = r.poisson_ratio;
    }
    res.micro = m;
    res.E = E;
    res.nu = nu;
    res.elastic_converged = ok(E, t.youngs_modulus) && ok(nu, t.poisson_ratio);
    if (!res.elastic_converged)
        fmt::print(stderr, "warning: [calibrate] E = {:.4g} GPa, nu = {:.4f} after {} rescale rounds: outside the "
                           "tolerance {} of the targets (small samples scatter: nu moves by a few % between "
                           "near-identical runs below ~20 um; use a larger sample or raise max_rescales)\n",
                   E * 1e-9, nu, o.max_rescales, o.tolerance);
}

// Step 4: strength against bond strength, a line, the root, one verification run.
inline void calibrate_strength(const BondedPacking& pk, double density, const CalibrationOptions& o,
                               CalibrationResult& res) {
    const double Y = o.targets.strength;
    require_positive("target strength (Pa)", Y);
    auto m = res.micro;
    auto run = [&](double s) {
        m.bond_strength = s;
        const auto label = fmt::format("strength_{:02d}", res.evaluations.size());
        auto r = compression_test(pk, m, density, o.strength, o, label);
        if (o.progress)
            fmt::print(stderr, "[calibrate] {}: bond strength {:.4g} MPa -> peak {:.4g} MPa at axial strain {:.3e} "
                               "({}, {:.1f} s)\n", label, s * 1e-6, r.peak_stress * 1e-6, r.peak_axial_strain,
                       to_string(r.stop), r.wall_seconds);
        const double peak = r.peak_stress;
        res.evaluations.push_back({"strength", m, std::move(r)});
        return peak;
    };
    const double s0 = o.first_bond_strength > 0.0 ? o.first_bond_strength : 0.6 * Y;
    const double y0 = run(s0);
    const double guess = s0 * Y / y0;  // through the origin first
    for (const double f : o.strength_factors) run(f * guess);
    std::vector<double> xs, ys;
    for (const auto& e : res.evaluations)
        if (e.stage == "strength") xs.push_back(e.micro.bond_strength), ys.push_back(e.result.peak_stress);
    // The line over every point so far, its root, a verification run; the run joins the fit
    // and the step repeats while the verified strength is off by more than strength_tolerance
    // (the scatter of a small sample's peak is a few %, so the line is refitted, not chased).
    double s = guess;
    for (int k = 0; k <= o.max_strength_iterations; ++k) {
        res.strength_line = fit_line(xs, ys);
        s = (Y - res.strength_line.intercept) / res.strength_line.slope;
        if (!(s > 0.0) || !std::isfinite(s)) s = guess;
        res.strength = run(s);
        res.micro.bond_strength = s;
        xs.push_back(s), ys.push_back(res.strength);
        if (std::abs(res.strength / Y - 1.0) <= o.strength_tolerance) break;
    }
    res.strength_line = fit_line(xs, ys);
    res.strength_calibrated = true;
}

// The whole calibration on a packing straight from pack_radius_expansion (released here).
inline CalibrationResult calibrate(const specimen::Packing& packed, double density, const CalibrationOptions& o) {
    check(o);
    const auto t0 = std::chrono::steady_clock::now();
    const auto pk = release_packing(packed, o.targets.youngs_modulus, density, o);
    if (!o.run_dir.empty()) std::filesystem::create_directories(o.run_dir);
    CalibrationResult res;
    res.targets = o.targets;
    res.particles = pk.packing.size();
    calibrate_elastic(pk, density, o, res);
    res.shear = shear_test(pk, res.micro, density, o.shear, o, "shear");
    res.G = res.shear.shear_modulus;
    res.all_quasi_static = res.all_quasi_static && res.shear.quasi_static;
    if (std::isfinite(o.targets.strength)) {
        calibrate_strength(pk, density, o, res);
        res.cohesion = law::mohr_coulomb_cohesion(o.targets.strength, 23.0 * std::numbers::pi / 180.0);
    }
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace crackle::protocol
