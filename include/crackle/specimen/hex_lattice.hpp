#pragma once
// A regular hexagonal (triangular) lattice of equal touching discs: the one packing whose
// elastic constants have a closed form, so it is the reference for every bond law test.
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/storage/soa_particles.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace crackle::specimen {

struct HexLatticeSpec {
    int nx = 10;             // discs per row
    int ny = 10;             // rows
    double radius = 1.0;     // m
    double density = 2500.0; // kg/m^3
    std::uint16_t phase = 0;
};

struct HexLattice {
    std::vector<Vec<2>> positions;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> neighbours;  // touching pairs, i < j
    int nx = 0, ny = 0;
    double radius = 0.0;
    // Row length 2 r nx. Note the load-carrying width of a row cut is (2 nx - 1) r (the
    // bonds crossing it) and the edge-to-edge extent (2 nx + 1) r: a finite lattice measured
    // over width() reads E low by about 1/(2 nx).
    double width() const { return 2.0 * radius * nx; }
    double row_spacing() const { return std::sqrt(3.0) * radius; }
    std::uint32_t index(int col, int row) const { return static_cast<std::uint32_t>(row * nx + col); }
};

inline HexLattice make_hex_lattice(const HexLatticeSpec& s) {
    if (s.nx < 2) throw_invalid("lattice nx", s.nx, "must be >= 2");
    if (s.ny < 2) throw_invalid("lattice ny", s.ny, "must be >= 2");
    require_positive("lattice radius", s.radius);
    HexLattice h;
    h.nx = s.nx;
    h.ny = s.ny;
    h.radius = s.radius;
    const double a = 2.0 * s.radius;
    for (int row = 0; row < s.ny; ++row)
        for (int col = 0; col < s.nx; ++col)
            h.positions.push_back({a * col + (row % 2 ? s.radius : 0.0), h.row_spacing() * row});
    for (int row = 0; row < s.ny; ++row) {
        for (int col = 0; col < s.nx; ++col) {
            const auto i = h.index(col, row);
            if (col + 1 < s.nx) h.neighbours.emplace_back(i, h.index(col + 1, row));
            if (row + 1 < s.ny) {
                // Odd rows sit half a disc to the right: their upper neighbours are col and col+1.
                const int left = row % 2 ? col : col - 1;
                for (int c : {left, left + 1})
                    if (c >= 0 && c < s.nx) h.neighbours.emplace_back(i, h.index(c, row + 1));
            }
        }
    }
    return h;
}

// Closed-form plane elastic constants of a triangular lattice with normal spring kn and
// shear spring ks (N/m, unit thickness) between nearest neighbours, rotations free.
// Affine deformation is exact (every node is a centre of symmetry) and the particles do
// not rotate under a symmetric strain, so bending stiffness does not enter:
//   lambda = sqrt(3)/4 (kn - ks),  mu = sqrt(3)/4 (kn + ks)
//   E = 2 sqrt(3) kn (kn + ks) / (3 kn + ks),  nu = (kn - ks) / (3 kn + ks)
struct LatticeElasticity {
    double youngs_modulus;  // Pa (2D, per unit thickness)
    double poisson_ratio;
    double shear_modulus;
    double bulk_modulus;  // 2D: lambda + mu
};

inline LatticeElasticity hex_lattice_elasticity(double kn, double ks) {
    require_positive("lattice kn", kn);
    require_non_negative("lattice ks", ks);
    const double s3 = std::sqrt(3.0);
    return {2.0 * s3 * kn * (kn + ks) / (3.0 * kn + ks), (kn - ks) / (3.0 * kn + ks), s3 / 4.0 * (kn + ks),
            s3 / 4.0 * 2.0 * kn};
}

}  // namespace crackle::specimen
