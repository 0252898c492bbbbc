#pragma once
// PNG copies of the SVG pictures, made by an external converter (rsvg-convert) when one is
// installed. Having no converter is normal, not an error: the SVG is the real output.
#include "crackle/core/error.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace crackle::io {

// The first executable called `program` in $PATH, searched directly (no shell involved).
inline std::optional<std::filesystem::path> find_on_path(std::string_view program) {
    const char* env = std::getenv("PATH");
    if (!env) return std::nullopt;
    const std::string_view dirs(env);
    std::size_t start = 0;
    while (start <= dirs.size()) {
        std::size_t end = dirs.find(':', start);
        if (end == std::string_view::npos) end = dirs.size();
        const std::string_view dir = dirs.substr(start, end - start);
        const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / program;
        std::error_code ec;
        const auto st = std::filesystem::status(candidate, ec);
        using std::filesystem::perms;
        if (!ec && std::filesystem::is_regular_file(st) &&
            (st.permissions() & (perms::owner_exec | perms::group_exec | perms::others_exec)) != perms::none)
            return candidate;
        start = end + 1;
    }
    return std::nullopt;
}

namespace detail {
// POSIX shell single quoting: safe for any path, including spaces and quotes.
inline std::string shell_quote(std::string_view s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'') out += "'\\''";
        else out += c;
    }
    return out + "'";
}
}  // namespace detail

// Converts an SVG file to PNG `width_px` wide (0: the SVG's own size). Returns true when
// the PNG was written; false when no converter is installed or the converter failed (its
// own message goes to stderr). Throws std::runtime_error if the SVG does not exist, and
// InvalidArgument for a negative width.
inline bool svg_to_png(const std::filesystem::path& svg_path, const std::filesystem::path& png_path,
                       int width_px = 0) {
    if (width_px < 0) throw_invalid("svg_to_png width_px", width_px, "must be >= 0 (0 keeps the SVG's size)");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(svg_path, ec))
        throw std::runtime_error(fmt::format("svg_to_png: no SVG file at '{}'", svg_path.string()));
    const auto converter = find_on_path("rsvg-convert");
    if (!converter) return false;
    std::filesystem::remove(png_path, ec);  // so a stale PNG is never reported as success
    std::string cmd = detail::shell_quote(converter->string());
    if (width_px > 0) cmd += fmt::format(" -w {}", width_px);
    cmd += " -o " + detail::shell_quote(png_path.string()) + " " + detail::shell_quote(svg_path.string());
    const int rc = std::system(cmd.c_str());
    return rc == 0 && std::filesystem::is_regular_file(png_path, ec) && std::filesystem::file_size(png_path, ec) > 0;
}

}  // namespace crackle::io
