// Direct shear by prescribed boundary velocities (protocol/direct_shear.hpp): a bonded
// hexagonal lattice gives the closed-form shear modulus; a run loaded far too fast is flagged;
// options are checked; the boundary layer is the outer ring and it moves affinely.
#include "test_support.hpp"

#include "crackle/io/json.hpp"
#include "crackle/protocol/direct_shear.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

using LatticeModel = test::BondModel<damping::Local>;
constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4.0e9, ks = 0.8e9;

void build(LatticeModel& m, int nx, int ny) {
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    m = test::bonded_hex_lattice(nx, ny, radius, rho, b);
}

protocol::DirectShearOptions quiet() {
    protocol::DirectShearOptions o;
    o.progress = false;
    o.warn = false;
    return o;
}

std::filesystem::path test_out(const std::string& name) { return test::test_dir(name); }

}  // namespace

// 24 x 28 lattice; the outer layer (two rows or columns each side) is driven. The closed form
// assumes an affine field, which the driven boundary imposes; the interior stress weights each
// bond by the part of its branch vector inside the interior box, exact for a homogeneous
// field. Measured -0.11 %; tolerance 1 %. (Counting bonds 0/1 by midpoint instead was off by
// +6.8 % here: the box edges cut through rows of midpoints.)
TEST_CASE("shear: a hex lattice in direct shear gives the closed-form shear modulus") {
    LatticeModel m;
    build(m, 24, 28);
    auto o = quiet();
    o.boundary_velocity = 5e-3;
    o.target_strain = 1e-3;
    o.csv = test_out("protocol_shear") / "lattice.csv";
    protocol::DirectShear test(m, o);
    m.use_critical_fraction(0.5);
    const auto r = test.run();
    const double G = specimen::hex_lattice_elasticity(kn, ks).shear_modulus;
    MESSAGE("G = " << r.shear_modulus << " (closed form " << G << "), max KE/SE " << r.max_energy_ratio << ", "
                   << r.steps << " steps, " << r.boundary_particles << " boundary, " << r.interior_particles
                   << " interior");
    CHECK(rel_diff(r.shear_modulus, G) < 0.01);
    CHECK(r.quasi_static);
    CHECK(r.stop == protocol::StopReason::target_strain);
    CHECK(r.stress_fit.r2 > 0.999);
    // The interior follows the imposed shear closely (affine lattice), without dilatancy.
    CHECK(rel_diff(r.final_shear_strain, r.final_imposed_strain) < 0.05);
    CHECK(std::abs(r.records.back().strain_xx) < 0.05 * r.final_shear_strain);
    CHECK(r.peak_shear_stress > 0.0);
    CHECK(r.broken_pairs == 0);
    // Boundary: the outer ring only, fixed, moving with the simple-shear field.
    const auto& p = m.particles();
    CHECK(r.boundary_particles > 2 * 24 + 2 * 28);
    CHECK(r.boundary_particles < 4 * 24 + 4 * 28);
    for (const auto i : test.boundary()) CHECK(p.fixity[i] == fix_all);
    io::JsonSummary js;
    protocol::add_to_summary(js, r);
    CHECK(js.str().find("\"G_Pa\"") != std::string::npos);
    CHECK(std::filesystem::exists(o.csv));
}

TEST_CASE("shear: a lattice sheared far too fast is flagged") {
    LatticeModel m;
    build(m, 14, 14);
    auto o = quiet();
    o.shear_rate = 2e6;  // 1/s: the target strain is reached within about one shear-wave transit
    o.target_strain = 2e-3;
    o.record_every = 1;
    protocol::DirectShear test(m, o);
    m.use_critical_fraction(0.5);
    const auto r = test.run();
    MESSAGE("max KE/SE in the window " << r.max_energy_ratio);
    CHECK(r.window_records >= 2);
    CHECK_FALSE(r.quasi_static);
}

TEST_CASE("shear: options are checked") {
    LatticeModel m;
    build(m, 8, 8);
    auto with = [](auto change) {
        auto o = quiet();
        change(o);
        return o;
    };
    CHECK_THROWS_WITH_AS(protocol::DirectShear(m, with([](auto& o) { o.target_strain = 2.0; })),
                         doctest::Contains("target_strain"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::DirectShear(m, with([](auto& o) { o.shear_rate = -1.0; })),
                         doctest::Contains("shear_rate"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::DirectShear(m, with([](auto& o) { o.window_hi = 0.0; })),
                         doctest::Contains("elastic window"), InvalidArgument);
    protocol::DirectShear test(m, quiet());
    CHECK_THROWS_WITH_AS(test.run(), doctest::Contains("no time step"), InvalidArgument);
}
