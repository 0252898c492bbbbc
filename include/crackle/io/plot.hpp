#pragma once
// A small SVG line/scatter plot for stress-strain curves and failure envelopes, so every run
// can leave a readable picture without Python. Axes with 1-2-5 ticks, grid, legend placed in
// the emptiest corner. Non-finite points are skipped (the line breaks there).
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/xml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace crackle::io {

struct SeriesStyle {
    std::string colour{};       // CSS colour; empty takes the next of a colour-blind-safe cycle
    double line_width = 1.8;    // px; 0 draws no line (scatter)
    bool markers = false;       // a dot at every point
    double marker_radius = 3.0; // px
    bool hollow = false;        // markers as rings (a bound rather than a value, say)
    std::string dash{};         // SVG dash pattern, e.g. "6 3"; empty for solid
};

// The fill (and, for rings, the stroke) attributes of a series' markers.
inline std::string marker_paint(const SeriesStyle& st) {
    return st.hollow ? fmt::format("fill=\"white\" stroke=\"{}\" stroke-width=\"1.8\"", xml_escape(st.colour))
                     : fmt::format("fill=\"{}\"", xml_escape(st.colour));
}

class LinePlot {
public:
    LinePlot& title(std::string t) { title_ = std::move(t); return *this; }
    LinePlot& xlabel(std::string t) { xlabel_ = std::move(t); return *this; }
    LinePlot& ylabel(std::string t) { ylabel_ = std::move(t); return *this; }
    LinePlot& size(double width_px, double height_px) {
        width_ = require_positive("LinePlot width_px", width_px);
        height_ = require_positive("LinePlot height_px", height_px);
        return *this;
    }
    // Fixed axis ranges; otherwise the data's range widened to whole ticks.
    LinePlot& xlim(double lo, double hi) { xlim_ = checked_range("xlim", lo, hi); return *this; }
    LinePlot& ylim(double lo, double hi) { ylim_ = checked_range("ylim", lo, hi); return *this; }

    LinePlot& add_series(std::string name, std::span<const double> xs, std::span<const double> ys,
                         SeriesStyle style = {}) {
        if (xs.size() != ys.size())
            throw InvalidArgument(fmt::format("LinePlot series '{}': {} x values but {} y values", name,
                                              xs.size(), ys.size()));
        static const char* const cycle[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                            "#e69f00", "#56b4e9", "#000000", "#f0e442"};
        if (style.colour.empty()) style.colour = cycle[series_.size() % 8];
        series_.push_back({std::move(name), {xs.begin(), xs.end()}, {ys.begin(), ys.end()}, std::move(style)});
        return *this;
    }
    std::size_t series_count() const { return series_.size(); }

    std::string svg() const;
    void write(const std::filesystem::path& path) const { write_file_atomically(path, svg()); }

private:
    struct Series {
        std::string name;
        std::vector<double> x, y;
        SeriesStyle style;
    };
    struct Axis {
        double lo, hi, step;
        // Multiples of the step within [lo, hi], so the ticks stay round numbers.
        std::vector<double> ticks() const {
            std::vector<double> t;
            for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) t.push_back(k * step);
            return t;
        }
    };
    static std::pair<double, double> checked_range(const char* what, double lo, double hi) {
        if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
            throw InvalidArgument(fmt::format("LinePlot {}: need finite lo < hi, got [{}, {}]", what, lo, hi));
        return {lo, hi};
    }
    static Axis make_axis(double lo, double hi, bool fixed) {
        if (!(lo <= hi)) lo = 0.0, hi = 1.0;  // no finite data at all
        if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
            const double d = lo != 0.0 ? 0.1 * std::abs(lo) : 1.0;
            lo -= d, hi += d;
        }
        const double step = detail::nice_number((hi - lo) / 6.0);
        if (!fixed) lo = std::floor(lo / step + 1e-9) * step, hi = std::ceil(hi / step - 1e-9) * step;
        return {lo, hi, step};
    }
    static std::string tick_label(double v, double step) {
        if (std::abs(v) < 1e-9 * step) v = 0.0;
        const double big = std::max(std::abs(v), step);
        if (big >= 1e6 || step < 1e-4) return fmt::format("{:.3g}", v);
        const int dec = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
        return detail::fixed(v, dec);
    }

    std::string title_, xlabel_, ylabel_;
    double width_ = 720.0, height_ = 450.0;
    std::optional<std::pair<double, double>> xlim_, ylim_;
    std::vector<Series> series_;
};

inline std::string LinePlot::svg() const {
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const auto& s : series_)
        for (std::size_t i = 0; i < s.x.size(); ++i)
            if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
                x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    const Axis ax = xlim_ ? make_axis(xlim_->first, xlim_->second, true) : make_axis(x0, x1, false);
    const Axis ay = ylim_ ? make_axis(ylim_->first, ylim_->second, true) : make_axis(y0, y1, false);

    const double fs = 13.0, left = 78.0, right = 22.0, top = title_.empty() ? 18.0 : 40.0, bottom = 56.0;
    const double pw = width_ - left - right, ph = height_ - top - bottom;
    auto px = [&](double x) { return left + (x - ax.lo) / (ax.hi - ax.lo) * pw; };
    auto py = [&](double y) { return top + (ay.hi - y) / (ay.hi - ay.lo) * ph; };
    auto F = [](double v) { return detail::fixed(v, 2); };

    fmt::memory_buffer out;
    auto put = [&out](std::string_view t) { out.append(t); };
    fmt::format_to(std::back_inserter(out),
                   "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                   "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n"
                   "<style>\ntext{{font-family:sans-serif;font-size:{2}px;fill:#222}}\n"
                   ".grid{{stroke:#e3e3e3;stroke-width:1}}\n.axis{{fill:none;stroke:#333;stroke-width:1.2}}\n"
                   ".tx{{text-anchor:middle}}\n.ty{{text-anchor:end}}\n.lab{{font-size:{3}px;text-anchor:middle}}\n"
                   ".ti{{font-size:{4}px;font-weight:bold;text-anchor:middle}}\n.s{{fill:none;stroke-linejoin:round}}\n"
                   "</style>\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n"
                   "<clipPath id=\"area\"><rect x=\"{5}\" y=\"{6}\" width=\"{7}\" height=\"{8}\"/></clipPath>\n",
                   F(width_), F(height_), fs, fs + 1, fs + 3, F(left), F(top), F(pw), F(ph));
    if (!title_.empty())
        fmt::format_to(std::back_inserter(out), "<title>{0}</title>\n<text class=\"ti\" x=\"{1}\" y=\"26\">{0}</text>\n",
                       xml_escape(title_), F(left + 0.5 * pw));

    // A tick: its grid line across the plot, its mark outside the frame, its label.
    using Segment = std::array<double, 4>;
    auto tick = [&](const Segment& grid, const Segment& mark, const char* cls, double lx, double ly,
                    const std::string& label) {
        fmt::format_to(std::back_inserter(out),
                       "<line class=\"grid\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/>\n"
                       "<line class=\"axis\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/>\n"
                       "<text class=\"{}\" x=\"{}\" y=\"{}\">{}</text>\n",
                       F(grid[0]), F(grid[1]), F(grid[2]), F(grid[3]), F(mark[0]), F(mark[1]), F(mark[2]), F(mark[3]),
                       cls, F(lx), F(ly), label);
    };
    put("<g id=\"axes\">\n");
    for (const double v : ax.ticks()) {
        const double x = px(v);
        tick({x, top, x, top + ph}, {x, top + ph, x, top + ph + 5}, "tx", x, top + ph + 19, tick_label(v, ax.step));
    }
    for (const double v : ay.ticks()) {
        const double y = py(v);
        tick({left, y, left + pw, y}, {left - 5, y, left, y}, "ty", left - 8, y + 4.5, tick_label(v, ay.step));
    }
    fmt::format_to(std::back_inserter(out), "<rect class=\"axis\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                   F(left), F(top), F(pw), F(ph));
    if (!xlabel_.empty())
        fmt::format_to(std::back_inserter(out), "<text class=\"lab\" x=\"{}\" y=\"{}\">{}</text>\n", F(left + 0.5 * pw),
                       F(height_ - 12), xml_escape(xlabel_));
    if (!ylabel_.empty())
        fmt::format_to(std::back_inserter(out),
                       "<text class=\"lab\" transform=\"translate(18 {}) rotate(-90)\">{}</text>\n", F(top + 0.5 * ph),
                       xml_escape(ylabel_));
    put("</g>\n");

    // Series: one path each, with sub-pixel steps dropped so long runs give small files.
    put("<g id=\"series\" clip-path=\"url(#area)\">\n");
    for (const auto& s : series_) {
        fmt::format_to(std::back_inserter(out), "<g class=\"series\" data-name=\"{}\">\n", xml_escape(s.name));
        if (s.style.line_width > 0) {
            fmt::format_to(std::back_inserter(out), "<path class=\"s\" stroke=\"{}\" stroke-width=\"{}\"{} d=\"",
                           xml_escape(s.style.colour), F(s.style.line_width),
                           s.style.dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", xml_escape(s.style.dash)));
            bool pen_down = false;
            double lx = 0, ly = 0;
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) { pen_down = false; continue; }
                const double x = px(s.x[i]), y = py(s.y[i]);
                const bool last = i + 1 == s.x.size();
                if (pen_down && !last && std::abs(x - lx) < 0.3 && std::abs(y - ly) < 0.3) continue;
                fmt::format_to(std::back_inserter(out), "{}{} {}", pen_down ? "L" : "M", F(x), F(y));
                pen_down = true, lx = x, ly = y;
            }
            put("\"/>\n");
        }
        if (s.style.markers) {
            fmt::format_to(std::back_inserter(out), "<g {}>\n", marker_paint(s.style));
            for (std::size_t i = 0; i < s.x.size(); ++i)
                if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
                    fmt::format_to(std::back_inserter(out), "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>\n", F(px(s.x[i])),
                                   F(py(s.y[i])), F(s.style.marker_radius));
            put("</g>\n");
        }
        put("</g>\n");
    }
    put("</g>\n");

    // Legend in whichever corner of the plot area covers the fewest data points.
    if (!series_.empty()) {
        double text_w = 0;
        for (const auto& s : series_) text_w = std::max(text_w, 0.58 * fs * static_cast<double>(s.name.size()));
        const double lw = 44 + text_w, lh = 8 + 18.0 * static_cast<double>(series_.size());
        const double cx[2] = {left + 8, left + pw - 8 - lw}, cy[2] = {top + 8, top + ph - 8 - lh};
        double bx = cx[1], by = cy[0];
        std::size_t best = std::numeric_limits<std::size_t>::max();
        for (int c = 0; c < 4; ++c) {
            const double qx = cx[c == 1 || c == 3], qy = cy[c >= 2];
            std::size_t inside = 0;
            for (const auto& s : series_)
                for (std::size_t i = 0; i < s.x.size(); ++i) {
                    const double x = px(s.x[i]), y = py(s.y[i]);
                    inside += x >= qx && x <= qx + lw && y >= qy && y <= qy + lh;
                }
            if (inside < best) best = inside, bx = qx, by = qy;
        }
        fmt::format_to(std::back_inserter(out),
                       "<g id=\"legend\">\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fff\" "
                       "fill-opacity=\"0.9\" stroke=\"#bbb\"/>\n",
                       F(bx), F(by), F(lw), F(lh));
        for (std::size_t k = 0; k < series_.size(); ++k) {
            const auto& st = series_[k].style;
            const double y = by + 4 + 18.0 * static_cast<double>(k) + 9;
            if (st.line_width > 0)
                fmt::format_to(std::back_inserter(out), "<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"{3}\" stroke-width=\"{4}\"{5}/>\n",
                               F(bx + 8), F(bx + 34), F(y), xml_escape(st.colour), F(st.line_width),
                               st.dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", xml_escape(st.dash)));
            if (st.markers || st.line_width <= 0)
                fmt::format_to(std::back_inserter(out), "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {}/>\n", F(bx + 21),
                               F(y), F(std::max(st.marker_radius, 2.0)), marker_paint(st));
            fmt::format_to(std::back_inserter(out), "<text x=\"{}\" y=\"{}\">{}</text>\n", F(bx + 40), F(y + 4.5),
                           xml_escape(series_[k].name));
        }
        put("</g>\n");
    }
    put("</svg>\n");
    return fmt::to_string(out);
}

}  // namespace crackle::io
