#pragma once
// The small RVE the transverse tests load: 15 um at V_f 0.4 (two or three fibres, ~850
// particles) so that a run to failure takes seconds; packing porosity 0.17 (at 0.16 the
// locked-in packing stress breaks interfaces when the walls go, docs/rve_experiments.md); the
// shipped calibration (data/parameters) with sigma_0 = 1 MPa installed before bonding, as the
// examples build it.
#include "crackle/specimen/rve.hpp"

#include <cstdint>

namespace crackle::test {

inline specimen::RveSpec small_loaded_rve_spec(std::uint64_t seed = 1) {
    specimen::RveSpec s;
    s.box = 15e-6;
    s.volume_fraction = 0.4;
    s.seed = seed;
    s.packing.porosity = 0.17;
    specimen::with_materials(s, specimen::shipped_rve_materials());
    s.bonding.installed.target = 1e6;
    return s;
}

}  // namespace crackle::test
