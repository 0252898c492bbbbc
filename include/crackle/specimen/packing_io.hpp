#pragma once
// The packing file: one particle a row, read by every example that loads a specimen.
//
//   # crackle packing v1
//   # One particle a row: centre x, y (m), radius (m), phase (0 matrix, 1 fibre).
//   # The box is [0, width_m] x [0, height_m], bounded by walls.
//   # width_m: 6.3e-05
//   # height_m: 6.3e-05
//   # particles: 14697
//   # phase_0: 14697
//   # porosity: 0.16
//   # seed: 1
//   x_m,y_m,radius_m,phase
//   3.05e-07,2.77e-07,2.9e-07,0
//   ...
//
// Rules: the first line is the format tag. Before the column header, lines "# key: value"
// (key of a-z, 0-9, _) are metadata, other "#" lines are comments; width_m, height_m and
// particles are required, phase_N / porosity / seed informative (a reader may check them),
// anything else is kept for the caller. The header names the four columns in this order.
// Each row: finite numbers, radius > 0, phase an integer 0-65535, centre inside the box;
// the row count must equal `particles`; no two particles closer than their radii allow: an
// overlap (r_i + r_j - d) above max_overlap x the smaller radius (default 0.5; a radius-expansion
// packing's deepest contact overlaps by about 0.11, its mean by a few %) is refused, a duplicated row (d = 0) included, naming
// both rows. Blank lines and CRLF endings are accepted. Numbers are written shortest
// round-trip, so a write-read cycle is exact. Errors name file, line and column
// ("file:line:column:", column of the field at fault, 1-based).
#include "crackle/io/file.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace crackle::specimen {

inline constexpr std::string_view packing_format_tag = "# crackle packing v1";
inline constexpr std::string_view packing_columns = "x_m,y_m,radius_m,phase";

// A malformed packing file: the message starts with "source:line:" (line 0: the whole file),
// or "source:line:column:" where one field is at fault.
class PackingFileError : public std::runtime_error {
public:
    PackingFileError(std::string_view source, std::size_t line, std::string_view what)
        : std::runtime_error(fmt::format("{}:{}: {}", source, line, what)), line_(line) {}
    PackingFileError(std::string_view source, std::size_t line, std::size_t column, std::string_view what)
        : std::runtime_error(fmt::format("{}:{}:{}: {}", source, line, column, what)), line_(line), column_(column) {}
    std::size_t line() const { return line_; }
    std::size_t column() const { return column_; }  // 0: the whole line

private:
    std::size_t line_, column_ = 0;
};

struct PackingReadOptions {
    double max_overlap = 0.5;  // largest overlap accepted, a fraction of the smaller radius
};

using PackingMetadata = std::vector<std::pair<std::string, std::string>>;

inline std::string packing_csv_string(const Packing& p, const PackingMetadata& extra = {}) {
    if (p.radius.size() != p.size() || p.phase.size() != p.size())
        throw InvalidArgument(fmt::format("packing: {} positions but {} radii and {} phases", p.size(),
                                          p.radius.size(), p.phase.size()));
    std::map<std::uint16_t, std::size_t> counts;
    for (auto ph : p.phase) ++counts[ph];
    std::string s = fmt::format("{}\n# One particle a row: centre x, y (m), radius (m), phase (0 matrix, 1 fibre).\n"
                                "# The box is [0, width_m] x [0, height_m], bounded by walls.\n"
                                "# width_m: {}\n# height_m: {}\n# particles: {}\n",
                                packing_format_tag, p.width, p.height, p.size());
    for (const auto& [ph, c] : counts) s += fmt::format("# phase_{}: {}\n", ph, c);
    s += fmt::format("# porosity: {}\n# seed: {}\n", porosity(p), p.seed);
    for (const auto& [k, v] : extra) s += fmt::format("# {}: {}\n", k, v);
    s += packing_columns;
    s += '\n';
    for (std::size_t i = 0; i < p.size(); ++i)
        s += fmt::format("{},{},{},{}\n", p.position[i].x(), p.position[i].y(), p.radius[i], p.phase[i]);
    return s;
}

// Written atomically (path.partial, then rename), like every other output.
inline void write_packing_csv(const std::filesystem::path& path, const Packing& p, const PackingMetadata& extra = {}) {
    io::write_file_atomically(path, packing_csv_string(p, extra));
}

namespace detail {
inline std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}
inline bool parse_double(std::string_view s, double& v) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && ec == std::errc() && end == s.data() + s.size();
}
// The first overlapping pair (in row order of the later one) deeper than max_overlap x the
// smaller radius, reported at the later row's x_m column. A sweep along x, not the cell list:
// a file may hold a sparse or far-flung set that a cell grid would refuse.
inline void check_overlaps(const Packing& p, const std::vector<std::size_t>& row_line, std::string_view source,
                           double max_overlap) {
    if (p.size() < 2) return;
    std::vector<std::size_t> order(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.position[a].x() < p.position[b].x(); });
    const double rmax = *std::max_element(p.radius.begin(), p.radius.end());
    std::vector<IndexPair> pairs;
    for (std::size_t u = 0; u < order.size(); ++u)
        for (std::size_t v = u + 1; v < order.size(); ++v) {
            const std::size_t a = order[u], b = order[v];
            if (p.position[b].x() - p.position[a].x() >= p.radius[a] + rmax) break;
            if ((p.position[b] - p.position[a]).norm() < p.radius[a] + p.radius[b])
                pairs.push_back({static_cast<std::uint32_t>(std::min(a, b)), static_cast<std::uint32_t>(std::max(a, b))});
        }
    std::sort(pairs.begin(), pairs.end(), [](const IndexPair& a, const IndexPair& b) {
        return a.second != b.second ? a.second < b.second : a.first < b.first;
    });
    for (const auto& [i, j] : pairs) {
        const double rmin = std::min(p.radius[i], p.radius[j]);
        const double d = (p.position[j] - p.position[i]).norm();
        const double overlap = (p.radius[i] + p.radius[j] - d) / rmin;
        if (!(overlap > max_overlap)) continue;
        throw PackingFileError(source, row_line[j], 1,
                               d == 0.0 ? fmt::format("particle coincides with the particle of line {} (same centre)", row_line[i])
                                        : fmt::format("particle overlaps the particle of line {} by {:.3g} x the smaller radius "
                                                      "(max_overlap {})", row_line[i], overlap, max_overlap));
    }
}
}  // namespace detail

namespace detail {
// parse_packing_csv's reader: the format tag, the metadata comments, the column header and the
// rows, each line by the function for what it is; errors name the source, the line and the column.
class PackingCsvParser {
public:
    explicit PackingCsvParser(std::string_view source) : source_(source) {}

    void line(std::string_view line) {
        ++line_no_;
        if (!tag_) {
            if (line != packing_format_tag)
                fail(fmt::format("not a crackle packing file: the first line must be '{}'", packing_format_tag));
            tag_ = true;
            return;
        }
        if (line.empty()) return;
        if (line.front() == '#') {
            if (!header_) metadata(line);  // comments after the header carry no metadata
            return;
        }
        if (!header_) column_header(line);
        else row(line);
    }

    Packing finish(const PackingReadOptions& options, PackingMetadata* metadata) {
        if (!tag_) throw PackingFileError(source_, 0, "empty file: not a crackle packing file");
        if (!header_) throw PackingFileError(source_, line_no_, fmt::format("no column header '{}'", packing_columns));
        if (p_.size() != expected_)
            throw PackingFileError(source_, line_no_, fmt::format("{} particle rows but 'particles: {}'", p_.size(), expected_));
        check_overlaps(p_, row_line_, source_, options.max_overlap);
        if (metadata) *metadata = std::move(meta_);
        return std::move(p_);
    }

private:
    [[noreturn]] void fail(std::string_view why) const { throw PackingFileError(source_, line_no_, why); }
    void number(std::string_view key, std::string_view v, double& out) const {
        if (!parse_double(v, out) || !std::isfinite(out)) fail(fmt::format("'{}' must be a finite number, got '{}'", key, v));
    }

    void metadata(std::string_view line) {
        const std::string_view body = trim(line.substr(1));
        const auto colon = body.find(':');
        if (colon == std::string_view::npos) return;
        const std::string_view key = body.substr(0, colon), value = trim(body.substr(colon + 1));
        if (key.empty() || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string_view::npos)
            return;  // a free comment that happens to contain ':'
        meta_.emplace_back(std::string(key), std::string(value));
        double v = 0.0;
        if (key == "width_m" || key == "height_m") {
            number(key, value, v);
            if (!(v > 0.0)) fail(fmt::format("'{}' must be > 0, got {}", key, v));
            (key == "width_m" ? p_.width : p_.height) = v;
            (key == "width_m" ? have_w_ : have_h_) = true;
        } else if (key == "particles") {
            number(key, value, v);
            if (!(v >= 0.0) || v != std::floor(v) || v > 4e9) fail(fmt::format("'particles' must be a count, got '{}'", value));
            expected_ = static_cast<std::size_t>(v);
            have_n_ = true;
        } else if (key == "seed") {
            const auto [e, ec] = std::from_chars(value.data(), value.data() + value.size(), p_.seed);
            if (ec != std::errc() || e != value.data() + value.size())
                fail(fmt::format("'seed' must be an unsigned integer, got '{}'", value));
        }
    }

    void column_header(std::string_view line) {
        if (line != packing_columns) fail(fmt::format("expected the column header '{}', got '{}'", packing_columns, line));
        for (auto [ok, key] : {std::pair{have_w_, "width_m"}, {have_h_, "height_m"}, {have_n_, "particles"}})
            if (!ok) fail(fmt::format("missing '# {}: ...' before the column header", key));
        header_ = true;
        p_.position.reserve(expected_), p_.radius.reserve(expected_), p_.phase.reserve(expected_);
    }

    void row(std::string_view line) {
        std::string_view f[4];
        std::size_t col[4] = {1, 1, 1, 1};
        std::size_t start = 0, count = 0;
        for (std::size_t k = 0; k <= line.size(); ++k)
            if (k == line.size() || line[k] == ',') {
                if (count < 4) f[count] = line.substr(start, k - start), col[count] = start + 1;
                ++count;
                start = k + 1;
            }
        if (count != 4) fail(fmt::format("expected 4 fields ({}), got {}", packing_columns, count));
        double x = 0, y = 0, r = 0, ph = 0;
        const char* names[] = {"x_m", "y_m", "radius_m", "phase"};
        double* out[] = {&x, &y, &r, &ph};
        auto fail_at = [&](int k, std::string_view why) { throw PackingFileError(source_, line_no_, col[k], why); };
        for (int k = 0; k < 4; ++k)
            if (!parse_double(f[k], *out[k]) || !std::isfinite(*out[k]))
                fail_at(k, fmt::format("{} must be a finite number, got '{}'", names[k], trim(f[k])));
        if (!(r > 0.0)) fail_at(2, fmt::format("radius_m must be > 0, got {}", r));
        if (ph != std::floor(ph) || ph < 0 || ph > 65535) fail_at(3, fmt::format("phase must be an integer 0-65535, got {}", ph));
        if (x < 0.0 || x > p_.width || y < 0.0 || y > p_.height)
            fail_at(x < 0.0 || x > p_.width ? 0 : 1,
                    fmt::format("centre ({}, {}) lies outside the box [0, {}] x [0, {}]", x, y, p_.width, p_.height));
        if (p_.size() == expected_) fail(fmt::format("more rows than 'particles: {}'", expected_));
        p_.position.emplace_back(x, y);
        p_.radius.push_back(r);
        p_.phase.push_back(static_cast<std::uint16_t>(ph));
        row_line_.push_back(line_no_);
    }

    std::string_view source_;
    Packing p_;
    std::vector<std::size_t> row_line_;  // file line of each particle
    PackingMetadata meta_;
    std::size_t line_no_ = 0, expected_ = 0;
    bool tag_ = false, header_ = false, have_w_ = false, have_h_ = false, have_n_ = false;
};
}  // namespace detail

// Parses a packing file's text; `source` names it in errors. Metadata (all keys, as written)
// goes to `metadata` if given.
inline Packing parse_packing_csv(std::string_view text, std::string_view source = "<text>",
                                 PackingMetadata* metadata = nullptr, const PackingReadOptions& options = {}) {
    require_non_negative("packing max_overlap", options.max_overlap);
    detail::PackingCsvParser parser(source);
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        parser.line(detail::trim(text.substr(pos, end - pos)));
        pos = end + 1;
    }
    return parser.finish(options, metadata);
}

inline Packing read_packing_csv(const std::filesystem::path& path, PackingMetadata* metadata = nullptr,
                                const PackingReadOptions& options = {}) {
    const std::string text = io::read_text_file(path);
    return parse_packing_csv(text, path.string(), metadata, options);
}

}  // namespace crackle::specimen
