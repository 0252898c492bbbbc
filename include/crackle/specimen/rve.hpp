#pragma once
// A fibre RVE (paper section 4.1, Fig 8): random fibres (generate_fibre_layout) over a
// radius-expansion packing of the same box, phases by geometry, three pair laws.
//  - Phases: a particle whose centre lies inside a fibre (fibre_containing, boundary included)
//    is fibre (1), every other particle matrix (0). Exact: no tolerance, no smoothing.
//  - Pairs (bond_pairs): both matrix -> matrix parallel bond; both in the same fibre -> fibre
//    parallel bond; fibre-matrix -> SofteningInterface (the interface, "phase 2", is a pair
//    property). Particles of two different fibres (fibres closer than a particle) also get the
//    interface: between two fibres the weak link is the interface, not glass.
//  - Materials: RveSpec::materials; its default is Table 2's placeholders (see BondedMaterial),
//    the programs pass the calibration (rve_materials_from / shipped_rve_materials). The
//    interface is as stiff as the fibre (paper 4.1) with strength = the matrix cohesion, 39.7
//    MPa (Eq 25, Y_mc 120 MPa, phi 23 deg), in both modes; its softening is
//    SofteningInterface's default (stated there).
//  - Wall-bounded like the paper's tests (platens/boundary particles), so the fibre layout is
//    wall-bounded too (periodic = false, fibres kept wall_gap from the walls).
//  - Seeded: RVE #k uses seed k for the fibre layout and for the packing, whose packing is then
//    the matrix packing make_specimen --seed k writes (so either may be reused).
#include "crackle/law/mohr_coulomb.hpp"
#include "crackle/law/softening_interface.hpp"
#include "crackle/specimen/interface_perimeter.hpp"
#include "crackle/specimen/bonding.hpp"
#include "crackle/specimen/fibre_layout.hpp"
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/rve_materials.hpp"
#include "crackle/specimen/spatial_order.hpp"
#include "crackle/io/svg.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace crackle::specimen {

inline constexpr std::uint16_t matrix_phase = 0;
inline constexpr std::uint16_t fibre_phase = 1;

using RveModel = Model<Dim<2>, storage::SoA, neighbour::CellList,
                       Laws<law::LinearContact, law::ParallelBond, law::SofteningInterface>,
                       integrate::Leapfrog<damping::Local>>;

struct RveSpec {
    double box = 63e-6;            // m, side of the square RVE [paper 4.1]
    double volume_fraction = materials::fibre_volume_fraction;
    std::uint64_t seed = 1;        // RVE #seed
    FibreLayoutSpec fibres{};      // diameters, gaps, iterations; box, V_f, seed, periodic are set from above
    PackingSpec packing{};         // radii, porosity, ...; width, height, seed are set from above
    BondingSpec bonding{};
    RveMaterials materials{};
    // Renumber the packing along a space-filling curve before assembly (spatial_order.hpp):
    // faster steps, above all on two threads (docs/benchmarks.md). Off by default for now: every
    // RVE result on record was made in placement order, and a renumbered RVE is the same discs
    // in another summation order, so its cascades of breaks (and strengths) differ within the
    // realisation scatter, not bit for bit.
    bool spatial_order = false;
};

// The materials into `s`, and the bonding rule they were calibrated with (RveMaterials::
// bond_gap_ratio; built-in materials keep s.bonding's).
inline RveSpec& with_materials(RveSpec& s, const RveMaterials& m) {
    s.materials = m;
    if (std::isfinite(m.bond_gap_ratio)) s.bonding.gap_ratio = m.bond_gap_ratio;
    return s;
}

struct RveCounts {
    std::size_t fibres = 0;
    std::size_t particles = 0, fibre_particles = 0, matrix_particles = 0;
    std::size_t matrix_bonds = 0, fibre_bonds = 0;
    std::size_t interface_pairs = 0;     // all SofteningInterface pairs
    std::size_t fibre_fibre_interfaces = 0;  // of which between particles of two different fibres
    double particle_fibre_fraction = 0.0;    // fibre particles' disc area / all particles' disc area
};

struct Rve {
    FibreLayout layout;
    Packing packing;           // with phases (by these positions: the packing's, before presettling;
                               // radii as bonded, after installing sigma_0)
    std::vector<int> fibre_of; // fibre index of each particle, -1 for matrix
    RveModel model;
    RveCounts counts;
    BondingReport bonding;
    double settle_displacement = 0.0;  // m, largest particle displacement while presettling
    std::size_t edge_crossings = 0;    // settled centres on the other side of a fibre edge
    PerimeterShareReport interface_shares{};  // when the interface's strength is per perimeter length
};

// An empty RVE composition with the materials by phase: contacts per particle phase, parallel
// bonds matrix-matrix and fibre-fibre, the interface fibre-matrix (and fibre-fibre across fibres).
inline RveModel make_rve_model(const RveMaterials& mat = {}) {
    law::LinearContact contact;
    contact.set_material(matrix_phase, mat.matrix.contact());
    contact.set_material(fibre_phase, mat.fibre.contact());
    law::ParallelBond bond;
    bond.set_material(matrix_phase, matrix_phase, mat.matrix.bond());
    bond.set_material(fibre_phase, fibre_phase, mat.fibre.bond());
    law::SofteningInterface iface;
    iface.set_material(matrix_phase, fibre_phase, mat.interface);
    iface.set_material(fibre_phase, fibre_phase, mat.interface);
    return RveModel(contact, bond, iface);
}

// Fibre of each particle by its centre (exact), -1 for matrix.
inline std::vector<int> fibre_index_of(const FibreLayout& layout, const Packing& p) {
    std::vector<int> f(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) f[i] = fibre_containing(layout, p.position[i]);
    return f;
}

// Sets each particle's phase from the layout; returns fibre_index_of.
inline std::vector<int> assign_phases(Packing& p, const FibreLayout& layout) {
    auto f = fibre_index_of(layout, p);
    for (std::size_t i = 0; i < p.size(); ++i) p.phase[i] = f[i] >= 0 ? fibre_phase : matrix_phase;
    return f;
}

// Fibre outlines for the pictures (io::write_svg, write_damage_map).
inline std::vector<io::FibreOutline> fibre_outlines(const FibreLayout& layout) {
    std::vector<io::FibreOutline> out;
    for (const auto& f : layout.fibres) out.push_back({f.centre, f.radius});
    return out;
}

// Outlines moved with their fibres: each by the mean displacement of its particles since the
// packing (fibres hardly deform; drawn at rest they drift away from their particles under load).
inline std::vector<io::FibreOutline> current_fibre_outlines(const Rve& rve) {
    auto out = fibre_outlines(rve.layout);
    std::vector<Vec<2>> shift(out.size(), Vec<2>::Zero());
    std::vector<int> n(out.size(), 0);
    const auto& x = rve.model.particles().position;
    for (std::size_t i = 0; i < rve.fibre_of.size() && i < x.size(); ++i)
        if (const int f = rve.fibre_of[i]; f >= 0) shift[f] += x[i] - rve.packing.position[i], ++n[f];
    for (std::size_t f = 0; f < out.size(); ++f)
        if (n[f] > 0) out[f].centre += shift[f] / n[f];
    return out;
}

// Reads a file of write_fibres_csv (header x_m,y_m,radius_m; one fibre a row) as a layout of
// the given box. Errors name the file and line (PackingFileError).
inline FibreLayout read_fibres_csv(const std::filesystem::path& path, double box, bool periodic = false) {
    require_positive("fibre layout box", box);
    const std::string text = io::read_text_file(path);
    const std::string src = path.string();
    FibreLayout l;
    l.box = box;
    l.periodic = periodic;
    std::size_t pos = 0, line_no = 0;
    bool header = false;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        const std::string_view line = detail::trim(std::string_view(text).substr(pos, end - pos));
        pos = end + 1;
        ++line_no;
        if (line.empty() || line.front() == '#') continue;
        if (!header) {
            if (line != "x_m,y_m,radius_m")
                throw PackingFileError(src, line_no, fmt::format("expected the header 'x_m,y_m,radius_m', got '{}'", line));
            header = true;
            continue;
        }
        double v[3];
        std::size_t start = 0, k = 0;
        for (std::size_t c = 0; c <= line.size(); ++c)
            if (c == line.size() || line[c] == ',') {
                if (k < 3 && !(detail::parse_double(line.substr(start, c - start), v[k]) && std::isfinite(v[k])))
                    throw PackingFileError(src, line_no, fmt::format("field {} is not a finite number", k + 1));
                ++k, start = c + 1;
            }
        if (k != 3) throw PackingFileError(src, line_no, fmt::format("expected 3 fields (x_m,y_m,radius_m), got {}", k));
        if (!(v[2] > 0.0)) throw PackingFileError(src, line_no, fmt::format("radius_m must be > 0, got {}", v[2]));
        l.fibres.push_back({Vec<2>(v[0], v[1]), v[2]});
    }
    if (!header) throw PackingFileError(src, line_no, "no header 'x_m,y_m,radius_m'");
    l.min_gap_found = min_surface_gap(l);
    return l;
}

// Builds the bonded RVE from a layout and a packing of the same box (phases are overwritten).
inline Rve assemble_rve(FibreLayout layout, Packing packing, const RveMaterials& mat = {}, const BondingSpec& bs = {}) {
    detail::validate(bs);
    const double tol = 1e-9 * layout.box;
    if (std::abs(packing.width - layout.box) > tol || std::abs(packing.height - layout.box) > tol)
        throw InvalidArgument(fmt::format("RVE: packing box {} x {} m differs from the fibre layout's box {} m",
                                          packing.width, packing.height, layout.box));
    if (layout.periodic)
        throw InvalidArgument("RVE: the fibre layout is periodic but the RVE is wall-bounded; generate it with "
                              "periodic = false");
    if (std::isfinite(mat.bond_gap_ratio) && bs.gap_ratio != mat.bond_gap_ratio)
        throw InvalidArgument(fmt::format("RVE: bonding gap_ratio {} differs from the {} the materials were calibrated "
                                          "at ({}); bond alike (specimen::with_materials)", bs.gap_ratio,
                                          mat.bond_gap_ratio, mat.matrix_file));
    require_positive("matrix density", mat.matrix.density);
    require_positive("fibre density", mat.fibre.density);
    Rve rve;
    rve.fibre_of = assign_phases(packing, layout);
    rve.model = make_rve_model(mat);

    add_packing(rve.model, packing,
                [&](std::uint16_t ph) { return ph == fibre_phase ? mat.fibre.density : mat.matrix.density; },
                wall_stiffness(bs, mat.matrix));
    // Presettle unbonded (see bonding.hpp). Phases stay those of the packing's positions; the
    // settling moves particles by a small fraction of a radius, reported with the centres it
    // carries across a fibre edge.
    rve.bonding.presettle_steps =
        presettle_and_install(rve.model, packing.width, packing.height, bs, rve.bonding.installed, "unbonded RVE");
    packing.radius = rve.model.particles().radius;  // as bonded: sigma_0 scaled them (installed_stress.hpp)
    const auto& x = rve.model.particles().position;
    for (std::size_t i = 0; i < packing.size(); ++i) {
        rve.settle_displacement = std::max(rve.settle_displacement, (x[i] - packing.position[i]).norm());
        rve.edge_crossings += fibre_containing(layout, x[i]) != rve.fibre_of[i];
    }
    auto& c = rve.counts;
    bond_settled(rve.model, packing.width, packing.height, bs, [&](std::uint32_t i, std::uint32_t j) {
        const int fi = rve.fibre_of[i], fj = rve.fibre_of[j];
        if (fi < 0 && fj < 0) rve.model.bond<law::ParallelBond>(i, j), ++c.matrix_bonds;
        else if (fi == fj) rve.model.bond<law::ParallelBond>(i, j), ++c.fibre_bonds;
        else {
            rve.model.bond<law::SofteningInterface>(i, j);
            ++c.interface_pairs;
            c.fibre_fibre_interfaces += fi >= 0 && fj >= 0;
        }
    }, rve.bonding);
    if (mat.interface_reading.strength_basis == InterfaceStrengthBasis::fibre_perimeter)
        rve.interface_shares = apportion_interface_perimeter(rve.model, layout, rve.fibre_of);
    c.fibres = layout.fibres.size();
    c.particles = packing.size();
    double fa = 0.0, all = 0.0;
    for (std::size_t i = 0; i < packing.size(); ++i) {
        const double a = std::numbers::pi * packing.radius[i] * packing.radius[i];
        all += a;
        if (packing.phase[i] == fibre_phase) ++c.fibre_particles, fa += a;
    }
    c.matrix_particles = c.particles - c.fibre_particles;
    c.particle_fibre_fraction = all > 0 ? fa / all : 0.0;
    rve.layout = std::move(layout);
    rve.packing = std::move(packing);
    return rve;
}

namespace detail {
inline FibreLayoutSpec layout_spec(const RveSpec& s) {
    FibreLayoutSpec f = s.fibres;
    f.box = s.box;
    f.volume_fraction = s.volume_fraction;
    f.seed = s.seed;
    f.periodic = false;
    return f;
}
}  // namespace detail

// RVE #seed: fibre layout and packing both from spec.seed.
inline Rve make_rve(const RveSpec& s) {
    require_positive("RVE box", s.box);
    auto layout = generate_fibre_layout(detail::layout_spec(s));  // validates V_f before any packing work
    PackingSpec ps = s.packing;
    ps.width = ps.height = s.box;
    ps.seed = s.seed;
    auto packing = pack_radius_expansion(ps);
    if (s.spatial_order) packing = spatially_ordered(packing);
    return assemble_rve(std::move(layout), std::move(packing), s.materials, s.bonding);
}

// The same with a packing made earlier (read from a file, say); its box must be spec.box.
inline Rve make_rve(const RveSpec& s, Packing packing) {
    require_positive("RVE box", s.box);
    if (s.spatial_order) packing = spatially_ordered(packing);
    return assemble_rve(generate_fibre_layout(detail::layout_spec(s)), std::move(packing), s.materials, s.bonding);
}

}  // namespace crackle::specimen
