// Fibre RVE assembly (paper 4.1): phases exactly by geometry, the law of every pair by its
// phases, the paper's interface material, an RVE at rest and undamaged after assembly,
// reproducibility per seed, reuse of a packing, and bad input.
#include "test_messages.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace crackle;
using crackle::test::contains;
using crackle::test::message_of;
using namespace crackle::specimen;

namespace {

// A 15 um wall-bounded RVE at V_f 0.4 (two or three fibres): about 0.5 s to build.
RveSpec small(std::uint64_t seed = 1) {
    RveSpec s;
    s.box = 15e-6;
    s.volume_fraction = 0.4;
    s.seed = seed;
    return s;
}

const Rve& rve1() {
    static const Rve r = make_rve(small(1));
    return r;
}
}  // namespace

TEST_CASE("rve: a particle is fibre exactly when its centre lies in a fibre") {
    const Rve& r = rve1();
    const auto& p = r.packing;
    REQUIRE(r.layout.fibres.size() >= 2);
    CHECK_FALSE(r.layout.periodic);
    std::size_t fibre = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        // Written out here rather than through fibre_containing: distance to every centre.
        int inside = -1;
        for (std::size_t f = 0; f < r.layout.fibres.size(); ++f) {
            const auto& fb = r.layout.fibres[f];
            if ((p.position[i] - fb.centre).squaredNorm() <= fb.radius * fb.radius) inside = static_cast<int>(f);
        }
        CHECK(r.fibre_of[i] == inside);
        CHECK(p.phase[i] == (inside >= 0 ? fibre_phase : matrix_phase));
        CHECK(r.model.particles().phase[i] == p.phase[i]);
        fibre += inside >= 0;
    }
    CHECK(r.counts.fibre_particles == fibre);
    CHECK(r.counts.matrix_particles == p.size() - fibre);
    // Fibre particles cover about V_f of the particle area (edges are cut by centres).
    CHECK(std::abs(r.counts.particle_fibre_fraction - 0.4) < 0.03);
}

TEST_CASE("rve: each pair gets the law of its phases") {
    const Rve& r = rve1();
    const auto& pb = r.model.pair_set<law::ParallelBond>();
    const auto& in = r.model.pair_set<law::SofteningInterface>();
    std::size_t matrix = 0, fibre = 0;
    for (std::size_t k = 0; k < pb.size(); ++k) {
        const int fi = r.fibre_of[pb.first[k]], fj = r.fibre_of[pb.second[k]];
        CHECK(fi == fj);  // never across a fibre edge, never between two fibres
        (fi < 0 ? matrix : fibre) += 1;
        // Stiffness by phase: k̄n A = E* 2 R̄ / (r_i + r_j) with the phase's E*.
        const double ri = r.packing.radius[pb.first[k]], rj = r.packing.radius[pb.second[k]];
        const double E = fi < 0 ? 4e9 : 70e9;
        CHECK(pb.params[k].kn_area == doctest::Approx(E * 2.0 * std::min(ri, rj) / (ri + rj)).epsilon(1e-12));
    }
    CHECK(matrix == r.counts.matrix_bonds);
    CHECK(fibre == r.counts.fibre_bonds);
    REQUIRE(in.size() == r.counts.interface_pairs);
    CHECK(in.size() > 50);
    for (std::size_t k = 0; k < in.size(); ++k) {
        const int fi = r.fibre_of[in.first[k]], fj = r.fibre_of[in.second[k]];
        CHECK(fi != fj);
        CHECK((fi >= 0 || fj >= 0));
    }
    CHECK(r.bonding.bonds == pb.size() + in.size());
    CHECK(r.bonding.unbonded == 0);
}

TEST_CASE("rve: the interface is the paper's: fibre stiffness, matrix cohesion 39.7 MPa") {
    const auto m = interface_material(fibre_material(), materials::matrix_table1.compressive_strength);
    CHECK(m.tensile_strength == doctest::Approx(39.7e6).epsilon(1e-3));
    CHECK(m.shear_strength == m.tensile_strength);
    CHECK(m.effective_modulus == fibre_material().bond_modulus);
    CHECK(m.stiffness_ratio == 2.5);
    const Rve& r = rve1();
    const auto& in = r.model.pair_set<law::SofteningInterface>();
    const auto& p = in.params[0];
    CHECK(p.tensile_force == doctest::Approx(m.tensile_strength * p.area).epsilon(1e-12));
}

TEST_CASE("rve: at rest and undamaged after assembly") {
    const Rve& r = rve1();
    CHECK(r.bonding.unbalanced_force_ratio < 1e-3);
    CHECK(r.model.events().size() == 0);
    Rve copy = r;
    copy.model.run(500);
    CHECK(copy.model.events().size() == 0);
    CHECK(measure::unbalanced_force_ratio(copy.model) < 2e-3);
    // Presettling moves particles by a fraction of a radius, nothing more.
    CHECK(r.settle_displacement < 0.5 * 0.2e-6);
}

TEST_CASE("rve: fibre outlines move with their particles") {
    Rve r = rve1();
    const Vec<2> shift(1e-7, -2e-7);
    for (auto& x : r.model.particles().position) x += shift;
    const auto moved = current_fibre_outlines(r), rest = fibre_outlines(r.layout);
    REQUIRE(moved.size() == r.layout.fibres.size());
    for (std::size_t f = 0; f < moved.size(); ++f) {
        CHECK((moved[f].centre - rest[f].centre - shift).norm() < 0.3 * r.settle_displacement + 1e-12);
        CHECK(moved[f].radius == rest[f].radius);
    }
}

TEST_CASE("rve: RVE #k is reproducible from k, and reuses a packing exactly") {
    const Rve& a = rve1();
    const Rve b = make_rve(small(1));
    REQUIRE(b.packing.size() == a.packing.size());
    CHECK(b.counts.interface_pairs == a.counts.interface_pairs);
    CHECK(b.layout.fibres[0].centre == a.layout.fibres[0].centre);
    bool same = true;
    for (std::size_t i = 0; i < a.packing.size(); ++i)
        same = same && a.model.particles().position[i] == b.model.particles().position[i];
    CHECK(same);
    // The packing of RVE #1 is the matrix packing of seed 1 (make_specimen --seed 1).
    PackingSpec ps = small().packing;
    ps.width = ps.height = 15e-6;
    ps.seed = 1;
    const Rve c = make_rve(small(1), pack_radius_expansion(ps));
    CHECK(c.counts.interface_pairs == a.counts.interface_pairs);
    CHECK(c.model.particles().position.back() == a.model.particles().position.back());
    const Rve d = make_rve(small(2));
    CHECK(d.layout.fibres[0].centre != a.layout.fibres[0].centre);
}

TEST_CASE("rve: bad input gives a clear error") {
    auto s = small();
    s.volume_fraction = 0.9;  // beyond what any disc packing reaches
    CHECK_THROWS_AS(make_rve(s), InvalidArgument);
    CHECK(contains(message_of([&] { make_rve(s); }), "volume_fraction"));
    s = small();
    s.volume_fraction = 0.6;  // wall-bounded 15 um box: the layout cannot place the fibres quickly
    s.fibres.max_iterations = 50;
    CHECK_THROWS_AS(make_rve(s), IterationLimitError);
    CHECK(contains(message_of([&] { make_rve(s); }), "max_iterations = 50"));
    // A packing of another box.
    PackingSpec ps;
    ps.width = ps.height = 12e-6;
    const auto other = pack_radius_expansion(ps);
    CHECK(contains(message_of([&] { make_rve(small(), other); }), "differs from the fibre layout's box"));
    // A periodic layout does not fit the wall-bounded RVE.
    FibreLayout periodic = rve1().layout;
    periodic.periodic = true;
    CHECK(contains(message_of([&] { assemble_rve(periodic, rve1().packing); }), "periodic"));
}

// sigma_0 (installed_stress.hpp) in the RVE's own composition, before bonding: the packing's
// wall stress (tens of MPa on a small box, more with fibre particles 17x stiffer) comes down
// to 1 MPa, and the RVE freed from its walls then keeps its interfaces (PFC's genesis).
TEST_CASE("rve: sigma_0 is installed in the final materials before bonding") {
    RveSpec installed = small(1);
    installed.bonding.installed.target = 1e6;
    const Rve r = make_rve(installed);
    MESSAGE("15 um RVE: wall stress " << r.bonding.installed.before * 1e-6 << " -> " << r.bonding.installed.after * 1e-6
                                      << " MPa, radius factor " << r.bonding.installed.radius_factor);
    CHECK(r.bonding.installed.before > 5e6);
    CHECK(std::abs(r.bonding.installed.after / 1e6 - 1.0) <= 0.1);
    CHECK(r.packing.radius == r.model.particles().radius);
    RveSpec free = installed;
    free.bonding.keep_walls = false;
    const Rve f = make_rve(free);
    CHECK(f.model.walls().empty());
    CHECK(f.model.events().size() == 0);  // nothing breaks when the walls go
}

#ifdef CRACKLE_DATA_DIR
// The bonding rule travels with the calibration: the shipped set (calibrated at 0.05 r) bonds the
// same packing at 0.05 r, more pairs of every kind than the 0.01 r set, and a spec that asks for
// another gap than its folder's is refused.
TEST_CASE("rve: built from a parameters folder, the RVE is bonded at the gap the folder was calibrated at") {
    RveSpec narrow = small(1), wide = small(1);
    narrow.bonding.installed.target = wide.bonding.installed.target = 1e6;
    with_materials(narrow, rve_materials_from(default_parameters_dir() / "gap0.01"));
    with_materials(wide, shipped_rve_materials());
    CHECK(narrow.bonding.gap_ratio == 0.01);
    REQUIRE(wide.bonding.gap_ratio == 0.05);
    const Rve a = make_rve(narrow), b = make_rve(wide);
    MESSAGE("15 um RVE #1 bonds at 0.01 / 0.05 r: matrix " << a.counts.matrix_bonds << " / " << b.counts.matrix_bonds
                                                          << ", fibre " << a.counts.fibre_bonds << " / " << b.counts.fibre_bonds
                                                          << ", interface " << a.counts.interface_pairs << " / "
                                                          << b.counts.interface_pairs);
    CHECK(b.counts.particles == a.counts.particles);
    CHECK(b.counts.matrix_bonds > a.counts.matrix_bonds);
    CHECK(b.counts.fibre_bonds > a.counts.fibre_bonds);
    CHECK(b.counts.interface_pairs > a.counts.interface_pairs);

    RveSpec mismatched = wide;
    mismatched.bonding.gap_ratio = 0.01;
    CHECK(contains(message_of([&] { make_rve(mismatched); }), "gap_ratio 0.01 differs from the 0.05"));
}
#endif
