#pragma once
// An SVG picture of a 2D particle snapshot in the style of the paper's figures: discs
// coloured by phase, damage as small dots (black matrix crack, red debonding, blue fibre
// break), optional fibre outlines, title, scale bar and a legend with counts. The viewBox is
// in micrometres (SvgOptions::length_unit); y points up as in the simulation. Files stay
// small: styles live in CSS classes and coordinates keep ~1e-4 of the picture's size.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/snapshot.hpp"
#include "crackle/io/xml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace crackle::io {

struct FibreOutline {
    Vec<2> centre = Vec<2>::Zero();  // m
    double radius = 0.0;             // m
};

struct SvgOptions {
    double width_px = 900.0;            // displayed width; the height follows the aspect ratio
    double length_unit = 1e-6;          // metres per viewBox unit (micrometres)
    std::string unit_label = "\u00b5m";  // shown on the scale bar
    std::string title{};                // none when empty
    PhasePalette palette{};
    bool particles = true;
    bool particle_outlines = true;  // thin darker rim per disc
    bool damage = true;
    bool fibres = true;
    bool legend = true;
    bool scale_bar = true;
    double mark_radius = 0.0;                 // m; 0 picks 0.45 x mean particle radius (>= 1.5 px)
    std::optional<Eigen::AlignedBox2d> view;  // m; region drawn (and clipped); default: everything
};

namespace detail {
// Rough width of sans-serif text: enough to lay out a legend without measuring glyphs.
inline double text_width(std::string_view s, double font_size) {
    std::size_t chars = 0;
    for (unsigned char c : s) chars += (c & 0xC0) != 0x80;  // count UTF-8 code points
    return 0.56 * font_size * static_cast<double>(chars);
}
}  // namespace detail

inline std::string svg_string(const ParticleSnapshot<2>& s, std::span<const DamageMark> marks = {},
                              std::span<const FibreOutline> fibres = {}, const SvgOptions& o = {}) {
    s.validate();
    require_positive("SvgOptions::width_px", o.width_px);
    require_positive("SvgOptions::length_unit", o.length_unit);
    const double u = o.length_unit;
    const std::size_t n = s.size();
    auto drawable = [&](std::size_t i) {
        return all_finite(s.position[i]) && (s.radius.empty() || std::isfinite(s.radius[i]));
    };

    // Extent (m) and mean radius of what will be drawn.
    Eigen::AlignedBox2d box;
    double rsum = 0.0;
    std::size_t rcount = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!drawable(i)) continue;
        const double r = s.radius.empty() ? 0.0 : s.radius[i];
        box.extend(s.position[i] - Vec<2>::Constant(r)).extend(s.position[i] + Vec<2>::Constant(r));
        rsum += r;
        ++rcount;
    }
    for (const auto& f : fibres)
        if (all_finite(f.centre) && std::isfinite(f.radius))
            box.extend(f.centre - Vec<2>::Constant(f.radius)).extend(f.centre + Vec<2>::Constant(f.radius));
    for (const auto& m : marks)
        if (all_finite(m.position)) box.extend(m.position);
    if (o.view) box = *o.view;
    if (box.isEmpty()) box = Eigen::AlignedBox2d(Vec<2>::Zero(), Vec<2>::Constant(u));
    Vec<2> lo = box.min() / u, hi = box.max() / u;
    const double side = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-9});
    for (int d = 0; d < 2; ++d)  // a degenerate extent (one particle, one row) gets the other's size
        if (hi[d] - lo[d] < 1e-6 * side) lo[d] -= 0.5 * side, hi[d] += 0.5 * side;
    const double W = hi.x() - lo.x(), H = hi.y() - lo.y();
    const double mean_r = rcount ? rsum / static_cast<double>(rcount) / u : 0.0;

    // Layout in viewBox units: title band above the specimen, scale bar and legend below.
    const double fs = 0.022 * W, fl = 0.8 * fs, pad = 0.6 * fs, row_h = 1.7 * fl;
    const double title_h = o.title.empty() ? 0.0 : 1.9 * fs;
    std::map<std::uint16_t, std::size_t> phase_count;
    for (std::size_t i = 0; i < n; ++i)
        if (o.particles && drawable(i)) ++phase_count[s.phase.empty() ? 0 : s.phase[i]];
    std::array<std::size_t, DamageMark::kind_count> mark_count{};
    for (const auto& m : marks)
        if (o.damage && all_finite(m.position)) ++mark_count[damage_kind_index(m.kind)];

    struct Item { int type; int index; std::string label; double x = 0, row = 0; };  // type: 0 bar, 1 phase, 2 mark
    std::vector<Item> items;
    double bar = 0.0;
    if (o.scale_bar) {
        bar = detail::nice_number(0.2 * W);
        items.push_back({0, 0, fmt::format("{:g} {}", bar, o.unit_label)});
    }
    if (o.legend) {
        for (const auto& [p, c] : phase_count) items.push_back({1, p, fmt::format("{} ({})", o.palette.name(p), c)});
        for (int k = 0; k < DamageMark::kind_count; ++k)
            if (mark_count[k]) items.push_back({2, k, fmt::format("{}: {}", damage_kind_name(k), mark_count[k])});
    }
    double cx = lo.x(), row = 0;
    for (auto& it : items) {
        const double w = (it.type == 0 ? bar : fl) + 0.4 * fl + detail::text_width(it.label, fl) + 1.5 * fl;
        if (cx > lo.x() && cx + w > lo.x() + W) cx = lo.x(), row += 1;
        it.x = cx;
        it.row = row;
        cx += w;
    }
    const double bottom_h = items.empty() ? 0.0 : 0.8 * pad + (row + 1) * row_h;
    const double vx = lo.x() - pad, vy = -pad - title_h, vw = W + 2 * pad, vh = H + 2 * pad + title_h + bottom_h;
    const double px_per_unit = o.width_px / vw;
    const int dec = detail::decimals_for_extent(std::max(W, H));
    double mark_r = o.mark_radius > 0 ? o.mark_radius / u : (mean_r > 0 ? 0.45 * mean_r : 0.0);
    mark_r = std::max(mark_r, 1.5 / px_per_unit);
    const double point_r = mean_r > 0 ? mean_r : mark_r;  // discs drawn for particles without radius

    fmt::memory_buffer out;
    auto put = [&out](std::string_view t) { out.append(t); };
    auto num = [&](double v) { detail::append_fixed(out, v, dec); };
    auto circle = [&](double x, double y, double r) {
        put("<circle cx=\"");
        num(x);
        put("\" cy=\"");
        num(y);
        put("\" r=\"");
        num(r);
        put("\"/>\n");
    };
    auto X = [&](double x_m) { return x_m / u; };
    auto Y = [&](double y_m) { return hi.y() - y_m / u; };  // flip: the simulation's y points up
    auto F = [&](double v) { return detail::fixed(v, dec + 2); };

    fmt::format_to(std::back_inserter(out),
                   "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                   "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"{} {} {} {}\">\n",
                   F(o.width_px), F(o.width_px * vh / vw), F(vx), F(vy), F(vw), F(vh));
    if (!o.title.empty()) fmt::format_to(std::back_inserter(out), "<title>{}</title>\n", xml_escape(o.title));
    put("<style>\n.bg{fill:#fff}\n");
    const double rim = o.particle_outlines ? 0.07 * point_r : 0.0;
    for (const auto& [p, c] : phase_count) {
        const PhaseStyle st = o.palette.style(p);
        if (rim > 0) fmt::format_to(std::back_inserter(out), ".p{}{{fill:{};stroke:{};stroke-width:{}}}\n", p, st.fill, st.stroke, F(rim));
        else fmt::format_to(std::back_inserter(out), ".p{}{{fill:{}}}\n", p, st.fill);
    }
    for (int k = 0; k < DamageMark::kind_count; ++k)
        if (mark_count[k]) fmt::format_to(std::back_inserter(out), ".m{}{{fill:{}}}\n", k, damage_kind_colour(k));
    fmt::format_to(std::back_inserter(out),
                   ".fo{{fill:none;stroke:#24405e;stroke-width:{}}}\n"
                   ".t{{font-family:sans-serif;font-size:{}px;fill:#222}}\n"
                   ".ti{{font-family:sans-serif;font-size:{}px;font-weight:bold;text-anchor:middle;fill:#111}}\n"
                   ".sb{{fill:#111}}\n</style>\n",
                   F(std::max(0.12 * point_r, 1.0 / px_per_unit)), F(fl), F(fs));
    fmt::format_to(std::back_inserter(out), "<rect class=\"bg\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                   F(vx), F(vy), F(vw), F(vh));
    std::string clip;
    if (o.view) {
        fmt::format_to(std::back_inserter(out),
                       "<clipPath id=\"view\"><rect x=\"{}\" y=\"0\" width=\"{}\" height=\"{}\"/></clipPath>\n",
                       F(lo.x()), F(W), F(H));
        clip = " clip-path=\"url(#view)\"";
    }
    auto visible = [&](const Vec<2>& c, double r) {  // cull what lies wholly outside the view
        return !o.view || (c.x() / u + r >= lo.x() && c.x() / u - r <= hi.x() && c.y() / u + r >= lo.y() &&
                           c.y() / u - r <= hi.y());
    };

    if (o.particles) {
        fmt::format_to(std::back_inserter(out), "<g id=\"particles\"{}>\n", clip);
        for (const auto& [p, c] : phase_count) {
            fmt::format_to(std::back_inserter(out), "<g class=\"p{}\">\n", p);
            for (std::size_t i = 0; i < n; ++i) {
                if ((s.phase.empty() ? 0 : s.phase[i]) != p || !drawable(i)) continue;
                const double r = s.radius.empty() ? point_r : s.radius[i] / u;
                if (visible(s.position[i], r)) circle(X(s.position[i].x()), Y(s.position[i].y()), r);
            }
            put("</g>\n");
        }
        put("</g>\n");
    }
    if (o.fibres && !fibres.empty()) {
        fmt::format_to(std::back_inserter(out), "<g id=\"fibres\" class=\"fo\"{}>\n", clip);
        for (const auto& f : fibres)
            if (all_finite(f.centre) && std::isfinite(f.radius) && visible(f.centre, f.radius / u))
                circle(X(f.centre.x()), Y(f.centre.y()), f.radius / u);
        put("</g>\n");
    }
    if (o.damage && !marks.empty()) {
        fmt::format_to(std::back_inserter(out), "<g id=\"damage\"{}>\n", clip);
        for (int k = 0; k < DamageMark::kind_count; ++k) {
            if (!mark_count[k]) continue;
            fmt::format_to(std::back_inserter(out), "<g class=\"m{}\">\n", k);
            for (const auto& m : marks)
                if (damage_kind_index(m.kind) == k && all_finite(m.position) && visible(m.position, mark_r))
                    circle(X(m.position.x()), Y(m.position.y()), mark_r);
            put("</g>\n");
        }
        put("</g>\n");
    }
    if (!o.title.empty())
        fmt::format_to(std::back_inserter(out), "<text class=\"ti\" x=\"{}\" y=\"{}\">{}</text>\n", F(lo.x() + 0.5 * W),
                       F(-0.5 * pad - 0.6 * fs), xml_escape(o.title));
    if (!items.empty()) {
        put("<g id=\"legend\">\n");
        for (const auto& it : items) {
            const double base = H + 0.8 * pad + it.row * row_h + 0.7 * row_h;  // text baseline
            const double mid = base - 0.35 * fl, sw = 0.9 * fl;
            double tx = it.x + sw + 0.4 * fl;
            if (it.type == 0) {
                fmt::format_to(std::back_inserter(out), "<rect class=\"sb\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                               F(it.x), F(mid - 0.15 * fl), F(bar), F(0.3 * fl));
                tx = it.x + bar + 0.4 * fl;
            } else if (it.type == 1) {
                fmt::format_to(std::back_inserter(out), "<rect class=\"p{}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                               it.index, F(it.x), F(mid - 0.5 * sw), F(sw), F(sw));
            } else {
                fmt::format_to(std::back_inserter(out), "<circle class=\"m{}\" cx=\"{}\" cy=\"{}\" r=\"{}\"/>\n", it.index,
                               F(it.x + 0.5 * sw), F(mid), F(0.3 * sw));
            }
            fmt::format_to(std::back_inserter(out), "<text class=\"t\" x=\"{}\" y=\"{}\">{}</text>\n", F(tx), F(base),
                           xml_escape(it.label));
        }
        put("</g>\n");
    }
    put("</svg>\n");
    return fmt::to_string(out);
}

inline void write_svg(const std::filesystem::path& path, const ParticleSnapshot<2>& s,
                      std::span<const DamageMark> marks = {}, std::span<const FibreOutline> fibres = {},
                      const SvgOptions& o = {}) {
    write_file_atomically(path, svg_string(s, marks, fibres, o));
}

}  // namespace crackle::io
