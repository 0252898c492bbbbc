#pragma once
// Linear contact with Coulomb friction (paper Eqs 1-4): normal and shear springs of the
// two particles in series; the normal force follows the overlap, the shear force is
// incremental and capped at friction x normal force. No tension: separated pairs carry
// nothing and forget their shear history.
//
// Per phase pair, a contact mode (set_contact_mode; ContactMode::always by default):
//  - always: the contact acts whenever the particles touch, beside any bond (PFC's parallel
//    bond acts in parallel with its linear contact);
//  - unbonded: not while some bond law holds an intact bond between the two; the Model gives
//    such a contact zero springs (Params{}) and its own Params back once the bond has gone
//    (engine/contact_rebuild.hpp). For a bond law that is the pair's whole contact model
//    until it fails (PFC: one model per contact, e.g. the contact-softening interface);
//  - never: zero springs always (an experiment: what the contact carries).
#include "crackle/core/error.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/law/phase_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace crackle::law {

// Per-particle (per-phase) contact properties, as PFC's ball kn, ks and friction.
struct ContactMaterial {
    double kn = 0.0;        // N/m, this particle's normal spring
    double ks = 0.0;        // N/m, this particle's shear spring
    double friction = 0.5;  // Coulomb coefficient
};

enum class ContactMode : std::uint8_t { always, unbonded, never };

// Springs in series (Eqs 3-4).
inline double series_stiffness(double a, double b) { return (a > 0.0 && b > 0.0) ? a * b / (a + b) : 0.0; }

struct LinearContact {
    static constexpr PairSource source = PairSource::contacts;
    static constexpr bool produces_torque = true;
    static constexpr bool can_break = false;
    static constexpr bool rests_when_apart = true;  // compute's first branch: no tension, no memory
    static constexpr const char* name = "linear_contact";

    struct Params {  // Params{}: zero springs, carries nothing
        double kn = 0.0;        // pair stiffnesses after the series rule
        double ks = 0.0;
        double friction = 0.0;  // smaller of the two particles' coefficients
    };
    struct State {
        double normal_force = 0.0;  // compression positive, kept for energy and output
        double shear_force = 0.0;   // along the tangent (2D); on particle j
        bool sliding = false;
    };

    // Material of each phase (PhasePairTable's diagonal); a pair combines its two phases'.
    LinearContact() = default;
    explicit LinearContact(ContactMaterial all) : materials_("LinearContact", "contact material", validated(all)) {}

    void set_material(std::uint16_t phase, ContactMaterial m) { materials_.set(phase, phase, validated(m)); }
    const ContactMaterial& material(std::uint16_t phase) const { return materials_.at(phase); }
    const PhasePairTable<ContactMaterial>& materials() const { return materials_; }

    // Takes effect for pairs made from now on; Model::refresh_params<LinearContact>() remakes
    // the existing ones.
    void set_contact_mode(std::uint16_t a, std::uint16_t b, ContactMode mode) {
        const auto [lo, hi] = std::minmax(a, b);
        std::erase_if(modes_, [&](const auto& e) { return e.a == lo && e.b == hi; });
        if (mode != ContactMode::always) modes_.push_back({lo, hi, mode});
    }
    ContactMode contact_mode(std::uint16_t a, std::uint16_t b) const {
        const auto [lo, hi] = std::minmax(a, b);
        for (const auto& e : modes_)
            if (e.a == lo && e.b == hi) return e.mode;
        return ContactMode::always;
    }
    // For the Model: whether a pair of these phases leaves its contact to an intact bond.
    bool leaves_bonded(std::uint16_t a, std::uint16_t b) const { return contact_mode(a, b) == ContactMode::unbonded; }
    bool leaves_any_bonded() const {
        return std::any_of(modes_.begin(), modes_.end(), [](const auto& e) { return e.mode == ContactMode::unbonded; });
    }

    Params make_params(const PairContext& c) const {
        if (contact_mode(c.phase_i, c.phase_j) == ContactMode::never) return {};
        const auto& a = material(c.phase_i);
        const auto& b = material(c.phase_j);
        return {series_stiffness(a.kn, b.kn), series_stiffness(a.ks, b.ks), std::min(a.friction, b.friction)};
    }

    template <int D>
    [[gnu::always_inline]] PairResult<D> compute(const PairGeometry<D>& g, const Params& p, State& s) const {
        static_assert(D == 2, "LinearContact: 3D needs a rotated shear vector; only 2D is implemented");
        PairResult<D> r;
        if (g.gap >= 0.0) {
            s = State{};
            return r;
        }
        const Vec<2> t = tangent_of(g.normal);
        const double fn = -p.kn * g.gap;  // compression positive
        double fs = s.shear_force - p.ks * g.relative_velocity.dot(t) * g.dt;
        const double limit = p.friction * fn;
        s.sliding = std::abs(fs) > limit;
        if (s.sliding) fs = std::copysign(limit, fs);
        s.normal_force = fn;
        s.shear_force = fs;
        r.force_on_j = fn * g.normal + fs * t;
        return r;
    }

    // Zero springs (Params{}, or materials with kn = ks = 0): the normal force is +0 and the
    // shear force is clipped to friction x 0 (friction is finite), so nothing acts whatever the
    // State; from State{} compute() returns State{} (law/concepts.hpp: the engine skips it).
    static bool is_inert(const Params& p) { return p.kn == 0.0 && p.ks == 0.0; }

    PairStiffness stiffness(const Params& p, const State&) const { return {p.kn, p.ks, 0.0}; }

    // Energy in the springs now; zero for a separated pair (its state is reset).
    double strain_energy(const Params& p, const State& s) const {
        const double en = p.kn > 0.0 ? 0.5 * s.normal_force * s.normal_force / p.kn : 0.0;
        const double es = p.ks > 0.0 ? 0.5 * s.shear_force * s.shear_force / p.ks : 0.0;
        return en + es;
    }

private:
    PhasePairTable<ContactMaterial> materials_{"LinearContact", "contact material"};
    struct ModeEntry {
        std::uint16_t a, b;  // a <= b
        ContactMode mode;
    };
    std::vector<ModeEntry> modes_;  // phase pairs not `always`

    static ContactMaterial validated(ContactMaterial m) {
        require_non_negative("contact kn", m.kn);
        require_non_negative("contact ks", m.ks);
        require_non_negative("contact friction", m.friction);
        return m;
    }
};

static_assert(PairLaw<LinearContact, 2>);

}  // namespace crackle::law
