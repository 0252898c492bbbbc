#pragma once
// Damage events of a bonded specimen, classified the way the paper counts and draws them
// (sections 4.2, 5.3; Figs 12, 19-22): matrix cracks (a matrix-matrix parallel bond broken in
// tension or shear), fibre/matrix debonding (an interface pair that has failed, i.e. fully
// softened), interface yield (an interface that began to soften: counted apart, not a crack),
// and fibre breaks (a fibre-fibre parallel bond broken). Counts per type, damage marks for
// io::write_svg (black matrix cracks, red debonding, blue fibre breaks) and a damage map writer
// (SVG + PNG, like Fig 12) for the events up to any step.
// An event is classified by the law that produced it (by type, found in the composition's
// Laws<...>) and the phases of its two particles; phases default to 0 matrix, 1 fibre.
#include "crackle/events.hpp"
#include "crackle/io/png.hpp"
#include "crackle/io/snapshot.hpp"
#include "crackle/io/svg.hpp"
#include "crackle/law/parallel_bond.hpp"
#include "crackle/law/softening_interface.hpp"
#include "crackle/model_parts.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace crackle {

enum class DamageType : std::uint8_t {
    matrix_crack_tension,
    matrix_crack_shear,
    debonding,        // interface failed (removed)
    interface_yield,  // interface reached its strength and began to soften
    fibre_break_tension,
    fibre_break_shear,
    other,            // a bond between other phases, or a law this file does not know
};
inline constexpr int damage_type_count = 7;

constexpr const char* to_string(DamageType t) {
    switch (t) {
        case DamageType::matrix_crack_tension: return "matrix_crack_tension";
        case DamageType::matrix_crack_shear: return "matrix_crack_shear";
        case DamageType::debonding: return "debonding";
        case DamageType::interface_yield: return "interface_yield";
        case DamageType::fibre_break_tension: return "fibre_break_tension";
        case DamageType::fibre_break_shear: return "fibre_break_shear";
        case DamageType::other: return "other";
    }
    return "?";
}

struct DamagePhases {
    std::uint16_t matrix = 0;
    std::uint16_t fibre = 1;
};

struct DamageCounts {
    std::array<std::size_t, damage_type_count> by_type{};

    std::size_t operator[](DamageType t) const { return by_type[static_cast<std::size_t>(t)]; }
    std::size_t matrix_cracks() const { return (*this)[DamageType::matrix_crack_tension] + (*this)[DamageType::matrix_crack_shear]; }
    std::size_t fibre_breaks() const { return (*this)[DamageType::fibre_break_tension] + (*this)[DamageType::fibre_break_shear]; }
    std::size_t debondings() const { return (*this)[DamageType::debonding]; }
    std::size_t interface_yields() const { return (*this)[DamageType::interface_yield]; }
};

namespace detail {
enum class LawKind : std::uint8_t { parallel_bond, interface, other };

template <class Law>
constexpr LawKind law_kind() {
    if constexpr (std::is_same_v<Law, law::ParallelBond>) return LawKind::parallel_bond;
    else if constexpr (std::is_same_v<Law, law::SofteningInterface>) return LawKind::interface;
    else return LawKind::other;
}

template <class List>
struct LawKinds;
template <class... L>
struct LawKinds<Laws<L...>> {
    static constexpr std::array<LawKind, sizeof...(L)> value{law_kind<L>()...};
};
}  // namespace detail

// What one event is, for a composition M (a Model: M::LawList names its laws). `none` outcomes
// are not events and count as other.
template <class M>
DamageType classify(const PairEvent<2>& e, DamagePhases ph = {}) {
    using detail::LawKind;
    constexpr auto kinds = detail::LawKinds<typename M::LawList>::value;
    const LawKind kind = e.law < kinds.size() ? kinds[e.law] : LawKind::other;
    const bool mm = e.phase_i == ph.matrix && e.phase_j == ph.matrix;
    const bool ff = e.phase_i == ph.fibre && e.phase_j == ph.fibre;
    const bool fm = (e.phase_i == ph.fibre && e.phase_j == ph.matrix) || (e.phase_i == ph.matrix && e.phase_j == ph.fibre);
    if (kind == LawKind::interface) {
        if (e.outcome == PairOutcome::yielded) return DamageType::interface_yield;
        return removes_pair(e.outcome) ? DamageType::debonding : DamageType::other;
    }
    if (kind == LawKind::parallel_bond && removes_pair(e.outcome)) {
        const bool tension = e.outcome == PairOutcome::broke_tension;
        if (mm) return tension ? DamageType::matrix_crack_tension : DamageType::matrix_crack_shear;
        if (ff) return tension ? DamageType::fibre_break_tension : DamageType::fibre_break_shear;
        if (fm) return DamageType::debonding;  // a fibre-matrix parallel bond, if a model makes one
    }
    return DamageType::other;
}

inline constexpr std::int64_t all_steps = std::numeric_limits<std::int64_t>::max();

// Counts of the events with step <= up_to_step.
template <class M>
DamageCounts count_damage(std::span<const PairEvent<2>> events, std::int64_t up_to_step = all_steps,
                          DamagePhases ph = {}) {
    DamageCounts c;
    for (const auto& e : events)
        if (e.step <= up_to_step) ++c.by_type[static_cast<std::size_t>(classify<M>(e, ph))];
    return c;
}

// The picture's kind of a damage type; -1 for types not drawn (yield, unless asked for: then
// it is drawn as `other`).
inline int mark_kind(DamageType t, bool draw_yield = false) {
    switch (t) {
        case DamageType::matrix_crack_tension:
        case DamageType::matrix_crack_shear: return io::DamageMark::matrix_crack;
        case DamageType::debonding: return io::DamageMark::debonding;
        case DamageType::fibre_break_tension:
        case DamageType::fibre_break_shear: return io::DamageMark::fibre_break;
        case DamageType::interface_yield: return draw_yield ? io::DamageMark::other : -1;
        case DamageType::other: return io::DamageMark::other;
    }
    return io::DamageMark::other;
}

// Marks of the events with step <= up_to_step, at the contact point where each happened.
template <class M>
std::vector<io::DamageMark> damage_marks(std::span<const PairEvent<2>> events, std::int64_t up_to_step = all_steps,
                                         bool draw_yield = false, DamagePhases ph = {}) {
    std::vector<io::DamageMark> out;
    for (const auto& e : events) {
        if (e.step > up_to_step) continue;
        const int k = mark_kind(classify<M>(e, ph), draw_yield);
        if (k >= 0) out.push_back({e.position, k});
    }
    return out;
}

// The same at the pairs' contact points now (midway through the gap between particles i and
// j of `model`), so that a map of a deformed specimen shows each mark where its pair is.
template <class M>
std::vector<io::DamageMark> damage_marks_now(const M& model, std::span<const PairEvent<2>> events,
                                             std::int64_t up_to_step = all_steps, bool draw_yield = false,
                                             DamagePhases ph = {}) {
    auto out = damage_marks<M>(events, up_to_step, draw_yield, ph);
    const auto& x = model.particles().position;
    const auto& r = model.particles().radius;
    std::size_t k = 0;
    for (const auto& e : events) {
        if (e.step > up_to_step || mark_kind(classify<M>(e, ph), draw_yield) < 0) continue;
        if (e.i < x.size() && e.j < x.size()) {
            const Vec<2> d = x[e.j] - x[e.i];
            const double dist = d.norm();
            if (dist > 0.0) out[k].position = x[e.i] + (r[e.i] + 0.5 * (dist - r[e.i] - r[e.j])) / dist * d;
        }
        ++k;
    }
    return out;
}

// The last sampled step whose strain has not passed `strain` (samples in time order, strains
// monotonic along the load), to ask for a map "at 0.7 % strain"; -1 if none.
inline std::int64_t step_at_strain(std::span<const std::int64_t> steps, std::span<const double> strains, double strain) {
    if (steps.size() != strains.size())
        throw InvalidArgument(fmt::format("step_at_strain: {} steps but {} strains", steps.size(), strains.size()));
    std::int64_t s = -1;
    for (std::size_t k = 0; k < steps.size(); ++k)
        if (std::abs(strains[k]) <= std::abs(strain)) s = steps[k];
        else break;
    return s;
}

// A model's particles now (positions, radii, phases and the motion fields it has) with its
// time and step, for the picture and VTK writers.
template <class M>
io::ParticleSnapshot<2> particle_snapshot(const M& model) {
    auto s = io::snapshot_of<2>(model.particles());
    s.time = model.time();
    s.step = static_cast<long>(model.step_count());
    return s;
}

struct DamageMapFiles {
    std::filesystem::path svg, png;
    bool png_written = false;  // false when no SVG converter is installed
    DamageCounts counts;
};

// Fig 12-style damage map: the model's particles as they are now, fibre outlines (for a deformed
// RVE, specimen::current_fibre_outlines), and the marks of the events up to `up_to_step` at
// their pairs' current contact points. Writes `svg_path` and the PNG beside it (same name, .png).
template <class M>
DamageMapFiles write_damage_map(const std::filesystem::path& svg_path, const M& model,
                                std::span<const PairEvent<2>> events, std::span<const io::FibreOutline> fibres,
                                std::int64_t up_to_step = all_steps, io::SvgOptions options = {},
                                bool draw_yield = false, DamagePhases ph = {}) {
    DamageMapFiles f;
    f.svg = svg_path;
    f.png = svg_path;
    f.png.replace_extension(".png");
    f.counts = count_damage<M>(events, up_to_step, ph);
    const auto marks = damage_marks_now(model, events, up_to_step, draw_yield, ph);
    io::write_svg(f.svg, particle_snapshot(model), marks, fibres, options);
    f.png_written = io::svg_to_png(f.svg, f.png);
    return f;
}

}  // namespace crackle
