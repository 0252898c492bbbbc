#pragma once
// Automated calibration of the bonded-disc micro-parameters to macro targets (paper 3.2-3.3,
// Figs 6-7), the step the paper did by hand.
//
// Parameterisation (one modulus, one ratio, as Eq 24 ties particles and bonds;
// specimen::BondedMaterial::tied):
//   E_c  contact modulus, Pa. Particle kn = 2 E_c t (N/m, t = 1 m), so the series contact of two
//        particles is E_c t (Eqs 3-4); bond effective_modulus = E_c, i.e. k̄n = E_c / (r_i + r_j)
//        (PFC's deformability rule; k̄n A = E_c t for equal radii). `kn` in the outputs is E_c.
//   α    kn/ks of the particles and of the bonds (Eq 24).
//   σ̄c = τ̄c, the bond strength (3.3). Contact friction 0.5 (not calibrated).
// Procedure:
// Elastic measure: the small-strain tangent stiffness of a homogeneous strain probe
// (calibration_sample.hpp elastic_probe), not the platen test: at the platen test's 1e-3 the
// packing is bimodular (E there is ~5 % high, direct shear's G ~6 % low; reference README §9).
//  0. The packing gets sigma_0 installed and loses its floaters before any test
//     (make_calibration_sample; specimen/installed_stress.hpp).
//  1. ν: measured ν(α) rises monotonically with α (Fig 6a) and does not depend on E_c (Fig 6b),
//     so α is the root of ν(α) - ν_target, found by Brent's method (numeric/root_finding.hpp)
//     on a bracket that is widened outward until ν changes sign, to |ν - ν_t| <= tol ν_t. A
//     relation that is not monotone on the sample (small samples scatter) ends the calibration
//     with the evaluations seen.
//  2. E: at fixed α the macro E is proportional to E_c (every stiffness scales with it), so
//     E_c <- E_c E_target / E(α*) and one verification run; repeated (rarely) while the error is
//     above tol. Still outside after max_rescales rounds: CalibrationError.
//  3. G (a prediction, not a target; 1.24 GPa for the matrix): the probe's C66, and a direct
//     shear test (protocol/direct_shear.hpp); a platen test of the calibrated parameters is run
//     too, so the result shows both routes beside E/(2(1+ν)).
//  4. Strength (matrix): compression to failure (stop at 80 % post-peak) at the target over the
//     expected ratio Y/σ̄c; within strength_tolerance of the target it is the result. Else runs
//     at strength_factors x its prediction (side by side); a run within the tolerance is the
//     result, else a least-squares line Y(σ̄c), σ̄c* = (Y_target - b)/a, and verification runs;
//     the verified strength must be within strength_tolerance of the target, else
//     CalibrationError.
// Options and results: protocol/calibration_options.hpp; samples and single tests:
// protocol/calibration_sample.hpp. The library never prints:
// progress goes to CalibrationOptions::log, warnings into the result.
#include "crackle/core/error.hpp"
#include "crackle/core/task_pool.hpp"
#include "crackle/law/mohr_coulomb.hpp"
#include "crackle/materials/paper.hpp"
#include "crackle/numeric/root_finding.hpp"
#include "crackle/protocol/calibration_options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::protocol {

namespace detail {
inline void log(const CalibrationOptions& o, std::string_view line) {
    static std::mutex one_line_at_a_time;  // tests side by side log as they finish
    if (!o.log) return;
    const std::scoped_lock lock(one_line_at_a_time);
    o.log(line);
}
inline bool within(double v, double target, double tol) { return std::abs(v / target - 1.0) <= tol; }

// The sample with its tests' models on `threads` threads (the tests give the same bits on any).
inline CalibrationSample on_threads(const CalibrationSample& s, int threads) {
    auto c = s;
    c.bonding.threads = threads;
    return c;
}

// One strength test: compression to failure of `m` at bond strength `s`, logged; `index` is its
// place in CalibrationResult::evaluations (its label and CSV name), fixed before it runs so that
// tests side by side are named as they would be one after another.
inline Evaluation strength_run(const CalibrationSample& pk, const CalibrationOptions& o, specimen::BondedMaterial m,
                               double s, std::size_t index, int threads) {
    m.set_bond_strength(s);
    const auto label = fmt::format("strength_{:02d}", index);
    auto r = compression_test(on_threads(pk, threads), m, o.strength, label);
    log(o, fmt::format("{}: bond strength {:.4g} MPa -> peak {:.4g} MPa at axial strain {:.3e} (at any step {:.4g}; {}, "
                       "{:.1f} s)",
                       label, s * 1e-6, r.peak_stress * 1e-6, r.peak_axial_strain, r.peak_stress_any_step * 1e-6,
                       to_string(r.stop), r.wall_seconds));
    return {CalibrationStage::strength, m, std::move(r)};
}
inline double first_bond_strength(const CalibrationOptions& o) {
    if (o.first_bond_strength > 0.0) return o.first_bond_strength;
    const double ratio = o.expected_strength_ratio > 0.0 ? o.expected_strength_ratio
                                                         : expected_strength_ratio_for(o.bond_gap_ratio);
    return o.targets.strength / ratio;
}
// σ̄c* from one run (s0, y0): the line through it with intercept share x the target Y; through
// the origin where that line would not rise.
inline double predicted_bond_strength(double s0, double y0, double Y, double share) {
    const double b = share * Y;
    return y0 > 2.0 * b ? s0 * (Y - b) / (y0 - b) : s0 * Y / y0;
}
}  // namespace detail

// Steps 1-2: α for ν, then E_c for E, on the mean over the samples (one, or several seeds of
// one size). Evaluations are appended to `res`; throws CalibrationError when E or ν ends
// outside the tolerance.
inline void calibrate_elastic(std::span<const CalibrationSample> pk, double density, const CalibrationOptions& o,
                              CalibrationResult& res) {
    const auto& t = o.targets;
    auto m = first_material(o, density);
    auto run = [&](const specimen::BondedMaterial& mp, CalibrationStage stage) -> const CompressionResult& {
        const auto label = fmt::format("{}_{:02d}", to_string(stage), res.evaluations.size());
        const auto p = elastic_probe(pk, mp, o.probe, o.probe_dt_factor, &res.per_sample, o.concurrent_tests);
        CompressionResult r;
        r.youngs_modulus = p.E, r.poisson_ratio = p.nu, r.steps = p.steps, r.wall_seconds = p.wall_seconds;
        r.quasi_static = true;  // static: each probe is relaxed to o.probe.relax_ratio
        detail::log(o, fmt::format("{}: alpha = {:.5g}, E_c = {:.5g} GPa -> E = {:.5g} GPa, nu = {:.5f}, C66 = {:.5g} "
                                   "GPa (probe, {} steps, {:.1f} s)",
                                   label, mp.contact_stiffness_ratio, mp.contact_modulus * 1e-9, p.E * 1e-9, p.nu,
                                   p.G * 1e-9, p.steps, p.wall_seconds));
        res.tangent = p.tangent;
        res.evaluations.push_back({stage, mp, std::move(r)});
        return res.evaluations.back().result;
    };
    numeric::RootResult nu_root;
    try {
        nu_root = numeric::find_root_expanding(
            [&](double alpha) {
                m.set_stiffness_ratio(alpha);
                return run(m, CalibrationStage::poisson).poisson_ratio - t.poisson_ratio;
            },
            o.alpha_lo, o.alpha_hi, o.alpha_min, o.alpha_max,
            {.f_tolerance = o.tolerance * t.poisson_ratio, .x_tolerance = 1e-4, .max_evaluations = o.max_evaluations});
    } catch (const std::exception& e) {  // the finder's message lists alpha -> nu - target of every test
        throw CalibrationError(fmt::format("calibration: no alpha gives nu = {} on this sample: {}", t.poisson_ratio,
                                           e.what()), res);
    }
    m.set_stiffness_ratio(nu_root.root);
    // The evaluation at the root gives E at this α. Then rounds of E_c <- E_c E_t / E, with a
    // secant step of α on ν (slope from the two ν-stage points nearest the root) when the
    // verification shows ν drifted out of tolerance (it moves slightly with E_c through the
    // loading rate relative to the wave speed).
    double E = NAN, nu = NAN, slope = NAN;
    struct Point { double distance, alpha, nu; };
    std::vector<Point> pts;
    for (const auto& e : res.evaluations) {
        const double a = e.material.contact_stiffness_ratio;
        if (a == m.contact_stiffness_ratio && e.material.contact_modulus == m.contact_modulus)
            E = e.result.youngs_modulus, nu = e.result.poisson_ratio;
        if (e.stage == CalibrationStage::poisson) pts.push_back({std::abs(a - nu_root.root), a, e.result.poisson_ratio});
    }
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.distance < b.distance; });
    for (std::size_t k = 1; k < pts.size() && !std::isfinite(slope); ++k)
        if (pts[k].alpha != pts[0].alpha) slope = (pts[k].nu - pts[0].nu) / (pts[k].alpha - pts[0].alpha);
    const auto ok = [&](double v, double target) { return detail::within(v, target, o.tolerance); };
    for (int k = 0; k < o.max_rescales && !(ok(E, t.youngs_modulus) && ok(nu, t.poisson_ratio)); ++k) {
        if (!ok(nu, t.poisson_ratio) && std::isfinite(slope) && slope > 0.0)
            m.set_stiffness_ratio(std::clamp(m.contact_stiffness_ratio + (t.poisson_ratio - nu) / slope, o.alpha_min,
                                             o.alpha_max));
        m.set_modulus(m.contact_modulus * t.youngs_modulus / E);
        const auto& r = run(m, CalibrationStage::modulus);
        E = r.youngs_modulus, nu = r.poisson_ratio;
    }
    res.material = m;
    res.E = E;
    res.nu = nu;
    res.elastic_converged = ok(E, t.youngs_modulus) && ok(nu, t.poisson_ratio);
    if (!res.elastic_converged)
        throw CalibrationError(
            fmt::format("calibration: E = {:.4g} GPa ({:+.2f} %), nu = {:.4f} ({:+.2f} %) after {} rescale rounds: "
                        "outside the tolerance {:.3g} % of the targets (small samples scatter: nu moves by a few % "
                        "between near-identical runs below ~20 um; use a larger sample or raise max_rescales)",
                        E * 1e-9, 100 * (E / t.youngs_modulus - 1), nu, 100 * (nu / t.poisson_ratio - 1),
                        o.max_rescales, 100 * o.tolerance), res);
}

inline void calibrate_elastic(const CalibrationSample& pk, double density, const CalibrationOptions& o,
                              CalibrationResult& res) {
    calibrate_elastic(std::span<const CalibrationSample>(&pk, 1), density, o, res);
}

namespace detail {
// The strength run nearest the target among those within the tolerance, if any.
inline const Evaluation* strength_within(const CalibrationResult& res, double Y, double tol) {
    const Evaluation* best = nullptr;
    for (const auto& e : res.evaluations)
        if (e.stage == CalibrationStage::strength && within(e.result.peak_stress, Y, tol) &&
            (!best || std::abs(e.result.peak_stress - Y) < std::abs(best->result.peak_stress - Y)))
            best = &e;
    return best;
}
}  // namespace detail

// Step 4: strength against bond strength. The first run (at the expected ratio); if it is within
// strength_tolerance of the target it is the calibration (verified: it was run). Else the
// strength_factors runs side by side around its prediction; a run within the tolerance is the
// result, else a least-squares line over them, its root and verification runs. Throws
// CalibrationError when the verified strength misses the target by more than the tolerance.
// `first`: the run at detail::first_bond_strength(o) when the caller already has it (calibrate
// runs it beside the comparison tests).
inline void calibrate_strength(const CalibrationSample& pk, const CalibrationOptions& o, CalibrationResult& res,
                               std::optional<Evaluation> first = std::nullopt) {
    const double Y = require_positive("target strength (Pa)", o.targets.strength);
    const auto m = res.material;
    const double s0 = detail::first_bond_strength(o);
    if (!first) first = detail::strength_run(pk, o, m, s0, res.evaluations.size(), o.threads);
    const double y0 = first->result.peak_stress;
    res.evaluations.push_back(std::move(*first));
    if (!(y0 > 0.0))
        throw CalibrationError(fmt::format("calibration: the first strength run (bond strength {:.4g} MPa) carried "
                                           "no load (peak {} Pa)", s0 * 1e-6, y0), res);
    std::vector<double> xs{s0}, ys{y0};
    const double guess = detail::predicted_bond_strength(s0, y0, Y, o.strength_intercept_share);
    if (!detail::within(y0, Y, o.strength_tolerance)) {
        const auto& factors = o.strength_factors;
        const auto share = share_threads(factors.size(), o.concurrent_tests, o.threads);
        const std::size_t n0 = res.evaluations.size();
        auto spread = run_jobs(factors.size(), share.workers, [&](std::size_t k) {
            return detail::strength_run(pk, o, m, factors[k] * guess, n0 + k, share.threads_per_job);
        });
        for (auto& e : spread) {
            xs.push_back(e.material.tensile_strength), ys.push_back(e.result.peak_stress);
            res.evaluations.push_back(std::move(e));
        }
    }
    if (const auto* hit = detail::strength_within(res, Y, o.strength_tolerance)) {
        res.strength = hit->result.peak_stress;
        res.material.set_bond_strength(hit->material.tensile_strength);
    } else {
        // The line over every point so far, its root, a verification run; the run joins the fit
        // and the step repeats while the verified strength is off by more than
        // strength_tolerance (the scatter of a small sample's peak is a few %, so the line is
        // refitted, not chased).
        for (int k = 0; k <= o.max_strength_iterations; ++k) {
            res.strength_line = fit_line(xs, ys);
            double s = (Y - res.strength_line.intercept) / res.strength_line.slope;
            if (!(s > 0.0) || !std::isfinite(s)) s = guess;
            res.evaluations.push_back(detail::strength_run(pk, o, m, s, res.evaluations.size(), o.threads));
            res.strength = res.evaluations.back().result.peak_stress;
            res.material.set_bond_strength(s);
            xs.push_back(s), ys.push_back(res.strength);
            if (detail::within(res.strength, Y, o.strength_tolerance)) break;
        }
    }
    res.strength_line = fit_line(xs, ys);  // NaN after one run: no line, and none is drawn
    res.strength_calibrated = detail::within(res.strength, Y, o.strength_tolerance);
    if (!res.strength_calibrated)
        throw CalibrationError(
            fmt::format("calibration: strength {:.4g} MPa against the target {:.4g} MPa ({:+.1f} %, tolerance {:.3g} %) "
                        "at bond strength {:.4g} MPa after {} strength runs (line: slope {:.4g}, intercept {:.4g} MPa); "
                        "the sample is too small for its peak to follow the bond strength",
                        res.strength * 1e-6, Y * 1e-6, 100 * (res.strength / Y - 1), 100 * o.strength_tolerance,
                        res.material.tensile_strength * 1e-6, xs.size(), res.strength_line.slope,
                        res.strength_line.intercept * 1e-6), res);
}

// The whole calibration on packings straight from pack_radius_expansion: E and ν on their mean
// (several seeds of one size: the targets met on average over realisations), the comparison
// and strength tests on the first.
inline CalibrationResult calibrate(std::span<const specimen::Packing> packings, double density,
                                   const CalibrationOptions& o) {
    check(o);
    require_positive("calibration density", density);
    if (packings.empty()) throw InvalidArgument("calibrate: no packings");
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<CalibrationSample> samples;
    for (const auto& p : packings) samples.push_back(calibration_sample(p, density, o));
    const auto& pk = samples.front();
    if (!o.run_dir.empty()) std::filesystem::create_directories(o.run_dir);
    CalibrationResult res;
    res.targets = o.targets;
    res.spatial_order = o.spatial_order;
    res.bond_gap_ratio = o.bond_gap_ratio;
    res.particles = pk.packing.size();
    res.rattlers = pk.rattlers;
    res.installed = pk.installed;
    if (o.targets.poisson_ratio >= 1.0 / 3.0)
        res.warnings.push_back(fmt::format("target nu = {} is at or above 1/3, the hexagonal-lattice limit (ks -> 0); "
                                           "a random disc packing may exceed it a little but the search may fail",
                                           o.targets.poisson_ratio));
    calibrate_elastic(samples, density, o, res);
    res.G_probe = res.tangent.C66;  // the last probe is the calibrated parameters'
    res.G_isotropic = res.E / (2.0 * (1.0 + res.nu));
    // The tests after the elastic stage need only its result. On the critical path is the
    // strength chain (first run, then factor runs and verification if it misses); the first
    // strength run is started first, and direct shear and then the platen test run beside it on
    // the other worker, so they hold up no strength run while they take less time than it.
    const bool strength = std::isfinite(o.targets.strength);
    if (strength) require_positive("target strength (Pa)", o.targets.strength);
    struct SideBySide {
        std::optional<ShearResult> shear;
        std::optional<CompressionResult> platen;
        std::optional<Evaluation> strength;
    };
    enum class Job { shear, platen, first_strength };
    std::vector<Job> jobs;
    if (strength) jobs.push_back(Job::first_strength);
    if (o.comparison_tests) jobs.push_back(Job::shear), jobs.push_back(Job::platen);
    // Two workers at most: the strength run on one, the comparison tests one after the other on
    // the second, so with more threads the strength run gets its share of them.
    const auto share = share_threads(std::min<std::size_t>(jobs.size(), 2), o.concurrent_tests, o.threads);
    const std::size_t first_strength_index = res.evaluations.size();
    auto done = run_jobs(jobs.size(), share.workers, [&](std::size_t k) {
        SideBySide r;
        if (jobs[k] == Job::shear)
            r.shear = shear_test(detail::on_threads(pk, share.threads_per_job), res.material, o.shear, "shear");
        if (jobs[k] == Job::platen)
            r.platen = compression_test(detail::on_threads(pk, share.threads_per_job), res.material, o.elastic, "platen");
        if (jobs[k] == Job::first_strength)
            r.strength = detail::strength_run(pk, o, res.material, detail::first_bond_strength(o), first_strength_index,
                                              share.threads_per_job);
        return r;
    });
    std::optional<Evaluation> first_strength;
    for (auto& d : done) {
        if (d.shear) res.shear = std::move(*d.shear);
        if (d.platen) res.platen = std::move(*d.platen);
        if (d.strength) first_strength = std::move(d.strength);
    }
    if (strength) {
        calibrate_strength(pk, o, res, std::move(first_strength));
        res.cohesion = law::mohr_coulomb_cohesion(o.targets.strength, materials::interface_friction_angle);
    }
    if (o.comparison_tests) {
        res.G = res.shear.shear_modulus;
        res.bonds = res.platen.bonds;
        res.all_quasi_static = res.all_quasi_static && res.shear.quasi_static && res.platen.quasi_static;
        detail::log(o, fmt::format("G: direct shear {:.4g} GPa, probe C66 {:.4g} GPa, E/(2(1+nu)) {:.4g} GPa; platen "
                                   "test E {:.4g} GPa, nu {:.4f}", res.G * 1e-9, res.G_probe * 1e-9,
                                   res.G_isotropic * 1e-9, res.platen.youngs_modulus * 1e-9, res.platen.poisson_ratio));
    } else {
        res.bonds = make_calibration_specimen(pk, res.material).pair_set<law::ParallelBond>().active_count();
    }
    if (!res.all_quasi_static)
        res.warnings.push_back("some tests were loaded too fast to be quasi-static (see evaluations.csv)");
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}
inline CalibrationResult calibrate(const specimen::Packing& packed, double density, const CalibrationOptions& o) {
    return calibrate(std::span<const specimen::Packing>(&packed, 1), density, o);
}

}  // namespace crackle::protocol
