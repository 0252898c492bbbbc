// Damage classification (damage.hpp): every event type from a hand-built specimen that must
// fail that way, counts per type and up to a step, the picture's marks, and the damage map.
#include "crackle/damage.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace crackle;
using namespace crackle::specimen;

namespace {

constexpr double r = 0.25e-6;  // m

fs::path out_dir() { return test::test_dir("damage"); }

// Two touching particles of phases a and b in the RVE composition, joined by `Law`, both held
// (fix_all: their velocities are prescribed). Particle 1 is then moved along `dir` at 1 m/s
// until the pair has produced `events` events (or 20000 steps).
template <class Law>
RveModel pull_apart(std::uint16_t a, std::uint16_t b, Vec<2> dir, std::size_t events = 1) {
    const RveMaterials mat;
    RveModel m = make_rve_model(mat);
    auto density = [&](std::uint16_t ph) { return ph == fibre_phase ? mat.fibre.density : mat.matrix.density; };
    m.add_particle({{0.0, 0.0}, r, density(a), a});
    m.add_particle({{2.0 * r, 0.0}, r, density(b), b});
    for (auto& f : m.particles().fixity) f = fix_all;
    m.bond<Law>(0, 1);
    m.use_critical_fraction(0.5);
    m.particles().velocity[1] = dir.normalized();
    for (int s = 0; s < 20000 && m.events().size() < events; ++s) m.step();
    return m;
}

std::span<const PairEvent<2>> events_of(const RveModel& m) { return m.events().events(); }

}  // namespace

TEST_CASE("damage: two matrix particles pulled apart crack the matrix in tension") {
    const auto m = pull_apart<law::ParallelBond>(matrix_phase, matrix_phase, {1.0, 0.0});
    REQUIRE(m.events().size() == 1);
    const auto& e = m.events().events()[0];
    CHECK(e.outcome == PairOutcome::broke_tension);
    CHECK(classify<RveModel>(e) == DamageType::matrix_crack_tension);
    const auto c = count_damage<RveModel>(events_of(m));
    CHECK(c.matrix_cracks() == 1);
    CHECK(c[DamageType::matrix_crack_tension] == 1);
    CHECK(c.debondings() + c.fibre_breaks() + c.interface_yields() == 0);
    // Broken at sigma_c / k̄n = 80 MPa / (4 GPa / 0.5 um) = 10 nm: the mark sits at the contact point.
    const auto marks = damage_marks<RveModel>(events_of(m));
    REQUIRE(marks.size() == 1);
    CHECK(marks[0].kind == io::DamageMark::matrix_crack);
    CHECK(marks[0].position.x() == doctest::Approx(r + 5e-9).epsilon(0.01));
    CHECK(std::abs(marks[0].position.y()) < 1e-15);
}

TEST_CASE("damage: marks follow their pairs when the specimen moves on") {
    auto m = pull_apart<law::ParallelBond>(matrix_phase, matrix_phase, {1.0, 0.0});
    REQUIRE(m.events().size() == 1);
    // Particle 1 keeps moving, 1000 steps x dt x 1 m/s further away. A fixed dt: once the two
    // are out of reach nothing is connected, and a step proportional to the critical one fails.
    m.set_time_step(m.dt());
    m.run(1000);
    const auto& x = m.particles().position;
    const double gap = (x[1] - x[0]).norm() - 2.0 * r;
    const auto then = damage_marks<RveModel>(events_of(m));
    const auto now = damage_marks_now(m, events_of(m));
    REQUIRE(now.size() == 1);
    CHECK(now[0].kind == then[0].kind);
    CHECK(now[0].position.x() == doctest::Approx(r + 0.5 * gap).epsilon(1e-12));
    CHECK(now[0].position.x() > then[0].position.x() + 1e-9);
}

TEST_CASE("damage: two matrix particles sheared crack the matrix in shear") {
    const auto m = pull_apart<law::ParallelBond>(matrix_phase, matrix_phase, {0.0, 1.0});
    REQUIRE(m.events().size() == 1);
    CHECK(classify<RveModel>(m.events().events()[0]) == DamageType::matrix_crack_shear);
    CHECK(count_damage<RveModel>(events_of(m)).matrix_cracks() == 1);
}

TEST_CASE("damage: a fibre and a matrix particle on the interface law debond (after yielding)") {
    const auto m = pull_apart<law::SofteningInterface>(fibre_phase, matrix_phase, {1.0, 0.0}, 2);
    REQUIRE(m.events().size() == 2);
    CHECK(m.events().events()[0].outcome == PairOutcome::yielded);
    CHECK(m.events().events()[1].outcome == PairOutcome::failed);
    const auto c = count_damage<RveModel>(events_of(m));
    CHECK(c.interface_yields() == 1);
    CHECK(c.debondings() == 1);
    CHECK(c.matrix_cracks() + c.fibre_breaks() == 0);
    // Yield is counted, not drawn (the paper's red dots are debonding), unless asked.
    CHECK(damage_marks<RveModel>(events_of(m)).size() == 1);
    CHECK(damage_marks<RveModel>(events_of(m))[0].kind == io::DamageMark::debonding);
    const auto with_yield = damage_marks<RveModel>(events_of(m), all_steps, true);
    REQUIRE(with_yield.size() == 2);
    CHECK(with_yield[0].kind == io::DamageMark::other);
    // Events up to a step: only the yield had happened one step before failure.
    const auto fail_step = m.events().events()[1].step;
    const auto before = count_damage<RveModel>(events_of(m), fail_step - 1);
    CHECK(before.interface_yields() == 1);
    CHECK(before.debondings() == 0);
    CHECK(damage_marks<RveModel>(events_of(m), fail_step - 1).empty());
}

TEST_CASE("damage: two fibre particles break the fibre, in tension and in shear") {
    const auto t = pull_apart<law::ParallelBond>(fibre_phase, fibre_phase, {1.0, 0.0});
    REQUIRE(t.events().size() == 1);
    CHECK(classify<RveModel>(t.events().events()[0]) == DamageType::fibre_break_tension);
    CHECK(damage_marks<RveModel>(events_of(t))[0].kind == io::DamageMark::fibre_break);
    const auto s = pull_apart<law::ParallelBond>(fibre_phase, fibre_phase, {0.0, 1.0});
    REQUIRE(s.events().size() == 1);
    CHECK(classify<RveModel>(s.events().events()[0]) == DamageType::fibre_break_shear);
    CHECK(count_damage<RveModel>(events_of(s)).fibre_breaks() == 1);
}

TEST_CASE("damage: classification by law type, not index, and by phase") {
    // In MatrixModel the parallel bond is law 1; law 0 (the contact) never makes damage.
    PairEvent<2> e{10, 1e-9, Vec<2>::Zero(), 0, 1, 0, 0, PairOutcome::broke_shear, 1};
    CHECK(classify<MatrixModel>(e) == DamageType::matrix_crack_shear);
    e.law = 0;
    CHECK(classify<MatrixModel>(e) == DamageType::other);
    // A parallel bond between fibre and matrix (not made by the RVE) is debonding; other phases: other.
    e = {10, 1e-9, Vec<2>::Zero(), 0, 1, 1, 0, PairOutcome::broke_tension, 1};
    CHECK(classify<RveModel>(e) == DamageType::debonding);
    e.phase_i = 7;
    CHECK(classify<RveModel>(e) == DamageType::other);
    // Custom phase numbers.
    e = {10, 1e-9, Vec<2>::Zero(), 0, 1, 3, 3, PairOutcome::broke_tension, 1};
    CHECK(classify<RveModel>(e, {3, 4}) == DamageType::matrix_crack_tension);
    CHECK(std::string(to_string(DamageType::interface_yield)) == "interface_yield");
}

TEST_CASE("damage: step_at_strain picks the last sample not past the strain") {
    const std::vector<std::int64_t> steps{0, 100, 200, 300};
    const std::vector<double> strains{0.0, -0.004, -0.008, -0.012};
    CHECK(step_at_strain(steps, strains, -0.007) == 100);
    CHECK(step_at_strain(steps, strains, 0.008) == 200);
    CHECK(step_at_strain(steps, strains, 1.0) == 300);
    CHECK_THROWS_AS(step_at_strain(steps, std::vector<double>{0.0}, 0.1), InvalidArgument);
}

TEST_CASE("damage: write_damage_map writes the SVG (and PNG) with the counts in its legend") {
    const auto m = pull_apart<law::SofteningInterface>(fibre_phase, matrix_phase, {1.0, 0.0}, 2);
    const std::vector<io::FibreOutline> fibres{{{-0.5e-6, 0.0}, 0.75e-6}};
    io::SvgOptions o;
    o.title = "debonding";
    const auto f = write_damage_map(out_dir() / "debond.svg", m, events_of(m), fibres, all_steps, o);
    CHECK(fs::is_regular_file(f.svg));
    CHECK(f.counts.debondings() == 1);
    const std::string svg = io::read_text_file(f.svg);
    CHECK(svg.find("fibre/matrix debonding: 1") != std::string::npos);
    CHECK(svg.find("id=\"fibres\"") != std::string::npos);
    CHECK(f.png_written == io::has_png_converter());  // the library converts only through an installed converter
}
