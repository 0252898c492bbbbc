#pragma once
// The RVE-size study's tables and picture (paper Fig 9): one row per RVE (a case's summary.json),
// mean / std / min / max per size, and the moduli and Poisson ratio against size with the lamina's
// values as reference lines. Files only; the caller prints.
//
//   io::JsonSummary js = elasticity_summary(row);            // a case writes this (+ complete)
//   auto row = elasticity_row_from(case_result.summary);     // the driver reads it back
//   write_elasticity_csv(dir / "elasticity.csv", rows); write_size_table(dir / "elasticity_by_size.csv", rows);
#include "crackle/core/error.hpp"
#include "crackle/experiment/rve_elasticity.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace crackle::experiment {

struct ElasticityRow {
    double size_um = NAN;
    std::uint64_t seed = 0;
    double particles = NAN, fibres = NAN, vf = NAN;  // vf: the layout's fibre area / box area
    TransverseElasticity e;
    double build_s = NAN, probe_s = NAN;
};

inline ElasticityRow elasticity_row(double size_um, std::uint64_t seed, const RveElasticityResult& r) {
    return {size_um, seed, static_cast<double>(r.counts.particles), static_cast<double>(r.counts.fibres), r.layout_vf,
            r.elasticity, r.build_s, r.probe_s};
}

namespace detail {
// The row's fields by summary key, so that writing and reading a summary cannot drift apart.
template <class Row, class Fn>
void for_each_elasticity_field(Row& r, Fn&& fn) {
    fn("size_um", r.size_um), fn("particles", r.particles), fn("fibres", r.fibres), fn("vf", r.vf);
    fn("E2_Pa", r.e.E2), fn("nu23", r.e.nu23), fn("G23_Pa", r.e.G23), fn("E2_2d_Pa", r.e.E2_2d);
    fn("nu23_2d", r.e.nu23_2d), fn("Ex_Pa", r.e.Ex), fn("Ey_Pa", r.e.Ey), fn("Ex_over_Ey", r.e.anisotropy);
    fn("G_isotropic_Pa", r.e.G_isotropic), fn("build_s", r.build_s), fn("probe_s", r.probe_s);
}
}  // namespace detail

inline io::JsonSummary elasticity_summary(const ElasticityRow& r) {
    io::JsonSummary js;
    js.set("seed", r.seed);
    detail::for_each_elasticity_field(r, [&](const char* k, double v) { js.set(k, v); });
    return js;
}

// From a case's summary values (sweep::CaseResult::summary); a missing or unreadable key throws
// InvalidArgument naming it and the case.
inline ElasticityRow elasticity_row_from(const std::vector<std::pair<std::string, std::string>>& values,
                                         const std::string& case_id) {
    std::map<std::string, std::string> m(values.begin(), values.end());
    auto text = [&](const std::string& k) -> const std::string& {
        const auto it = m.find(k);
        if (it == m.end()) throw InvalidArgument(fmt::format("case {}: summary.json has no '{}'", case_id, k));
        return it->second;
    };
    ElasticityRow r;
    const auto& s = text("seed");
    if (std::from_chars(s.data(), s.data() + s.size(), r.seed).ptr != s.data() + s.size())
        throw InvalidArgument(fmt::format("case {}: summary.json 'seed' = '{}' is not a whole number", case_id, s));
    detail::for_each_elasticity_field(r, [&](const char* k, double& v) {
        const auto& t = text(k);
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
            throw InvalidArgument(fmt::format("case {}: summary.json '{}' = '{}' is not a finite number", case_id, k, t));
    });
    return r;
}

struct Spread {
    std::size_t n = 0;
    double mean = NAN, std = NAN, min = NAN, max = NAN;  // std: sample (n - 1), 0 for one value
};

inline Spread spread(std::span<const double> v) {
    Spread s;
    s.n = v.size();
    if (v.empty()) return s;
    double sum = 0.0;
    for (double x : v) sum += x;
    s.mean = sum / static_cast<double>(s.n);
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = s.n > 1 ? std::sqrt(ss / static_cast<double>(s.n - 1)) : 0.0;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    s.min = *lo, s.max = *hi;
    return s;
}

inline void write_elasticity_csv(const std::filesystem::path& path, std::span<const ElasticityRow> rows) {
    io::CsvWriter w(path, {"size_um", "seed", "particles", "fibres", "vf", "E2_Pa", "nu23", "G23_Pa", "Ex_over_Ey",
                           "E2_2d_Pa", "nu23_2d", "G_isotropic_Pa", "build_s", "probe_s"});
    for (const auto& r : rows)
        w.row(r.size_um, r.seed, r.particles, r.fibres, r.vf, r.e.E2, r.e.nu23, r.e.G23, r.e.anisotropy, r.e.E2_2d,
              r.e.nu23_2d, r.e.G_isotropic, r.build_s, r.probe_s);
}

// Rows grouped by size, in increasing size.
inline std::map<double, std::vector<ElasticityRow>> rows_by_size(std::span<const ElasticityRow> rows) {
    std::map<double, std::vector<ElasticityRow>> g;
    for (const auto& r : rows) g[r.size_um].push_back(r);
    return g;
}

// One row per size: n, then mean, std, min, max of each quantity.
inline void write_size_table(const std::filesystem::path& path, std::span<const ElasticityRow> rows) {
    using Get = double (*)(const ElasticityRow&);
    const std::pair<const char*, Get> q[] = {
        {"E2_Pa", [](const ElasticityRow& r) { return r.e.E2; }},
        {"nu23", [](const ElasticityRow& r) { return r.e.nu23; }},
        {"G23_Pa", [](const ElasticityRow& r) { return r.e.G23; }},
        {"Ex_over_Ey", [](const ElasticityRow& r) { return r.e.anisotropy; }},
        {"particles", [](const ElasticityRow& r) { return r.particles; }},
        {"build_s", [](const ElasticityRow& r) { return r.build_s; }},
        {"probe_s", [](const ElasticityRow& r) { return r.probe_s; }},
    };
    std::vector<std::string> cols{"size_um", "n"};
    for (const auto& [name, get] : q)
        for (const char* s : {"mean", "std", "min", "max"}) cols.push_back(fmt::format("{}_{}", name, s));
    io::CsvWriter w(path, cols);
    for (const auto& [size, group] : rows_by_size(rows)) {
        std::vector<double> line{size, static_cast<double>(group.size())};
        for (const auto& [name, get] : q) {
            std::vector<double> v;
            for (const auto& r : group) v.push_back(get(r));
            const auto s = spread(v);
            line.insert(line.end(), {s.mean, s.std, s.min, s.max});
        }
        w.row(std::span<const double>(line));
    }
}

// One line of means for a group of one size (rows_by_size), e.g.
//   "   63 um (5 RVEs, 14512 particles): E2 24.10 GPa, nu23 0.310, G23 9.50 GPa, Ex/Ey 1.010; build 60.1 s, probe 30.2 s"
inline std::string size_line(std::span<const ElasticityRow> g) {
    if (g.empty()) return "(no RVEs)";
    auto mean = [&](double (*get)(const ElasticityRow&)) {
        std::vector<double> v;
        for (const auto& r : g) v.push_back(get(r));
        return spread(v).mean;
    };
    return fmt::format("{:5g} um ({} RVEs, {:.0f} particles): E2 {:.2f} GPa, nu23 {:.3f}, G23 {:.2f} GPa, Ex/Ey {:.3f}; "
                       "build {:.1f} s, probe {:.1f} s", g.front().size_um, g.size(),
                       mean([](const ElasticityRow& r) { return r.particles; }),
                       mean([](const ElasticityRow& r) { return r.e.E2; }) * 1e-9,
                       mean([](const ElasticityRow& r) { return r.e.nu23; }),
                       mean([](const ElasticityRow& r) { return r.e.G23; }) * 1e-9,
                       mean([](const ElasticityRow& r) { return r.e.anisotropy; }),
                       mean([](const ElasticityRow& r) { return r.build_s; }),
                       mean([](const ElasticityRow& r) { return r.probe_s; }));
}

// Fig 9: (a) E2 and G23 (GPa), (b) nu23 against size: every RVE a dot, the mean per size a line,
// the lamina's value a dashed line across.
inline std::pair<io::LinePlot, io::LinePlot> fig9_plots(std::span<const ElasticityRow> rows,
                                                        const LaminaReference& ref = {}) {
    std::pair<io::LinePlot, io::LinePlot> p;
    p.first.title("Fig 9a: transverse moduli against RVE size").xlabel("RVE side L (um)").ylabel("GPa").size(760, 480);
    p.second.title("Fig 9b: Poisson ratio nu23 against RVE size").xlabel("RVE side L (um)").ylabel("nu23").size(760, 480);
    const auto groups = rows_by_size(rows);
    const double lo = groups.empty() ? 0.0 : groups.begin()->first, hi = groups.empty() ? 1.0 : groups.rbegin()->first;
    const double pad = std::max(5.0, 0.05 * (hi - lo)), x0 = lo - pad, x1 = hi + pad;  // one size: still a line
    p.first.xlim(x0, x1), p.second.xlim(x0, x1);
    auto add = [&](io::LinePlot& plot, const std::string& name, double scale, double reference, auto get,
                   const char* colour) {
        std::vector<double> xs, ys, mx, my;
        for (const auto& [size, group] : groups) {
            std::vector<double> v;
            for (const auto& r : group) xs.push_back(size), ys.push_back(get(r) * scale), v.push_back(get(r) * scale);
            mx.push_back(size), my.push_back(spread(v).mean);
        }
        plot.add_series(name + " DEM, each RVE", xs, ys, {.colour = colour, .line_width = 0.0, .markers = true});
        plot.add_series(name + " DEM, mean", mx, my, {.colour = colour, .markers = true, .marker_radius = 4.5});
        const double rx[] = {x0, x1}, ry[] = {reference * scale, reference * scale};
        plot.add_series(name + " lamina", rx, ry, {.colour = colour, .dash = "7 4"});
    };
    add(p.first, "E2", 1e-9, ref.E2, [](const ElasticityRow& r) { return r.e.E2; }, "#0072b2");
    add(p.first, "G23", 1e-9, ref.G23(), [](const ElasticityRow& r) { return r.e.G23; }, "#d55e00");
    add(p.second, "nu23", 1.0, ref.nu23, [](const ElasticityRow& r) { return r.e.nu23; }, "#009e73");
    return p;
}

}  // namespace crackle::experiment
