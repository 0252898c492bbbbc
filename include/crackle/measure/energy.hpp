#pragma once
// Energies and the unbalanced-force ratio of a model: the quantities that tell whether a
// run is in equilibrium (quasi-static) and whether an undamped run conserves energy.
#include "crackle/core/vector.hpp"

#include <cmath>

namespace crackle::measure {

template <class M>
double kinetic_energy(const M& model) {
    const auto& p = model.particles();
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        e += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
        if constexpr (M::has_rotation) {
            const double w = spin_norm(p.spin[i]);
            e += 0.5 * p.inertia[i] * w * w;
        }
    }
    return e;
}

// Elastic energy stored in all pairs (every law's strain_energy) and in wall contacts.
template <class M>
double strain_energy(const M& model) {
    double e = 0.0;
    model.for_each_pair_set([&](const auto& set) {
        for (std::size_t k = 0; k < set.size(); ++k)
            if (!set.removed[k]) e += set.law.strain_energy(set.params[k], set.state[k]);
    });
    const auto& p = model.particles();
    for (const auto& w : model.walls())
        for (const auto i : w.candidates) {
            const double ov = p.radius[i] - w.signed_distance(p.position[i]);
            if (ov > 0.0) e += 0.5 * w.stiffness * ov * ov;
        }
    return e;
}

// Mean unbalanced force on the free particles over the mean pair force magnitude
// (PFC's ratio). Small (1e-3 or less) means the assembly is in equilibrium.
template <class M>
double unbalanced_force_ratio(M& model) {
    model.compute_forces();
    const auto& p = model.particles();
    double unbalanced = 0.0;
    std::size_t free = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.fixity[i]) continue;
        unbalanced += (p.force[i] + p.external_force[i]).norm();
        ++free;
    }
    double pair_sum = 0.0;
    std::size_t pairs = 0;
    model.for_each_pair_set([&](const auto& set) {
        using Law = std::remove_cvref_t<decltype(set.law)>;
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (set.removed[k]) continue;
            const double f = model.template pair_force<Law>(k).force_on_j.norm();
            if (f > 0.0) {
                pair_sum += f;
                ++pairs;
            }
        }
    });
    if (free == 0) return 0.0;
    if (pairs == 0) return unbalanced > 0.0 ? INFINITY : 0.0;
    return (unbalanced / static_cast<double>(free)) / (pair_sum / static_cast<double>(pairs));
}

}  // namespace crackle::measure
