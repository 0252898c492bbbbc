#pragma once
// What Model does between steps: rebuilding the contact list (carrying each surviving
// contact's history over) and computing and applying the time step.
// Included by model.hpp; not a header to include on its own.
#include "crackle/model.hpp"

namespace crackle {

#define CRACKLE_MODEL_TEMPLATE template <int D, class StorageP, class NeighbourP, class... L, class IntegratorP>
#define CRACKLE_MODEL Model<Dim<D>, StorageP, NeighbourP, Laws<L...>, IntegratorP>

namespace detail {
template <class First, class... Rest>
struct first_contact_law {
    using type = std::conditional_t<First::source == PairSource::contacts, First,
                                    typename first_contact_law<Rest...>::type>;
};
template <class Last>
struct first_contact_law<Last> {
    using type = Last;
};
}  // namespace detail

CRACKLE_MODEL_TEMPLATE
void CRACKLE_MODEL::rebuild_contacts() {
    using Contact = typename detail::first_contact_law<L...>::type;
    auto& set = pair_set<Contact>();
    neighbour_.build(particles_.position, particles_.radius, candidates_);
    // Old and new lists are both sorted by (i, j): walk them together and keep the
    // state (shear history) of every pair that is still a candidate.
    PairSet<Contact, D> next;
    next.law = set.law;
    std::size_t k = 0;
    for (const auto& [i, j] : candidates_) {
        while (k < set.size() && std::pair{set.first[k], set.second[k]} < std::pair{i, j}) ++k;
        const bool kept = k < set.size() && set.first[k] == i && set.second[k] == j;
        const double d = (particles_.position[j] - particles_.position[i]).norm();
        const PairContext ctx{particles_.radius[i], particles_.radius[j], d, particles_.phase[i], particles_.phase[j]};
        if (kept) next.add(i, j, set.params[k], set.state[k]);
        else next.add(i, j, set.law.make_params(ctx));
    }
    set = std::move(next);
}

CRACKLE_MODEL_TEMPLATE
std::vector<double> CRACKLE_MODEL::nominal_masses_or_current() const {
    return nominal_mass_.empty() ? particles_.mass : nominal_mass_;
}

CRACKLE_MODEL_TEMPLATE
std::vector<double> CRACKLE_MODEL::particle_critical_steps(const std::vector<double>& masses) const {
    const std::size_t n = size();
    std::vector<double> kt(n, 0.0), kr(n, 0.0);
    for_each_pair_set([&](const auto& set) {
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (set.removed[k]) continue;
            const auto s = set.law.stiffness(set.params[k], set.state[k]);
            const auto i = set.first[k], j = set.second[k];
            kt[i] += s.normal + s.shear;
            kt[j] += s.normal + s.shear;
            const double ri = particles_.radius[i], rj = particles_.radius[j];
            kr[i] += s.shear * ri * ri + s.bending;
            kr[j] += s.shear * rj * rj + s.bending;
        }
    });
    for (const auto& w : walls_)
        for (const auto i : w.candidates) kt[i] += w.stiffness;
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<double> t(n, inf);
    for (std::size_t i = 0; i < n; ++i) {
        if (kt[i] > 0.0) t[i] = std::sqrt(masses[i] / kt[i]);
        if constexpr (has_rotation) {
            const double I = Ball<D>::inertia_factor() * masses[i] * particles_.radius[i] * particles_.radius[i];
            if (kr[i] > 0.0) t[i] = std::min(t[i], std::sqrt(I / kr[i]));
        }
    }
    return t;
}

CRACKLE_MODEL_TEMPLATE
CriticalStep CRACKLE_MODEL::critical_step_from(const std::vector<double>& masses) const {
    const auto t = particle_critical_steps(masses);
    CriticalStep c{std::numeric_limits<double>::infinity(), -1};
    for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] < c.dt) c = {t[i], static_cast<std::int64_t>(i)};
    return c;
}

CRACKLE_MODEL_TEMPLATE
TimeStepReport CRACKLE_MODEL::apply_time_step() {
    auto& p = particles_;
    // Always start from the unscaled masses, so scaling never compounds.
    if (!nominal_mass_.empty()) {
        for (std::size_t i = 0; i < size(); ++i) p.scale_inertia(i, nominal_mass_[i] / p.mass[i]);
        nominal_mass_.clear();
    }
    const auto steps = particle_critical_steps(p.mass);
    CriticalStep crit{std::numeric_limits<double>::infinity(), -1};
    for (std::size_t i = 0; i < steps.size(); ++i)
        if (steps[i] < crit.dt) crit = {steps[i], static_cast<std::int64_t>(i)};
    TimeStepReport r;
    r.critical = crit.dt;
    r.limiting_particle = crit.limiting_particle;
    r.safety = step_options_.safety;
    if (fraction_of_critical_ > 0.0) {
        // Nothing connected (every bond broken, say): keep the last step rather than stop a
        // run that is merely falling apart; only refuse when there never was one.
        if (!std::isfinite(crit.dt) && !(dt_ > 0.0))
            throw InvalidArgument("use_critical_fraction: nothing in the scene is connected, so there is no critical step");
        if (std::isfinite(crit.dt)) dt_ = fraction_of_critical_ * crit.dt;
    } else if (dt_ > step_options_.safety * crit.dt) {
        if (!step_options_.density_scaling)
            throw InvalidArgument(fmt::format(
                "time step dt = {:.4g} s exceeds {} x the critical step {:.4g} s (limited by particle {}); "
                "use a smaller dt or enable density scaling for a quasi-static run",
                dt_, step_options_.safety, crit.dt, crit.limiting_particle));
        // Density scaling: raise each limiting particle's mass until its own step fits
        // (its step grows with the square root of its mass).
        nominal_mass_ = p.mass;
        const double target = dt_ / step_options_.safety;
        double sum = 0.0;
        for (std::size_t i = 0; i < size(); ++i) {
            const double f = steps[i] < target ? (target / steps[i]) * (target / steps[i]) : 1.0;
            if (f > 1.0) {
                p.scale_inertia(i, f);
                ++r.scaled_particles;
                r.max_mass_factor = std::max(r.max_mass_factor, f);
            }
            sum += f;
        }
        r.density_scaled = true;
        r.mean_mass_factor = size() ? sum / static_cast<double>(size()) : 1.0;
    }
    r.dt = dt_;
    report_ = r;
    return r;
}

#undef CRACKLE_MODEL_TEMPLATE
#undef CRACKLE_MODEL

}  // namespace crackle
