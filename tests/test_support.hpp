#pragma once
// Small helpers shared by the core tests: relative differences, the compositions the tests
// use, and building a bonded patch of a hexagonal lattice.
#include "crackle/crackle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace crackle::test {

// |a - b| / |b|, or |a - b| where b is exactly zero.
inline double rel_diff(double a, double b) {
    const double d = std::abs(a - b);
    return b != 0.0 ? d / std::abs(b) : d;
}

// Bonds only: no neighbour search, undamped unless a damping policy is named.
template <class Damping = damping::None>
using BondModel = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>, integrate::Leapfrog<Damping>>;

// An nx x ny hex lattice of touching discs, every neighbour pair bonded (bond strengths as
// given; the BondMaterial defaults are unbreakable), locally damped.
inline BondModel<damping::Local> bonded_hex_lattice(int nx, int ny, double r, double rho, law::BondMaterial b) {
    const auto lat = specimen::make_hex_lattice({nx, ny, r, rho, 0});
    BondModel<damping::Local> m{law::ParallelBond(b)};
    for (const auto& x : lat.positions) m.add_particle({x, r, rho});
    for (const auto& [i, j] : lat.neighbours) m.bond<law::ParallelBond>(i, j);
    return m;
}

// A 16 x 24 bonded hex lattice that breaks (bonds 30 MPa in tension, 60 in shear), damped:
// the specimen of the biaxial and envelope tests.
inline BondModel<damping::Local> breakable_hex_lattice() {
    law::BondMaterial b;
    b.normal_stiffness = 4e9;
    b.stiffness_ratio = 5.0;
    b.tensile_strength = 30e6;
    b.shear_strength = 60e6;
    return bonded_hex_lattice(16, 24, 0.25e-6, 2500.0, b);
}

// Contact only.
template <class Damping = damping::None>
using ContactModel =
    Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact>, integrate::Leapfrog<Damping>>;

// The paper's matrix composition: contact and parallel bond in parallel.
template <class Damping = damping::None>
using BondedContactModel = Model<Dim<2>, storage::SoA, neighbour::CellList,
                                 Laws<law::LinearContact, law::ParallelBond>, integrate::Leapfrog<Damping>>;

// Hexagonal distance of lattice node at `x` from the node at `c`, for spacing 2r
// (axial coordinates: a along x, b along the 60 degree row direction).
inline int hex_distance(const Vec<2>& x, const Vec<2>& c, double r) {
    const double b = (x.y() - c.y()) / (std::sqrt(3.0) * r);
    const double a = (x.x() - c.x()) / (2.0 * r) - 0.5 * b;
    const int ia = static_cast<int>(std::lround(a)), ib = static_cast<int>(std::lround(b));
    return std::max({std::abs(ia), std::abs(ib), std::abs(ia + ib)});
}

// A hexagon-shaped patch (every node within hexagonal distance `rings` of the centre) cut
// from a make_hex_lattice lattice, with its touching pairs. The patch has the lattice's
// six-fold symmetry, so each of the three bond directions has the same number of bonds.
struct HexPatch {
    std::vector<Vec<2>> positions;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bonds;
    std::vector<int> ring;  // hexagonal distance of each node from the centre
    Vec<2> centre = Vec<2>::Zero();
    double radius = 0.0;
};

inline HexPatch make_hex_patch(int rings, double radius) {
    const int n = 2 * rings + 3;  // one spare column and row on each side
    const auto lat = specimen::make_hex_lattice({n, n, radius, 2500.0, 0});
    const int mid = n / 2;
    HexPatch p;
    p.radius = radius;
    p.centre = lat.positions[lat.index(mid, mid)];
    std::vector<std::int64_t> keep(lat.positions.size(), -1);
    for (std::size_t k = 0; k < lat.positions.size(); ++k) {
        const int d = hex_distance(lat.positions[k], p.centre, radius);
        if (d <= rings) {
            keep[k] = static_cast<std::int64_t>(p.positions.size());
            p.positions.push_back(lat.positions[k]);
            p.ring.push_back(d);
        }
    }
    for (const auto& [a, b] : lat.neighbours)
        if (keep[a] >= 0 && keep[b] >= 0)
            p.bonds.emplace_back(static_cast<std::uint32_t>(keep[a]), static_cast<std::uint32_t>(keep[b]));
    return p;
}

}  // namespace crackle::test
