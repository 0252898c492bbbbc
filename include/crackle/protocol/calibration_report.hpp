#pragma once
// Outputs of a calibration (protocol/calibration.hpp):
//  - table3.csv / table3.md: the paper's Table 3 form (target, the paper's DEM, crackle, errors);
//  - parameters.json: the calibrated micro-parameters, flat, read by the RVE examples. Keys:
//      alpha                    kn/ks of particles and bonds (Eq 24)
//      contact_modulus_Pa       E_c: particle kn = 2 E_c t, bond effective modulus E_c
//      particle_kn_N_m, particle_ks_N_m   per particle (springs in series at a contact)
//      bond_effective_modulus_Pa, bond_stiffness_ratio, bond_radius_multiplier
//      bond_tensile_strength_Pa, bond_shear_strength_Pa   (null when not calibrated)
//      friction, density_kg_m3, E_Pa, nu (probe), G_Pa (direct shear), G_probe_Pa (C66),
//      strength_Pa (what the parameters gave)
//      bond_gap_ratio           the bonding rule of the calibration's samples (BondingSpec::gap_ratio):
//                               parameters belong to the bond network they were fitted on, so an
//                               RVE built from them bonds alike (specimen/rve_materials.hpp)
//  - evaluations.csv: every test the calibration ran (stage, parameters, results);
//  - fig6a_*.svg / fig6b_*.svg: E and nu against alpha and against kn (= E_c), from the
//    evaluations; fig7_strength.svg: peak strength against bond strength with the fitted line.
#include "crackle/io/file.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/plot.hpp"
#include "crackle/io/png.hpp"
#include "crackle/protocol/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace crackle::protocol {

// Signed relative error in %, NaN when either is missing.
inline double error_percent(double value, double target) { return 100.0 * (value / target - 1.0); }

struct Table3Row {
    std::string name, unit;
    double scale, target, paper, crackle;
};

inline std::vector<Table3Row> table3_rows(const CalibrationResult& r) {
    const auto& t = r.targets;
    std::vector<Table3Row> rows{{"E", "GPa", 1e-9, t.youngs_modulus, t.paper_E, r.E},
                                {"nu", "", 1.0, t.poisson_ratio, t.paper_nu, r.nu}};
    rows.push_back({"G (direct shear)", "GPa", 1e-9, t.shear_modulus, t.paper_G, r.G});
    rows.push_back({"G (probe C66)", "GPa", 1e-9, t.shear_modulus, t.paper_G, r.G_probe});
    rows.push_back({"E/(2(1+nu))", "GPa", 1e-9, t.shear_modulus, t.paper_G, r.G_isotropic});
    if (r.strength_calibrated) rows.push_back({"Y_c", "MPa", 1e-6, t.strength, NAN, r.strength});
    return rows;
}

inline void write_table3(const CalibrationResult& r, const std::filesystem::path& dir, const std::string& material) {
    const auto rows = table3_rows(r);
    std::string csv = "quantity,unit,target,paper_dem,paper_error_percent,crackle,crackle_error_percent\n";
    for (const auto& q : rows)
        csv += fmt::format("{},{},{},{},{:.3f},{},{:.3f}\n", q.name, q.unit, q.target * q.scale, q.paper * q.scale,
                           r.targets.paper_targets ? std::abs(error_percent(q.paper, q.target)) : NAN, q.crackle * q.scale,
                           std::abs(error_percent(q.crackle, q.target)));
    io::write_file_atomically(dir / "table3.csv", csv);
    std::string md = fmt::format("| {} | Target (Eqs 22-23 / Table 1) | Paper DEM | Paper error (%) | crackle | "
                                 "crackle error (%) |\n|---|---|---|---|---|---|\n", material);
    for (const auto& q : rows) {
        const auto num = [&](double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v * q.scale) : std::string("-"); };
        const auto err = [&](double v) {
            return std::isfinite(v) && std::isfinite(q.target) ? fmt::format("{:.2f}", std::abs(error_percent(v, q.target)))
                                                                : std::string("-");
        };
        md += fmt::format("| {}{} | {} | {} | {} | {} | {} |\n", q.name, q.unit.empty() ? "" : " (" + q.unit + ")",
                          num(q.target), num(q.paper), r.targets.paper_targets ? err(q.paper) : std::string("-"),
                          num(q.crackle), err(q.crackle));
    }
    md += fmt::format("\nalpha = kn/ks = {:.4g}, kn = E_c = {:.4g} GPa (particle kn = 2 E_c t = {:.4g} N/m), bond "
                      "strength = {}\n", r.material.contact_stiffness_ratio, r.material.contact_modulus * 1e-9, r.material.particle_kn(),
                      r.strength_calibrated ? fmt::format("{:.4g} MPa", r.material.tensile_strength * 1e-6)
                                            : std::string("not calibrated"));
    io::write_file_atomically(dir / "table3.md", md);
}

inline void write_parameters(const CalibrationResult& r, const std::filesystem::path& path) {
    const auto& m = r.material;
    io::JsonSummary j;
    j.set("alpha", m.contact_stiffness_ratio)
        .set("contact_modulus_Pa", m.contact_modulus)
        .set("particle_kn_N_m", m.particle_kn())
        .set("particle_ks_N_m", m.contact().ks)
        .set("bond_effective_modulus_Pa", m.bond_modulus)
        .set("bond_stiffness_ratio", m.bond_stiffness_ratio)
        .set("bond_radius_multiplier", m.radius_multiplier)
        .set("bond_tensile_strength_Pa", r.strength_calibrated ? m.tensile_strength : NAN)
        .set("bond_shear_strength_Pa", r.strength_calibrated ? m.shear_strength : NAN)
        .set("friction", m.friction)
        .set("density_kg_m3", m.density)
        .set("E_Pa", r.E)
        .set("nu", r.nu)
        .set("G_Pa", r.G)
        .set("G_probe_Pa", r.G_probe)
        .set("strength_Pa", r.strength)
        .set("bond_gap_ratio", r.bond_gap_ratio);
    j.write(path);
}

// E and nu of each sample (E_Pa_sample1, nu_sample1, ...; nu_projected_sample1, ... of the
// isotropic projection) and, over two or more, their relative spread (max - min)/mean, standard
// deviation and standard error of the mean (std/sqrt(n)).
inline void add_sample_spread(io::JsonSummary& j, const std::vector<ElasticProbe>& each) {
    j.set("samples", each.size());
    std::vector<double> E, nu, nu_projected;
    for (std::size_t k = 0; k < each.size(); ++k) {
        const double np = each[k].tangent.isotropic_projection().nu;
        j.set(fmt::format("E_Pa_sample{}", k + 1), each[k].E).set(fmt::format("nu_sample{}", k + 1), each[k].nu);
        j.set(fmt::format("nu_projected_sample{}", k + 1), np);
        E.push_back(each[k].E), nu.push_back(each[k].nu), nu_projected.push_back(np);
    }
    if (each.size() < 2) return;
    const auto put = [&](const std::string& name, const std::vector<double>& v) {
        const double n = static_cast<double>(v.size());
        double mean = 0.0, ss = 0.0;
        for (const double x : v) mean += x / n;
        for (const double x : v) ss += (x - mean) * (x - mean);
        const double sd = std::sqrt(ss / (n - 1.0)) / mean;
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        j.set(name + "_spread", (*hi - *lo) / mean).set(name + "_relative_std", sd).set(name + "_standard_error", sd / std::sqrt(n));
    };
    put("E", E);
    put("nu", nu);
    put("nu_projected", nu_projected);
}

inline io::JsonSummary summary_json(const CalibrationResult& r) {
    const auto& t = r.targets;
    io::JsonSummary j;
    j.set("E_Pa", r.E)
        .set("nu", r.nu)
        .set("G_Pa", r.G)
        .set("strength_Pa", r.strength)
        .set("E_error", r.E / t.youngs_modulus - 1.0)
        .set("nu_error", r.nu / t.poisson_ratio - 1.0)
        .set("G_error", r.G / t.shear_modulus - 1.0)
        .set("G_probe_Pa", r.G_probe)
        .set("G_probe_error", r.G_probe / t.shear_modulus - 1.0)
        .set("G_isotropic_Pa", r.G_isotropic)
        .set("C11_Pa", r.tangent.C11)
        .set("C22_Pa", r.tangent.C22)
        .set("C12_Pa", r.tangent.C12)
        .set("C66_Pa", r.tangent.C66)
        .set("E_platen_Pa", r.platen.youngs_modulus)
        .set("nu_platen", r.platen.poisson_ratio)
        .set("wall_stress_before_Pa", r.installed.before)
        .set("wall_stress_after_Pa", r.installed.after)
        .set("install_radius_factor", r.installed.radius_factor)
        .set("strength_error", r.strength / t.strength - 1.0)
        .set("alpha", r.material.contact_stiffness_ratio)
        .set("kn", r.material.contact_modulus)
        .set("bond_strength_Pa", r.strength_calibrated ? r.material.tensile_strength : NAN)
        .set("cohesion_Pa", r.cohesion)
        .set("strength_line_slope", r.strength_line.slope)
        .set("strength_line_intercept_Pa", r.strength_line.intercept)
        .set("evaluations", r.evaluations.size())
        .set("all_quasi_static", r.all_quasi_static ? 1 : 0)
        .set("elastic_converged", r.elastic_converged ? 1 : 0)
        .set("particles", r.particles)
        .set("bonds", r.bonds)
        .set("rattlers", r.rattlers)
        .set("spatial_order", r.spatial_order ? 1 : 0)
        .set("warnings", r.warnings.size())
        .set("wall_s", r.wall_seconds);
    add_sample_spread(j, r.per_sample);
    // Not measured by every calibration: no strength without a strength target (the fibre's),
    // no G target for every material.
    for (const char* k : {"strength_Pa", "strength_error", "bond_strength_Pa", "cohesion_Pa", "strength_line_slope",
                          "strength_line_intercept_Pa", "G_error", "G_probe_error"})
        j.may_be_empty(k);
    return j;
}
inline void write_summary(const CalibrationResult& r, const std::filesystem::path& path) { summary_json(r).write(path); }

// The verdict on a finished calibration: one line per target it missed (empty: it passed).
inline std::vector<std::string> calibration_problems(const CalibrationResult& r, const CalibrationOptions& o) {
    std::vector<std::string> problems;
    const auto& t = o.targets;
    if (!r.elastic_converged)
        problems.push_back(fmt::format("E {:.4g} Pa ({:+.2f} %) or nu {:.4g} ({:+.2f} %) not within the tolerance {:g}", r.E,
                                       error_percent(r.E, t.youngs_modulus), r.nu, error_percent(r.nu, t.poisson_ratio),
                                       o.tolerance));
    const double strength_error = r.strength / t.strength - 1.0;
    if (!std::isnan(t.strength) && !(std::abs(strength_error) <= o.strength_tolerance))
        problems.push_back(fmt::format("strength {:.4g} MPa against the target {:.4g} MPa ({:+.1f} %, allowed {:g} %)",
                                       r.strength * 1e-6, t.strength * 1e-6, 100 * strength_error, 100 * o.strength_tolerance));
    if (!r.all_quasi_static) problems.push_back("not every test was quasi-static (see evaluations.csv)");
    return problems;
}

// E, nu and the tangent of given parameters on a sample (a convergence check over seeds),
// as a flat summary.
inline io::JsonSummary probe_summary(const ElasticProbe& p, const CalibrationSample& sample) {
    io::JsonSummary js;
    js.set("E_Pa", p.E).set("nu", p.nu).set("nu_projected", p.tangent.isotropic_projection().nu);
    js.set("C11_Pa", p.tangent.C11).set("C22_Pa", p.tangent.C22);
    js.set("C12_Pa", p.tangent.C12).set("C66_Pa", p.tangent.C66).set("particles", sample.packing.size());
    js.set("wall_stress_before_Pa", sample.installed.before).set("wall_stress_after_Pa", sample.installed.after);
    // The bond network the probe saw: the seed-to-seed scatter of nu is read against it.
    const auto bonds = specimen::bond_pairs(sample.packing, sample.bonding).size();
    js.set("bonds", bonds).set("rattlers", sample.rattlers);
    js.set("coordination", 2.0 * static_cast<double>(bonds) / static_cast<double>(sample.packing.size()));
    js.set("wall_s", p.wall_seconds);
    return js;
}

inline void write_evaluations(const CalibrationResult& r, const std::filesystem::path& path) {
    std::string csv = "stage,alpha,kn_Pa,bond_strength_Pa,E_Pa,nu,peak_stress_Pa,max_energy_ratio,quasi_static,steps,wall_s\n";
    for (const auto& e : r.evaluations)
        csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{:.3f}\n", to_string(e.stage), e.material.contact_stiffness_ratio,
                           e.material.contact_modulus, e.material.tensile_strength, e.result.youngs_modulus, e.result.poisson_ratio, e.result.peak_stress,
                           e.result.max_energy_ratio, e.result.quasi_static ? 1 : 0, e.result.steps,
                           e.result.wall_seconds);
    io::write_file_atomically(path, csv);
}

namespace detail {
inline void plot_to(io::LinePlot& p, const std::filesystem::path& svg) {
    p.write(svg);
    auto png = svg;
    png.replace_extension(".png");
    io::svg_to_png(svg, png);
}
// Points of the evaluations of `stage`s sorted by x.
template <class X, class Y>
void points(const CalibrationResult& r, CalibrationStage stage, X x, Y y, std::vector<double>& xs,
            std::vector<double>& ys) {
    std::vector<std::pair<double, double>> v;
    for (const auto& e : r.evaluations)
        if (e.stage == stage) v.emplace_back(x(e), y(e));
    std::sort(v.begin(), v.end());
    for (const auto& [a, b] : v) xs.push_back(a), ys.push_back(b);
}
}  // namespace detail

inline void write_calibration_plots(const CalibrationResult& r, const std::filesystem::path& dir) {
    const io::SeriesStyle dots{.line_width = 1.2, .markers = true, .marker_radius = 4.0};
    const auto alpha = [](const Evaluation& e) { return e.material.contact_stiffness_ratio; };
    const auto kn = [](const Evaluation& e) { return e.material.contact_modulus * 1e-9; };
    const auto E = [](const Evaluation& e) { return e.result.youngs_modulus * 1e-9; };
    const auto nu = [](const Evaluation& e) { return e.result.poisson_ratio; };
    const double kn0 = r.evaluations.empty() ? 0.0 : r.evaluations.front().material.contact_modulus;
    for (const bool vs_alpha : {true, false}) {
        for (const bool of_E : {true, false}) {
            std::vector<double> xs, ys, tx, ty;
            if (vs_alpha) detail::points(r, CalibrationStage::poisson, alpha, of_E ? E : nu, xs, ys);
            else {
                // Fig 6b: every elastic test within 2 % of the calibrated alpha (the nu search's
                // last points and the E rounds, which move alpha only by the secant correction).
                for (const auto& e : r.evaluations)
                    if (e.stage != CalibrationStage::strength && std::abs(alpha(e) / r.material.contact_stiffness_ratio - 1.0) < 0.02)
                        xs.push_back(kn(e)), ys.push_back(of_E ? E(e) : nu(e));
            }
            if (xs.empty()) continue;
            std::vector<double> px, py;  // Fig 6b, E: the proportional line through the calibrated point
            if (!vs_alpha && of_E) {
                px = {0.0, 1.1 * *std::max_element(xs.begin(), xs.end())};
                py = {0.0, px[1] * r.E / r.material.contact_modulus * 1e9 * 1e-9};
            }
            const double target = of_E ? r.targets.youngs_modulus * 1e-9 : r.targets.poisson_ratio;
            tx = {*std::min_element(xs.begin(), xs.end()), *std::max_element(xs.begin(), xs.end())};
            if (tx[0] == tx[1]) tx[0] *= 0.9, tx[1] *= 1.1;
            ty = {target, target};
            io::LinePlot p;
            p.title(vs_alpha ? fmt::format("Fig 6a: {} against alpha (kn = {:.3g} GPa)", of_E ? "E" : "nu", kn0 * 1e-9)
                             : fmt::format("Fig 6b: {} against kn (alpha = {:.3g})", of_E ? "E" : "nu", r.material.contact_stiffness_ratio))
                .xlabel(vs_alpha ? "alpha = kn/ks" : "kn = E_c (GPa)")
                .ylabel(of_E ? "E (GPa)" : "nu")
                .add_series("DEM evaluations", xs, ys, dots)
                .add_series("target", tx, ty, {.colour = "#000000", .line_width = 1.2, .dash = "6 4"});
            if (!px.empty()) p.add_series("E proportional to kn", px, py, {.colour = "#009e73", .line_width = 1.0, .dash = "2 3"});
            detail::plot_to(p, dir / fmt::format("fig6{}_{}.svg", vs_alpha ? "a" : "b", of_E ? "E" : "nu"));
        }
    }
    if (!r.strength_calibrated) return;
    std::vector<double> xs, ys;
    detail::points(r, CalibrationStage::strength, [](const Evaluation& e) { return e.material.tensile_strength * 1e-6; },
                   [](const Evaluation& e) { return e.result.peak_stress * 1e-6; }, xs, ys);
    const double x0 = 0.0, x1 = 1.2 * *std::max_element(xs.begin(), xs.end());
    const std::vector<double> lx{x0, x1}, ly{(r.strength_line.intercept + r.strength_line.slope * x0 * 1e6) * 1e-6,
                                               (r.strength_line.intercept + r.strength_line.slope * x1 * 1e6) * 1e-6};
    const std::vector<double> yt{r.targets.strength * 1e-6, r.targets.strength * 1e-6}, yc{r.cohesion * 1e-6, r.cohesion * 1e-6};
    io::LinePlot p;
    p.title("Fig 7: macro compressive strength against bond strength")
        .xlabel("bond strength (MPa), tensile = shear")
        .ylabel("peak stress (MPa)")
        .add_series("DEM", xs, ys, dots);
    if (std::isfinite(r.strength_line.slope))  // no line when the first run was the calibration
        p.add_series(fmt::format("fit: {:.3g} x + {:.3g} MPa", r.strength_line.slope, r.strength_line.intercept * 1e-6), lx,
                     ly, {.line_width = 1.2, .dash = "4 3"});
    p.add_series("Y_mc (target)", lx, yt, {.colour = "#000000", .line_width = 1.2, .dash = "6 4"})
        .add_series("cohesion c (Eq 25)", lx, yc, {.colour = "#777777", .line_width = 1.2, .dash = "2 3"});
    detail::plot_to(p, dir / "fig7_strength.svg");
}

}  // namespace crackle::protocol
