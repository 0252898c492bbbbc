#pragma once
// The interface's strength per length of fibre perimeter, whatever the particles' size or the
// bonding gap. By default each interface pair gets the strength c x A with A = 2 R_min t, the
// parallel bond's rule (SofteningInterface::params_for): the interface's strength per length
// then grows with the number of pairs along the fibre, and bonding more near-contacts (a wider
// bond gap) makes it stronger. Here each matrix-fibre pair instead gets c times its share of
// its fibre's perimeter, so a fibre's interface holds c x 2 pi R_f t in all.
//
// The share: the pairs of one fibre sorted by the angle, about the fibre's centre, of the
// midpoint of their two centres; each owns half the arc to each neighbour. A fibre cut by the
// RVE's edge has a stretch of perimeter with no pairs beside it: each half arc is capped at
// `half_arc_cap` x the fibre's median half arc so the pairs next to that stretch do not collect
// it (the report says how much perimeter the caps left unowned). Pairs between two fibres keep
// the default rule. Stiffness is left as it is: only the strengths (and the plastic limit
// derived from them) change.
#include "crackle/core/error.hpp"
#include "crackle/law/softening_interface.hpp"
#include "crackle/specimen/fibre_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace crackle::specimen {

struct PerimeterShareReport {
    std::size_t pairs = 0;             // matrix-fibre pairs given a share
    std::size_t fibres = 0;            // fibres with at least one such pair
    double perimeter = 0.0;            // m, sum of 2 pi R_f over those fibres
    double owned = 0.0;                // m, sum of the shares
    double mean_share_over_width = 0.0;  // mean share / (2 R_min): the old area's share of the new
};

// Rewrites the Params of every matrix-fibre SofteningInterface pair of `model`: strengths
// sigma_c x share and tau_c x share from the pair's material, plastic limit by the material's rule.
template <class M>
PerimeterShareReport apportion_interface_perimeter(M& model, const FibreLayout& layout, const std::vector<int>& fibre_of,
                                                   double half_arc_cap = 2.0) {
    require_positive("interface perimeter half_arc_cap", half_arc_cap);
    auto& set = model.template pair_set<law::SofteningInterface>();
    const auto& p = model.particles();
    if (fibre_of.size() != p.size())
        throw InvalidArgument("apportion_interface_perimeter: fibre_of has " + std::to_string(fibre_of.size()) +
                              " entries for " + std::to_string(p.size()) + " particles");
    struct Entry {
        double angle;
        std::size_t pair;
    };
    std::vector<std::vector<Entry>> by_fibre(layout.fibres.size());
    for (std::size_t k = 0; k < set.size(); ++k) {
        if (set.removed[k]) continue;
        const int fi = fibre_of[set.first[k]], fj = fibre_of[set.second[k]];
        if ((fi >= 0) == (fj >= 0)) continue;  // matrix-fibre only
        const int f = std::max(fi, fj);
        const Vec<2> mid = 0.5 * (p.position[set.first[k]] + p.position[set.second[k]]) - layout.fibres[f].centre;
        by_fibre[f].push_back({std::atan2(mid.y(), mid.x()), k});
    }
    PerimeterShareReport rep;
    double width_ratio_sum = 0.0;
    for (std::size_t f = 0; f < by_fibre.size(); ++f) {
        auto& e = by_fibre[f];
        if (e.empty()) continue;
        const double rf = layout.fibres[f].radius;
        ++rep.fibres;
        rep.perimeter += 2.0 * std::numbers::pi * rf;
        std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.angle < b.angle; });
        const std::size_t n = e.size();
        std::vector<double> gap(n);  // gap[i]: angle from e[i] to the next one, around the circle
        for (std::size_t i = 0; i < n; ++i)
            gap[i] = n == 1 ? 2.0 * std::numbers::pi
                            : (i + 1 < n ? e[i + 1].angle - e[i].angle : e[0].angle + 2.0 * std::numbers::pi - e[i].angle);
        std::vector<double> sorted = gap;
        std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
        const double cap = half_arc_cap * 0.5 * sorted[n / 2];
        for (std::size_t i = 0; i < n; ++i) {
            const double before = std::min(0.5 * gap[(i + n - 1) % n], cap), after = std::min(0.5 * gap[i], cap);
            const double share = rf * (before + after);  // m of perimeter, times t = 1 m
            auto& q = set.params[e[i].pair];
            const auto& mat = set.law.material(p.phase[set.first[e[i].pair]], p.phase[set.second[e[i].pair]]);
            width_ratio_sum += share / q.area;
            q.area = share;
            q.tensile_force = mat.peak_tensile_force > 0.0 ? mat.peak_tensile_force : mat.tensile_strength * share;
            q.shear_force = mat.peak_shear_force > 0.0 ? mat.peak_shear_force : mat.shear_strength * share;
            q.plastic_limit = law::SofteningInterface::plastic_limit_for(mat, q);
            rep.owned += share;
            ++rep.pairs;
        }
    }
    rep.mean_share_over_width = rep.pairs ? width_ratio_sum / static_cast<double>(rep.pairs) : 0.0;
    return rep;
}

}  // namespace crackle::specimen
