#pragma once
// ParaView output: one VTK XML PolyData (.vtp) file per frame, and a .pvd collection that
// indexes the frames by time. In ParaView: open the .pvd, apply Glyph (Sphere, Scale Array =
// radius, Scale Factor = 2 since the sphere source has unit diameter) and colour by any array.
// ASCII, shortest round-trip numbers: frames are for looking at, not for restarting.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/snapshot.hpp"
#include "crackle/io/xml.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace crackle::io {

namespace detail {

inline void vtk_value(fmt::memory_buffer& out, double v) {
    // VTK's ASCII reader cannot parse nan/inf; such values become 0 and are flagged in the
    // "finite" array, so a frame dumped just before an instability still opens.
    if (std::isfinite(v)) fmt::format_to(std::back_inserter(out), "{}", v);
    else out.push_back('0');
}

template <int D>
void vtk_vec3(fmt::memory_buffer& out, const Vec<D>& v) {
    vtk_value(out, v[0]);
    out.push_back(' ');
    vtk_value(out, v[1]);
    out.push_back(' ');
    if constexpr (D == 3) vtk_value(out, v[2]);
    else out.push_back('0');  // 2D lies in the z = 0 plane
}

template <class Range, class Emit>
void vtk_array(fmt::memory_buffer& out, std::string_view type, std::string_view name, int components,
               const Range& values, Emit emit) {
    fmt::format_to(std::back_inserter(out),
                   "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                   type, name, components);
    for (const auto& v : values) {
        out.append(std::string_view("          "));
        emit(out, v);
        out.push_back('\n');
    }
    out.append(std::string_view("        </DataArray>\n"));
}

template <int D>
bool particle_finite(const ParticleSnapshot<D>& s, std::size_t i) {
    bool ok = all_finite(s.position[i]);
    if (!s.velocity.empty()) ok = ok && all_finite(s.velocity[i]);
    if (!s.force.empty()) ok = ok && all_finite(s.force[i]);
    if (!s.radius.empty()) ok = ok && std::isfinite(s.radius[i]);
    if (!s.spin.empty()) ok = ok && all_finite(s.spin[i]);
    return ok;
}

}  // namespace detail

// The .vtp text for one snapshot. Arrays present: radius, velocity, force (3 components,
// z = 0 in 2D), phase and broken_pairs (Int32), spin (1 component in 2D, 3 in 3D), each only
// when the snapshot has it; "finite" (UInt8) only when some value was not finite. Field data
// TimeValue and Step carry the time.
template <int D>
std::string vtp_string(const ParticleSnapshot<D>& s) {
    static_assert(D == 2 || D == 3, "vtp_string: D must be 2 or 3");
    s.validate();
    const std::size_t n = s.size();
    fmt::memory_buffer out;
    auto put = [&out](std::string_view t) { out.append(t); };
    put("<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <PolyData>\n    <FieldData>\n"
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">");
    detail::vtk_value(out, s.time);
    fmt::format_to(std::back_inserter(out),
                   "</DataArray>\n"
                   "      <DataArray type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
                   "    </FieldData>\n"
                   "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" "
                   "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                   s.step, n, n);

    std::vector<std::uint8_t> finite(n);
    bool all_ok = true;
    for (std::size_t i = 0; i < n; ++i) {
        finite[i] = detail::particle_finite(s, i) ? 1 : 0;
        all_ok = all_ok && finite[i];
    }

    put(s.radius.empty() ? "      <PointData>\n" : "      <PointData Scalars=\"radius\">\n");
    auto scalar = [](fmt::memory_buffer& o, double v) { detail::vtk_value(o, v); };
    auto vec3 = [](fmt::memory_buffer& o, const Vec<D>& v) { detail::vtk_vec3<D>(o, v); };
    auto integer = [](fmt::memory_buffer& o, auto v) { fmt::format_to(std::back_inserter(o), "{}", v); };
    if (!s.radius.empty()) detail::vtk_array(out, "Float64", "radius", 1, s.radius, scalar);
    if (!s.velocity.empty()) detail::vtk_array(out, "Float64", "velocity", 3, s.velocity, vec3);
    if (!s.force.empty()) detail::vtk_array(out, "Float64", "force", 3, s.force, vec3);
    if (!s.phase.empty()) detail::vtk_array(out, "Int32", "phase", 1, s.phase, integer);
    if (!s.broken_pairs.empty()) detail::vtk_array(out, "Int32", "broken_pairs", 1, s.broken_pairs, integer);
    if (!s.spin.empty()) {
        if constexpr (D == 2) detail::vtk_array(out, "Float64", "spin", 1, s.spin, scalar);
        else detail::vtk_array(out, "Float64", "spin", 3, s.spin, vec3);
    }
    if (!all_ok)
        detail::vtk_array(out, "UInt8", "finite", 1, finite,
                          [](fmt::memory_buffer& o, std::uint8_t v) { o.push_back(v ? '1' : '0'); });
    put("      </PointData>\n      <Points>\n");
    detail::vtk_array(out, "Float64", "position", 3, s.position, vec3);
    put("      </Points>\n      <Verts>\n");
    // One vertex cell per particle, so the points also show without a Glyph filter.
    put("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (std::size_t i = 0; i < n; ++i) fmt::format_to(std::back_inserter(out), "{}{}", i, (i % 16 == 15) ? '\n' : ' ');
    put("\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (std::size_t i = 0; i < n; ++i)
        fmt::format_to(std::back_inserter(out), "{}{}", i + 1, (i % 16 == 15) ? '\n' : ' ');
    put("\n        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    return fmt::to_string(out);
}

// Writes the frame atomically (path.partial, then rename), so ParaView never reads half a frame.
template <int D>
void write_vtp(const std::filesystem::path& path, const ParticleSnapshot<D>& s) {
    write_file_atomically(path, vtp_string(s));
}

// A .pvd time-series index. The index is rewritten (atomically) after every add, so it is a
// complete, valid file at all times and ParaView can open a run while it is still going.
// Constructing starts a new, empty collection, replacing any file already at the path.
class PvdCollection {
public:
    explicit PvdCollection(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) { rewrite(); }

    // Adds an existing dataset file at `time` (s). Stored relative to the .pvd's directory
    // when possible, so the output folder can be moved as a whole.
    void add(double time, const std::filesystem::path& dataset) {
        require_finite("PvdCollection time", time);
        namespace fs = std::filesystem;
        const fs::path base = fs::absolute(path_).parent_path();
        fs::path rel = fs::absolute(dataset).lexically_normal().lexically_relative(base.lexically_normal());
        if (rel.empty()) rel = fs::absolute(dataset);
        entries_.emplace_back(time, rel.generic_string());
        rewrite();
    }

    // Writes the snapshot as "<stem>_NNNNNN.vtp" next to the .pvd, adds it at s.time, and
    // returns the frame's path. Frames are numbered in the order written, not by step.
    template <int D>
    std::filesystem::path write_frame(const ParticleSnapshot<D>& s) {
        std::filesystem::path frame = path_.parent_path() /
                                      fmt::format("{}_{:06}.vtp", path_.stem().string(), entries_.size());
        write_vtp(frame, s);
        add(s.time, frame);
        return frame;
    }

    const std::filesystem::path& path() const { return path_; }
    std::size_t size() const { return entries_.size(); }

private:
    void rewrite() const {
        fmt::memory_buffer out;
        out.append(std::string_view(
            "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n"));
        for (const auto& [t, file] : entries_)
            fmt::format_to(std::back_inserter(out), "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                           t, xml_escape(file));
        out.append(std::string_view("  </Collection>\n</VTKFile>\n"));
        write_file_atomically(path_, std::string_view(out.data(), out.size()));
    }

    std::filesystem::path path_;
    std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace crackle::io
