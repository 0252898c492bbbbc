#pragma once
// Average (Love-Weber) stress of an assembly: sigma = (1/V) sum over particles p and their
// contacts c of f_c (x) (x_c - x_p). For a pair this is -F_j (x) (x_j - x_i), for a wall
// contact the wall force times the offset of the contact point. Tension positive.
#include "crackle/core/vector.hpp"

#include <Eigen/Core>
#include <type_traits>

namespace crackle::measure {

template <class M>
Eigen::Matrix<double, M::dim, M::dim> average_stress(const M& model, double volume) {
    constexpr int D = M::dim;
    using Mat = Eigen::Matrix<double, D, D>;
    Mat s = Mat::Zero();
    const auto& p = model.particles();
    model.for_each_pair_set([&](const auto& set) {
        using Law = std::remove_cvref_t<decltype(set.law)>;
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (set.removed[k]) continue;
            const Vec<D> f = model.template pair_force<Law>(k).force_on_j;
            const Vec<D> l = p.position[set.second[k]] - p.position[set.first[k]];
            s -= f * l.transpose();
        }
    });
    for (const auto& w : model.walls())
        for (const auto i : w.candidates) {
            const double d = w.signed_distance(p.position[i]);
            const double ov = p.radius[i] - d;
            if (ov <= 0.0) continue;
            const Vec<D> f = (w.stiffness * ov) * w.normal;
            const Vec<D> arm = -(d + 0.5 * ov) * w.normal;  // centre -> middle of the overlap
            s += f * arm.transpose();
        }
    const Mat sym = 0.5 * (s + s.transpose());
    return sym / volume;
}

}  // namespace crackle::measure
