#pragma once
// Pictures of a failure envelope: the DEM points and the three criteria's curves in the
// sigma22-tau23 plane (Fig 18), and bar charts of a damage count per case (Figs 21-22). SVG
// text only; the caller writes it (and a PNG copy, io/png.hpp).
#include "crackle/experiment/envelope_table.hpp"
#include "crackle/io/plot.hpp"
#include "crackle/io/xml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace crackle::experiment {

// MPa axes; one marker series per kind of point (uniaxial, path A, path B, other); a point whose
// strength is only a lower bound (no drop by the strain cap) is a ring. Each complete
// proportional point has its ray drawn from the origin (thin, dotted), so that the path-A or
// path-B point it runs through (envelope stage 3) shows where the paths meet.
inline io::LinePlot envelope_plot(std::span<const EnvelopePoint> pts, std::span<const CriteriaRow> rows,
                                  const std::string& title) {
    io::LinePlot plot;
    plot.title(title).xlabel("sigma22 (MPa)").ylabel("tau23 (MPa)").size(820, 520);
    auto curve = [&](const char* name, auto member, const char* dash) {
        std::vector<double> x, y;
        for (const auto& r : rows) x.push_back(r.sigma22 * 1e-6), y.push_back((r.*member) ? *(r.*member) * 1e-6 : NAN);
        plot.add_series(name, x, y, {.dash = dash});
    };
    curve("Hashin (Eqs 29-30)", &CriteriaRow::hashin, "");
    curve("Puck, paper Eq 35", &CriteriaRow::puck_paper, "7 4");
    curve("Puck, plane search", &CriteriaRow::puck_search, "2 3");
    struct Kind {
        const char* name;
        bool (*is)(const EnvelopePoint&);
        const char* colour;
        bool bound;  // the points whose strength is a lower bound (StrengthEnd::strain_cap), as rings
    };
    const bool hollow = true;
    const Kind kinds[] = {
        {"DEM C1-C3 (uniaxial)", [](const EnvelopePoint& p) { return p.uniaxial(); }, "#000000", !hollow},
        {"DEM path A (tau held, tension)", [](const EnvelopePoint& p) { return p.path == BiaxialPath::path_a; }, "#d55e00", !hollow},
        {"DEM path B (sigma held, shear)", [](const EnvelopePoint& p) { return p.path == BiaxialPath::path_b; }, "#0072b2", !hollow},
        {"DEM path B, no drop by the strain cap (lower bound)",
         [](const EnvelopePoint& p) { return p.path == BiaxialPath::path_b; }, "#0072b2", hollow},
        {"DEM proportional", [](const EnvelopePoint& p) { return p.path == BiaxialPath::proportional; }, "#009e73", !hollow},
    };
    std::vector<double> rx, ry;  // the rays: origin, point, break
    for (const auto& p : pts)
        if (p.complete && p.path == BiaxialPath::proportional)
            rx.insert(rx.end(), {0.0, p.sigma22 * 1e-6, std::nan("")}), ry.insert(ry.end(), {0.0, p.tau23 * 1e-6, std::nan("")});
    if (!rx.empty()) plot.add_series("proportional rays", rx, ry, {.colour = "#999999", .line_width = 0.8, .dash = "1 3"});
    double top = 0.0;  // MPa, the highest curve or point
    for (const auto& r : rows)
        for (const auto& v : {r.hashin, r.puck_paper, r.puck_search})
            if (v && std::isfinite(*v)) top = std::max(top, *v * 1e-6);
    for (const auto& k : kinds) {
        std::vector<double> x, y;
        for (const auto& p : pts)
            if (p.complete && k.is(p) && (p.end == StrengthEnd::strain_cap) == k.bound)
                x.push_back(p.sigma22 * 1e-6), y.push_back(p.tau23 * 1e-6), top = std::max(top, p.tau23 * 1e-6);
        if (!x.empty())
            plot.add_series(k.name, x, y,
                            {.colour = k.colour, .line_width = 0.0, .markers = true, .marker_radius = 4.5, .hollow = k.bound});
    }
    // Headroom above the data for the legend (up to nine rows, a third of the height): in the data's
    // own range every corner held a curve, and the legend hid Hashin's lower-left branch.
    if (top > 0.0) plot.ylim(0.0, 1.5 * top);
    return plot;
}

struct Bar {
    std::string label;
    double value = 0.0;
};

// A vertical bar chart with the value above each bar.
inline std::string bar_chart_svg(const std::string& title, const std::string& ylabel, std::span<const Bar> bars,
                                 const std::string& colour = "#0072b2") {
    const double left = 70, right = 20, top = 40, bottom = 90, bw = 34, gap = 14;
    const double plot_w = std::max(200.0, static_cast<double>(bars.size()) * (bw + gap) + gap), plot_h = 300;
    const double W = left + plot_w + right, H = top + plot_h + bottom;
    double vmax = 0.0;
    for (const auto& b : bars) vmax = std::max(vmax, b.value);
    const double step = io::detail::nice_number(std::max(vmax, 1.0) / 5.0);
    const double ymax = std::ceil(std::max(vmax, 1.0) / step) * step;
    auto Y = [&](double v) { return top + plot_h * (1.0 - v / ymax); };
    std::string s = fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
                                "{1}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{0}\" height=\"{1}\" "
                                "fill=\"white\"/>\n<text x=\"{2}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{3}</text>\n",
                                W, H, W / 2, io::xml_escape(title));
    for (double v = 0.0; v <= ymax + 1e-9 * ymax; v += step)
        s += fmt::format("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/><text x=\"{3}\" "
                         "y=\"{4:.1f}\" text-anchor=\"end\">{5:g}</text>\n",
                         left, left + plot_w, Y(v), left - 6, Y(v) + 4, v);
    s += fmt::format("<text transform=\"translate(18 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                     top + plot_h / 2, io::xml_escape(ylabel));
    for (std::size_t i = 0; i < bars.size(); ++i) {
        const double x = left + gap + static_cast<double>(i) * (bw + gap), v = bars[i].value;
        s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{:.1f}\" fill=\"{}\"/>\n", x, Y(v), bw,
                         top + plot_h - Y(v), colour);
        s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{:g}</text>\n", x + bw / 2, Y(v) - 4, v);
        s += fmt::format("<text transform=\"translate({:.1f} {}) rotate(45)\">{}</text>\n", x + bw / 2 - 4,
                         top + plot_h + 14, io::xml_escape(bars[i].label));
    }
    s += fmt::format("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2}\" y2=\"{2}\" stroke=\"black\"/>\n</svg>\n", left, left + plot_w,
                     top + plot_h);
    return s;
}

// One bar per point of `count` (debonds, matrix cracks, ...).
template <class Count>
std::vector<Bar> damage_bars(std::span<const EnvelopePoint> pts, Count count) {
    std::vector<Bar> out;
    for (const auto& p : pts) out.push_back({p.id, static_cast<double>(count(p))});
    return out;
}

}  // namespace crackle::experiment
