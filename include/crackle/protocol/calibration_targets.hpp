#pragma once
// What a calibration aims at (protocol/calibration.hpp): the paper's plane-strain targets and,
// beside them, the paper's own DEM values (Table 3) for the comparison.
#include "crackle/materials/paper.hpp"

#include <cmath>

namespace crackle::protocol {

// Macro targets. Eqs 22-23 as the paper applies them to Table 1 (see reference README §2:
// they are the inverse of the plane-strain map; consistent 2D constants would be
// E' = E/(1-ν²), ν' = ν/(1-ν), i.e. 3.82 GPa and 0.54 for the epoxy, beyond any disc packing).
struct Targets {
    double youngs_modulus = NAN;  // Pa
    double poisson_ratio = NAN;
    double shear_modulus = NAN;   // Pa, compared only
    double strength = NAN;        // Pa, uniaxial compressive strength; NaN: not calibrated
    double paper_E = NAN, paper_nu = NAN, paper_G = NAN;  // the paper's DEM values (Table 3)
    bool paper_targets = true;  // false once E or nu is overridden: the paper's errors then do not apply
};
inline Targets matrix_targets() {
    namespace m = materials;
    return {m::matrix_targets.youngs_modulus, m::matrix_targets.poisson_ratio, m::matrix_table1.shear_modulus,
            m::matrix_table1.compressive_strength, m::matrix_table3.youngs_modulus, m::matrix_table3.poisson_ratio,
            m::matrix_table3.shear_modulus};
}
inline Targets fibre_targets() {
    namespace m = materials;
    return {m::fibre_targets.youngs_modulus, m::fibre_targets.poisson_ratio, NAN, NAN, m::fibre_table3.youngs_modulus,
            m::fibre_table3.poisson_ratio, NAN};
}

}  // namespace crackle::protocol
