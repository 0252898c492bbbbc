#pragma once
// The dominant crack band of a test from its event log: the positions of the cracks (matrix
// cracks, debonds, fibre breaks; not interface yields) up to a step, fitted by
// measure::crack_angle. Shared by the transverse tests and the biaxial cases.
#include "crackle/damage.hpp"
#include "crackle/measure/crack_angle.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace crackle::experiment {

struct CrackBand {
    measure::CrackAngleResult band;  // angle_deg from +x
    double inclination_deg = std::numeric_limits<double>::quiet_NaN();  // folded into [0, 90] for compression
    std::size_t events = 0;          // crack events fitted; fewer than 3: no band
};

template <class M>
std::vector<Vec<2>> crack_positions(std::span<const PairEvent<2>> events, std::int64_t up_to = all_steps) {
    std::vector<Vec<2>> pts;
    for (const auto& e : events) {
        if (e.step > up_to) continue;
        const int kind = mark_kind(classify<M>(e));
        if (kind == io::DamageMark::matrix_crack || kind == io::DamageMark::debonding || kind == io::DamageMark::fibre_break)
            pts.push_back(e.position);
    }
    return pts;
}

// `fold`: the inclination is the band's angle to the plane normal to a loading axis along y
// (compression: min(angle, 180 - angle)); otherwise the angle itself.
template <class M>
CrackBand crack_band(std::span<const PairEvent<2>> events, std::int64_t up_to, const measure::CrackAngleOptions& o,
                     bool fold) {
    const auto pts = crack_positions<M>(events, up_to);
    CrackBand b;
    b.events = pts.size();
    if (pts.size() < 3) return b;
    b.band = measure::crack_angle(pts, {}, o);
    b.inclination_deg = fold ? std::min(b.band.angle_deg, 180.0 - b.band.angle_deg) : b.band.angle_deg;
    return b;
}

}  // namespace crackle::experiment
