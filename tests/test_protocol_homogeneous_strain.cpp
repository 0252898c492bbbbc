// Tangent elastic constants from homogeneous strain probes (protocol/homogeneous_strain.hpp):
// a bonded hex lattice gives the closed-form C11, C12 and C66; a calibrated bonded packing is
// isotropic at small strain (C66 = (C11 - C12)/2) yet stiffer in compression than in tension
// at 1e-3, which is why the platen test's E and the direct-shear G disagree; bad input is named.
#include "test_support.hpp"

#include "crackle/protocol/calibration.hpp"
#include "crackle/protocol/homogeneous_strain.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace crackle;
using crackle::test::rel_diff;

namespace {
using LatticeModel = test::BondModel<damping::Local>;
constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4.0e9, ks = 0.8e9;

LatticeModel lattice(int nx, int ny) {
    const auto lat = specimen::make_hex_lattice({nx, ny, radius, rho, 0});
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    LatticeModel m{law::ParallelBond(b)};
    for (const auto& x : lat.positions) m.add_particle({x, radius, rho});
    for (const auto& [i, j] : lat.neighbours) m.bond<law::ParallelBond>(i, j);
    m.use_critical_fraction(0.5);
    return m;
}
}  // namespace

// lambda = sqrt(3)/4 (kn - ks), mu = sqrt(3)/4 (kn + ks): C11 = lambda + 2 mu, C12 = lambda,
// C66 = mu (hex_lattice.hpp). The affine field is the lattice's equilibrium, so relaxation
// moves nothing. The box stress of a lattice counts whole rows of horizontal bonds, so C11
// carries the row-count error of the box (28 rows: 16 inside against a height of 16.2
// spacings, -1.2 %; with 22 rows it was -4 %); C22, C12 and C66 cut many inclined lines.
TEST_CASE("homogeneous strain: a hex lattice gives the closed-form stiffness tensor") {
    const auto m = lattice(24, 28);
    const auto c = protocol::tangent_stiffness(m, {.strain = 1e-5});
    const double s3 = std::sqrt(3.0), lambda = s3 / 4 * (kn - ks), mu = s3 / 4 * (kn + ks);
    MESSAGE("C11 " << c.C11 << " C22 " << c.C22 << " C12 " << c.C12 << " C66 " << c.C66 << " (closed form "
                   << lambda + 2 * mu << ", " << lambda << ", " << mu << ")");
    CHECK(rel_diff(c.C11, lambda + 2 * mu) < 0.02);
    CHECK(rel_diff(c.C22, lambda + 2 * mu) < 0.01);
    CHECK(rel_diff(c.C12, lambda) < 0.01);
    CHECK(rel_diff(c.C66, mu) < 0.01);
    CHECK(std::abs(c.isotropy_error()) < 0.02);
    const auto e = specimen::hex_lattice_elasticity(kn, ks);
    CHECK(rel_diff(c.youngs_y, e.youngs_modulus) < 0.02);
    CHECK(rel_diff(c.poisson_xy, e.poisson_ratio) < 0.01);
    // A bond lattice is linear: tension and compression secants agree.
    CHECK(rel_diff(c.secant_C22_tension, c.secant_C22_compression) < 1e-3);
    // The interior follows the applied strain.
    CHECK(std::abs(c.probes[4].strain(0, 1) - 0.5e-5) < 0.02 * 0.5e-5);
    // The seven probes side by side: the same constants to the bit.
    const auto side = protocol::tangent_stiffness(m, {.strain = 1e-5}, 3);
    CHECK(side.C11 == c.C11);
    CHECK(side.C22 == c.C22);
    CHECK(side.C12 == c.C12);
    CHECK(side.C66 == c.C66);
    REQUIRE(side.probes.size() == c.probes.size());
    for (std::size_t k = 0; k < c.probes.size(); ++k) CHECK(side.probes[k].relax_steps == c.probes[k].relax_steps);
}

// The G_m gap (probe C66 against direct shear, docs/modelling_choices.md), in small: a bonded packing with the calibrated micro-parameters
// (alpha 2.56, E_c 2.284 GPa, locked-in contact forces). Measured on this 12 um packing:
// C22 in tension 3.08, in compression 3.26 GPa at 1e-3, equal at 1e-5. Contacts with small
// overlaps open in tension and close in compression, so a platen test at 1e-3 (E high) and a
// direct shear at 1e-3 (G low) no longer satisfy G = E/(2(1+nu)); the tangent at 1e-5 does
// (measured on 30 and 63 um packings, within 1 %; this 12 um one is too small for that:
// C66 is 10 % above (C11 - C12)/2 here, so isotropy is not asserted).
TEST_CASE("homogeneous strain: a calibrated bonded packing is linear at 1e-5, bimodular at 1e-3") {
    specimen::PackingSpec spec;
    spec.width = 12e-6;
    spec.contact_modulus = 3.12e9;
    spec.density = 1200.0;
    auto bonding = protocol::calibration_bonding(1);
    bonding.installed.target = 0.0;  // the packing's own locked-in forces, as measured
    const auto sample = protocol::make_calibration_sample(specimen::pack_radius_expansion(spec), bonding);
    auto m = protocol::make_calibration_specimen(sample, specimen::BondedMaterial::tied(2.284e9, 2.56, INFINITY, 0.5, 1200.0));
    m.set_time_step(2.0 * m.critical_time_step().dt, {.safety = 1.0, .density_scaling = true});
    const auto small = protocol::tangent_stiffness(m, {.strain = 1e-5});
    const auto large = protocol::tangent_stiffness(m, {.strain = 1e-3});
    MESSAGE("1e-5: C11 " << small.C11 << " C22 " << small.C22 << " C12 " << small.C12 << " C66 " << small.C66
                         << " isotropy error " << small.isotropy_error() << "; 1e-3: C22 tension "
                         << large.secant_C22_tension << " compression " << large.secant_C22_compression << " C66 "
                         << large.C66);
    CHECK(rel_diff(small.secant_C22_tension, small.secant_C22_compression) < 0.01);
    CHECK(large.secant_C22_compression > 1.04 * large.secant_C22_tension);
    CHECK(large.C66 < small.C66);
    // Without the zero-strain probe (the calibration's setting): the locked-in stress it takes off
    // cancels in the central differences, so the constants agree to rounding; six probes, each
    // with its raw stress, and no secants.
    const auto bare = protocol::tangent_stiffness(m, {.strain = 1e-5, .reference_probe = false});
    REQUIRE(bare.probes.size() == small.probes.size());
    for (std::size_t k = 0; k < small.probes.size(); ++k) CHECK(bare.probes[k].relax_steps == small.probes[k].relax_steps);
    CHECK(rel_diff(bare.C11, small.C11) < 1e-9);
    CHECK(rel_diff(bare.C22, small.C22) < 1e-9);
    CHECK(rel_diff(bare.C12, small.C12) < 1e-9);
    CHECK(rel_diff(bare.C66, small.C66) < 1e-9);
    CHECK(std::isnan(bare.secant_C22_tension));
    CHECK(std::isnan(bare.secant_C66_negative));
    CHECK(bare.probes[0].stress(0, 0) != small.probes[0].stress(0, 0));  // raw, the locked-in part kept
}

TEST_CASE("homogeneous strain: bad options are named") {
    const auto m = lattice(6, 6);
    CHECK_THROWS_WITH_AS(protocol::tangent_stiffness(m, {.strain = NAN}),
                         doctest::Contains("homogeneous strain amplitude"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::tangent_stiffness(m, {.strain = 0.5}), doctest::Contains("0.5"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::tangent_stiffness(m, {.ramp_steps = 0}), doctest::Contains("ramp_steps"),
                         InvalidArgument);
    const LatticeModel no_dt;  // nothing set: no time step
    CHECK_THROWS_AS(protocol::tangent_stiffness(no_dt), InvalidArgument);
}
