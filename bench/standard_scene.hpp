#pragma once
// The standard benchmark scene, shared by throughput, micro_bench and stability:
// a hexagonal lattice of nx x ny touching discs (radius 0.25 um, unit thickness,
// 2500 kg/m^3), every nearest-neighbour pair joined by a parallel bond whose springs
// give the lattice E = 4 GPa with ks = kn/5 (closed form of specimen::hex_lattice_elasticity),
// strengths infinite (nothing breaks), bottom row held still, top row driven down at 5 mm/s.
#include "crackle/crackle.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace crackle::bench {

inline constexpr double radius = 0.25e-6;      // m
inline constexpr double density = 2500.0;      // kg/m^3
inline constexpr double target_modulus = 4e9;  // Pa (2D, unit thickness)
inline constexpr double stiffness_ratio = 5.0; // kn / ks
inline constexpr double platen_speed = 5e-3;   // m/s, top row downwards

// kn (N/m) of the bond spring that gives the lattice E = target_modulus with ks = kn/ratio.
// E is proportional to kn at a fixed ratio, so one evaluation of the closed form suffices.
inline double bond_kn_for_modulus(double modulus = target_modulus, double ratio = stiffness_ratio) {
    const double e_per_kn = specimen::hex_lattice_elasticity(1.0, 1.0 / ratio).youngs_modulus;
    return modulus / e_per_kn;
}

inline law::BondMaterial bond_material() {
    law::BondMaterial b;
    b.normal_stiffness = bond_kn_for_modulus();  // k̄n A, N/m
    b.stiffness_ratio = stiffness_ratio;
    // tensile_strength and shear_strength default to INFINITY: no bond ever breaks.
    return b;
}

// Contact springs for the full composition: each particle's kn, ks in series give the
// bond's springs, so touching pairs are as stiff in contact as in the bond.
inline law::ContactMaterial contact_material() {
    const double kn = bond_kn_for_modulus();
    return {2.0 * kn, 2.0 * kn / stiffness_ratio, 0.5};
}

using Full = Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact, law::ParallelBond>,
                   integrate::Leapfrog<damping::Local>>;
using Reduced = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>,
                      integrate::Leapfrog<damping::Local>>;
using ReducedUndamped = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond>,
                              integrate::Leapfrog<damping::None>>;

template <class M>
M make_model() {
    if constexpr (M::has_contacts) return M(law::LinearContact(contact_material()), law::ParallelBond(bond_material()));
    else return M(law::ParallelBond(bond_material()));
}

// Fill `m` with the scene; `platen` is the top row's downward speed.
template <class M>
void build_scene(M& m, int nx, int ny, double platen = platen_speed, double rho = density) {
    const auto lat = specimen::make_hex_lattice({nx, ny, radius, rho, 0});
    for (const auto& x : lat.positions) m.add_particle({x, radius, rho, 0});
    for (const auto& [i, j] : lat.neighbours) m.template bond<law::ParallelBond>(i, j);
    auto& p = m.particles();
    for (int col = 0; col < nx; ++col) {
        const auto b = lat.index(col, 0), t = lat.index(col, ny - 1);
        p.fixity[b] = fix_all;
        p.velocity[b] = Vec<2>::Zero();
        p.fixity[t] = fix_all;
        p.velocity[t] = Vec<2>{0.0, -platen};
    }
}

// Peak resident set size (VmHWM) in bytes, 0 where /proc is unavailable.
inline std::size_t peak_rss_bytes() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    std::size_t kb = 0;
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, "VmHWM:", 6) == 0) kb = std::strtoull(line + 6, nullptr, 10);
    std::fclose(f);
    return kb * 1024;
}

}  // namespace crackle::bench
