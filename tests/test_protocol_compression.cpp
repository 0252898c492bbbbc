// Strain from particle displacements (measure/strain.hpp) and the uniaxial compression
// protocol (protocol/uniaxial_compression.hpp): the affine fit recovers an imposed affine
// field exactly; compression of a bonded hexagonal lattice gives the closed-form E and nu;
// a run loaded far too fast is flagged; the summary keys the examples write are present.
#include "test_support.hpp"

#include "crackle/io/json.hpp"
#include "crackle/measure/strain.hpp"
#include "crackle/protocol/uniaxial_compression.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

template <int D>
double max_abs(const measure::Tensor<D>& m) {
    return m.cwiseAbs().maxCoeff();
}

std::filesystem::path test_out(const std::string& name) { return test::test_dir(name); }

using LatticeModel = test::BondModel<damping::Local>;

constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4.0e9, ks = 0.8e9;

struct Specimen {
    specimen::HexLattice lattice;
    LatticeModel model;
};

void build(Specimen& s, int nx, int ny) {
    s.lattice = specimen::make_hex_lattice({nx, ny, radius, rho, 0});
    law::BondMaterial b;
    b.normal_stiffness = kn;
    b.stiffness_ratio = kn / ks;
    s.model = LatticeModel{law::ParallelBond(b)};
    for (const auto& x : s.lattice.positions) s.model.add_particle({x, radius, rho});
    for (const auto& [i, j] : s.lattice.neighbours) s.model.bond<law::ParallelBond>(i, j);
}

protocol::UniaxialCompressionOptions quiet_options() {
    protocol::UniaxialCompressionOptions o;
    o.progress = false;
    o.warn = false;
    return o;
}

}  // namespace

TEST_CASE("strain: the affine fit recovers an imposed affine displacement exactly") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    SUBCASE("2D, from displacements and from positions") {
        std::vector<Vec<2>> x(50), d(50), cur(50);
        measure::Tensor<2> H;
        H << 1.3e-3, -0.4e-3, 2.1e-3, -0.7e-3;
        const Vec<2> c{3e-8, -5e-8};
        for (std::size_t i = 0; i < x.size(); ++i) {
            x[i] = Vec<2>{u(rng), u(rng)} * 1e-5 + Vec<2>{2e-5, 7e-5};
            d[i] = H * x[i] + c;  // affine in x: the fit's centring is its own business
            cur[i] = x[i] + d[i];
        }
        const auto f = measure::affine_fit_displacements<2>(x, d);
        CHECK(max_abs<2>(f.gradient - H) / max_abs<2>(H) < 1e-12);
        CHECK(max_abs<2>(f.strain - 0.5 * (H + H.transpose())) / max_abs<2>(H) < 1e-12);
        CHECK(max_abs<2>(f.rotation - 0.5 * (H - H.transpose())) / max_abs<2>(H) < 1e-12);
        CHECK(f.rms_residual < 1e-12 * (H * Vec<2>{1e-5, 1e-5}).norm());
        CHECK(f.count == 50);
        // From positions: u = current - reference loses ~1e-16 x |x| / |u| = 1e-14 relative.
        const auto g = measure::affine_fit<2>(x, cur);
        CHECK(max_abs<2>(g.gradient - H) / max_abs<2>(H) < 1e-12);
        // A subset gives the same gradient: the field is affine everywhere.
        const std::vector<std::uint32_t> ids{0, 3, 9, 17, 22, 41};
        const auto h = measure::affine_fit<2>(x, cur, ids);
        CHECK(h.count == ids.size());
        CHECK(max_abs<2>(h.gradient - H) / max_abs<2>(H) < 1e-12);
    }
    SUBCASE("3D") {
        std::vector<Vec<3>> x(40), d(40);
        measure::Tensor<3> H;
        H << 1e-3, 2e-4, -3e-4, 5e-4, -2e-3, 1e-4, 0.0, 7e-4, 4e-4;
        for (std::size_t i = 0; i < x.size(); ++i) {
            x[i] = Vec<3>{u(rng), u(rng), u(rng)};
            d[i] = H * (x[i] - Vec<3>{0.1, 0.2, 0.3}) + Vec<3>{1e-4, 0.0, -2e-4};
        }
        const auto f = measure::affine_fit_displacements<3>(x, d);
        CHECK(max_abs<3>(f.gradient - H) / max_abs<3>(H) < 1e-12);
    }
    SUBCASE("degenerate sets are refused") {
        std::vector<Vec<2>> line{{0, 0}, {1, 1}, {2, 2}, {3, 3}}, z(4, Vec<2>::Zero());
        CHECK_THROWS_AS(measure::affine_fit_displacements<2>(line, z), InvalidArgument);
        std::vector<Vec<2>> two{{0, 0}, {1, 0}}, z2(2, Vec<2>::Zero());
        CHECK_THROWS_AS(measure::affine_fit_displacements<2>(two, z2), InvalidArgument);
        CHECK_THROWS_AS(measure::affine_fit_displacements<2>(line, z2), InvalidArgument);  // sizes differ
    }
}

TEST_CASE("strain: interior particles of a box with a margin") {
    std::vector<Vec<2>> x;
    for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 20; ++j) x.push_back({1.0 * i, 1.0 * j});
    // Box [0,10] x [0,20]; margin 0.2 keeps x in [2,8], y in [4,16]: 7 x 13 points.
    const auto ids = measure::interior_particles<2>(x, 0.2);
    CHECK(ids.size() == 7 * 13);
    for (const auto i : ids) {
        CHECK(x[i].x() >= 2.0);
        CHECK(x[i].x() <= 8.0);
        CHECK(x[i].y() >= 4.0);
        CHECK(x[i].y() <= 16.0);
    }
    CHECK(measure::interior_particles<2>(x, 0.0).size() == x.size());
    CHECK_THROWS_AS(measure::interior_particles<2>(x, 0.5), InvalidArgument);
    CHECK_THROWS_AS(measure::interior_particles<2>(x, 0.49), InvalidArgument);  // nothing left
}

TEST_CASE("protocol: fit_line is exact on a line and NaN without two distinct x") {
    const std::vector<double> x{1, 2, 3, 4}, y{2.5, 4.5, 6.5, 8.5};
    const auto f = protocol::fit_line(x, y);
    CHECK(f.slope == doctest::Approx(2.0).epsilon(1e-14));
    CHECK(f.intercept == doctest::Approx(0.5).epsilon(1e-14));
    CHECK(f.r2 == doctest::Approx(1.0).epsilon(1e-14));
    const std::vector<double> one{1.0}, same{2.0, 2.0};
    CHECK(std::isnan(protocol::fit_line(one, one).slope));
    CHECK(std::isnan(protocol::fit_line(same, same).slope));
}

// The lattice is 16 discs wide and 32 rows tall. Two boundary effects, both O(1/n), set the
// tolerances (see examples/lattice_compression.cpp for the study):
//  - width: a row cut of nx discs is crossed by 2 nx - 1 bonds where an infinite lattice has
//    2 per 2r, so the load-carrying width is (2 nx - 1) r, not 2 r nx (3 % for nx = 16).
//    Over (2 nx - 1) r, E lies within 1 % of the closed form (measured -0.6 %).
//  - height: the zigzag free edges load the corners at the platens; their disturbance reaches
//    about a width into the specimen and lowers nu by ~3 % on a square 16 x 16, ~0.6 % on
//    16 x 32 (measured). Tolerance 2 %.
TEST_CASE("protocol: compression of a 16 x 32 hex lattice gives the closed-form E and nu") {
    Specimen s;
    build(s, 16, 32);
    auto o = quiet_options();
    o.wall_velocity = 5e-3;  // the paper's speed: KE/SE ~ 4e-4 here
    o.target_strain = 1e-3;
    o.cross_section = (2 * 16 - 1) * radius;
    o.csv = test_out("protocol_compression") / "lattice.csv";
    protocol::UniaxialCompression test(s.model, o);
    CHECK(s.model.walls().size() == 2);
    CHECK(test.wall_stiffness() == doctest::Approx(kn));
    // Walls touch the extreme rows: gap = (ny - 1) row spacings + 2 r.
    CHECK(rel_diff(test.initial_gap(), 31 * s.lattice.row_spacing() + 2 * radius) < 1e-12);
    s.model.use_critical_fraction(0.5);
    const auto r = test.run();
    const auto ref = specimen::hex_lattice_elasticity(kn, ks);
    MESSAGE("E = " << r.youngs_modulus << " (closed form " << ref.youngs_modulus << "), nu = " << r.poisson_ratio
                   << " (" << ref.poisson_ratio << "), max KE/SE " << r.max_energy_ratio << ", " << r.steps << " steps");
    CHECK(rel_diff(r.youngs_modulus, ref.youngs_modulus) < 0.01);
    CHECK(rel_diff(r.poisson_ratio, ref.poisson_ratio) < 0.02);
    CHECK(r.quasi_static);
    CHECK(r.max_energy_ratio < 1e-2);
    CHECK(r.stop == protocol::StopReason::target_strain);
    CHECK(r.final_platen_strain >= 1e-3);
    // The interior strain is below the platen strain: the wall contacts are compliant.
    CHECK(r.final_axial_strain < r.final_platen_strain);
    CHECK(r.final_axial_strain > 0.8 * r.final_platen_strain);
    CHECK(r.broken_pairs == 0);
    CHECK(r.bonds == s.lattice.neighbours.size());
    CHECK(r.particles == 16 * 32);
    CHECK(r.window_basis == protocol::ElasticWindowBasis::max_strain);
    CHECK(r.window_records > 50);
    CHECK(r.stress_fit.r2 > 0.9999);
    // Both walls carry the same force in equilibrium.
    CHECK(rel_diff(r.records.back().stress_lower, r.records.back().stress_upper) < 1e-2);
    // The CSV has a header and one row per record.
    const auto csv = io::read_text_file(o.csv);
    CHECK(csv.rfind("step,time_s,platen_strain,axial_strain,lateral_strain,stress_Pa", 0) == 0);
    CHECK(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) == r.records.size() + 1);

    SUBCASE("summary keys the examples write") {
        io::JsonSummary js;
        protocol::add_to_summary(js, r);
        const auto path = test_out("protocol_compression") / "summary.json";
        js.write(path);
        const auto back = io::read_flat_json(path);
        for (const char* key : {"E_Pa", "nu", "peak_stress_Pa", "steps", "wall_s", "particles", "bonds", "dt_s",
                                "critical_dt_s", "quasi_static", "max_energy_ratio", "broken_pairs",
                                "window_strain_lo", "window_strain_hi", "final_axial_strain"}) {
            CAPTURE(key);
            CHECK(back.count(key) == 1);
        }
        CHECK(back.at("E_Pa") == r.youngs_modulus);
        CHECK(back.at("nu") == r.poisson_ratio);
        CHECK(back.at("quasi_static") == 1.0);
        CHECK(back.at("steps") == static_cast<double>(r.steps));
        CHECK(back.at("dt_s") == r.dt);
        CHECK(back.at("critical_dt_s") == r.critical_dt);
        CHECK(rel_diff(back.at("dt_s"), 0.5 * back.at("critical_dt_s")) < 1e-12);
    }
}

TEST_CASE("protocol: a lattice loaded far too fast is flagged") {
    Specimen s;
    build(s, 16, 16);
    auto o = quiet_options();
    o.wall_velocity = 2.0;  // m/s: the platens cross the specimen's strain in ~2 wave transits
    o.target_strain = 2e-3;
    o.record_every = 1;
    protocol::UniaxialCompression test(s.model, o);
    s.model.use_critical_fraction(0.5);
    const auto r = test.run();
    MESSAGE("max KE/SE in the window " << r.max_energy_ratio);
    CHECK(r.window_records >= 2);
    CHECK_FALSE(r.quasi_static);
    CHECK(r.max_energy_ratio > 1e-2);
    io::JsonSummary js;
    protocol::add_to_summary(js, r);
    CHECK(js.str().find("\"quasi_static\": 0") != std::string::npos);
    // The library prints nothing: the warning is in the result, naming the velocity to lower.
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].find("wall velocity") != std::string::npos);
    CHECK(r.target_reached);
}

TEST_CASE("protocol: options and time step are checked") {
    Specimen s;
    build(s, 6, 6);
    auto bad = [&](auto change) {
        auto o = quiet_options();
        change(o);
        return o;
    };
    CHECK_THROWS_WITH_AS(protocol::UniaxialCompression(s.model, bad([](auto& o) { o.axis = 2; })),
                         doctest::Contains("axis"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::UniaxialCompression(s.model, bad([](auto& o) { o.wall_velocity = -1.0; })),
                         doctest::Contains("wall_velocity"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::UniaxialCompression(s.model, bad([](auto& o) { o.target_strain = 1.5; })),
                         doctest::Contains("target_strain"), InvalidArgument);
    CHECK_THROWS_WITH_AS(protocol::UniaxialCompression(s.model, bad([](auto& o) { o.window_lo = 0.6; })),
                         doctest::Contains("elastic window"), InvalidArgument);
    CHECK(s.model.walls().empty());  // nothing was added by the refused constructions
    {
        // A velocity so small that the target needs ~1e13 steps is refused before running.
        Specimen t;
        build(t, 6, 6);
        protocol::UniaxialCompression slow(t.model, bad([](auto& o) { o.wall_velocity = 1e-12; }));
        t.model.use_critical_fraction(0.5);
        CHECK_THROWS_WITH_AS(slow.run(), doctest::Contains("step_limit"), InvalidArgument);
        // Walls the protocol did not place (the packing box of an RVE) are refused, not kept.
        CHECK_THROWS_WITH_AS(protocol::UniaxialCompression(t.model, quiet_options()), doctest::Contains("compression_lower"),
                             InvalidArgument);
        auto o = quiet_options();
        o.remove_existing_walls = true;
        o.max_steps = 5;
        protocol::UniaxialCompression again(t.model, o);
        CHECK(t.model.walls().size() == 2);
        const auto r = again.run();
        CHECK_FALSE(r.target_reached);
        CHECK(r.stop == protocol::StopReason::max_steps);
        CHECK_FALSE(r.warnings.empty());
    }
    protocol::UniaxialCompression test(s.model, quiet_options());
    CHECK_THROWS_WITH_AS(test.run(), doctest::Contains("no time step"), InvalidArgument);
}

TEST_CASE("protocol: a time step set before the platens exist is re-derived with their springs") {
    // Stiff platens (50 kn per contact) shorten the critical step of the discs they touch.
    auto o = quiet_options();
    o.wall_stiffness = 50 * kn;
    o.target_strain = 1e-5;
    o.wall_velocity = 0.05;
    SUBCASE("a fraction of the critical step follows it") {
        Specimen s;
        build(s, 6, 6);
        const double bare = s.model.use_critical_fraction(0.5).critical;
        protocol::UniaxialCompression test(s.model, o);
        const auto r = test.run();
        CHECK(r.critical_dt < 0.5 * bare);
        CHECK(rel_diff(r.dt, 0.5 * r.critical_dt) < 1e-12);
    }
    SUBCASE("a fixed dt above it is refused") {
        Specimen s;
        build(s, 6, 6);
        const double bare = s.model.critical_time_step().dt;
        s.model.set_time_step(0.5 * bare);
        protocol::UniaxialCompression test(s.model, o);
        CHECK_THROWS_WITH_AS(test.run(), doctest::Contains("exceeds"), InvalidArgument);
    }
}

TEST_CASE("protocol: works on a composition with a contact law beside the bonds") {
    test::BondedContactModel<damping::Local> m{law::LinearContact({kn, ks, 0.5}), law::ParallelBond([] {
                                                   law::BondMaterial b;
                                                   b.normal_stiffness = kn;
                                                   b.stiffness_ratio = kn / ks;
                                                   return b;
                                               }())};
    const auto lat = specimen::make_hex_lattice({8, 12, radius, rho, 0});
    for (const auto& x : lat.positions) m.add_particle({x, radius, rho});
    for (const auto& [i, j] : lat.neighbours) m.bond<law::ParallelBond>(i, j);
    auto o = quiet_options();
    o.wall_velocity = 2e-2;
    o.target_strain = 5e-4;
    protocol::UniaxialCompression test(m, o);
    m.use_critical_fraction(0.5);
    const auto r = test.run();
    // Touching discs overlap under compression, so the contacts add to the bonds' stiffness.
    const auto bonds_only = specimen::hex_lattice_elasticity(kn, ks).youngs_modulus;
    CHECK(r.youngs_modulus > bonds_only);
    CHECK(r.youngs_modulus < 2.5 * bonds_only);
    CHECK(std::isfinite(r.poisson_ratio));
}
