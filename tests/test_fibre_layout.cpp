// Random fibre layouts for the paper's RVEs (section 4.1): gap, volume fraction, diameter
// statistics, reproducibility, point location, bad input and the iteration limit.
#include "crackle/specimen/fibre_layout.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace crackle::specimen;
using crackle::Vec;

namespace {

// Gap check written without the library's minimum-image helper: all 9 periodic images.
double brute_min_gap(const FibreLayout& l) {
    double gap = 1e300;
    const int reach = l.periodic ? 1 : 0;
    for (std::size_t i = 0; i < l.fibres.size(); ++i)
        for (std::size_t j = i + 1; j < l.fibres.size(); ++j)
            for (int sx = -reach; sx <= reach; ++sx)
                for (int sy = -reach; sy <= reach; ++sy) {
                    const Vec<2> shift(sx * l.box, sy * l.box);
                    const double d = (l.fibres[j].centre + shift - l.fibres[i].centre).norm();
                    gap = std::min(gap, d - l.fibres[i].radius - l.fibres[j].radius);
                }
    return gap;
}

// Fraction of fibres whose nearest neighbour sits within 1 % of the minimum gap.
double fraction_at_min_gap(const FibreLayout& l, double min_gap) {
    int at = 0;
    for (std::size_t i = 0; i < l.fibres.size(); ++i) {
        double g = 1e300;
        for (std::size_t j = 0; j < l.fibres.size(); ++j) {
            if (i == j) continue;
            FibreLayout pair{l.box, l.periodic, {l.fibres[i], l.fibres[j]}};
            g = std::min(g, min_surface_gap(pair));
        }
        at += g < 1.01 * min_gap;
    }
    return static_cast<double>(at) / static_cast<double>(l.fibres.size());
}

std::string invalid_message(const FibreLayoutSpec& s) {
    try {
        generate_fibre_layout(s);
    } catch (const crackle::InvalidArgument& e) {
        return e.what();
    }
    return "(no InvalidArgument thrown)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Checks common to every generated layout: gap, walls, box, fraction, fibre count rule.
void check_layout(const FibreLayout& l, const FibreLayoutSpec& s) {
    REQUIRE(!l.fibres.empty());
    const double tiny = 1e-12 * s.box;  // rounding in centre differences
    CHECK(brute_min_gap(l) >= s.min_gap - tiny);
    CHECK(min_surface_gap(l) == doctest::Approx(brute_min_gap(l)).epsilon(1e-12));
    CHECK(l.min_gap_found == min_surface_gap(l));
    for (const auto& f : l.fibres) {
        CHECK(f.centre.x() >= 0.0);
        CHECK(f.centre.x() < s.box);
        CHECK(f.centre.y() >= 0.0);
        CHECK(f.centre.y() < s.box);
    }
    if (!s.periodic) CHECK(min_wall_gap(l) >= s.wall_gap - tiny);
    // Diameters are scaled by one factor to hit V_f exactly (to rounding).
    CHECK(std::abs(l.volume_fraction() / s.volume_fraction - 1.0) < 1e-12);
    // N is the count whose unscaled area is nearest the target, so the area correction is
    // at most half of one (largest possible) fibre's area.
    const double d_max = s.mean_diameter + 3.0 * s.diameter_sd;
    const double half_fibre = 0.5 * std::numbers::pi * 0.25 * d_max * d_max;
    CHECK(std::abs(1.0 / (l.diameter_scale * l.diameter_scale) - 1.0) <=
          half_fibre / (s.volume_fraction * s.box * s.box) + 1e-12);
}

}  // namespace

TEST_CASE("63 um periodic RVEs at V_f 0.60 keep the gap and hit the fraction (seeds 1..5)") {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        FibreLayoutSpec s;
        s.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        const FibreLayout l = generate_fibre_layout(s);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        CAPTURE(seed);
        check_layout(l, s);
        // 0.6 x 63^2 / (pi 3.3^2) = 69.6 mean fibres.
        CHECK(l.fibres.size() >= 66);
        CHECK(l.fibres.size() <= 73);
        CHECK(l.diameter_scale == doctest::Approx(1.0).epsilon(0.005));
        MESSAGE(fmt::format("L 63 um periodic seed {}: {} fibres, V_f {:.6f}, min gap {:.4f} um, {} sweeps, "
                            "stir acceptance {:.2f}, {:.2f} ms",
                            seed, l.fibres.size(), l.volume_fraction(), l.min_gap_found * 1e6, l.iterations,
                            l.stir_acceptance, ms));
    }
}

TEST_CASE("wall-bounded and other box sizes (30, 63, 100 um)") {
    for (double box : {30e-6, 63e-6, 100e-6})
        for (bool periodic : {true, false})
            for (std::uint64_t seed = 1; seed <= 5; ++seed) {
                FibreLayoutSpec s;
                s.box = box;
                s.periodic = periodic;
                s.seed = seed;
                const auto t0 = std::chrono::steady_clock::now();
                const FibreLayout l = generate_fibre_layout(s);
                const double ms =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                CAPTURE(box);
                CAPTURE(periodic);
                CAPTURE(seed);
                check_layout(l, s);
                MESSAGE(fmt::format("L {:.0f} um {} seed {}: {} fibres, V_f {:.6f}, min gap {:.4f} um, "
                                    "wall gap {:.4f} um, {} sweeps, {:.2f} ms",
                                    box * 1e6, periodic ? "periodic" : "walls", seed, l.fibres.size(),
                                    l.volume_fraction(), l.min_gap_found * 1e6,
                                    periodic ? 0.0 : min_wall_gap(l) * 1e6, l.iterations, ms));
            }
}

TEST_CASE("higher fractions and zero gap") {
    FibreLayoutSpec s;
    s.volume_fraction = 0.70;  // periodic, gap-inflated cover 0.77
    check_layout(generate_fibre_layout(s), s);
    s.volume_fraction = 0.60;
    s.min_gap = 0.0;
    s.periodic = false;
    s.wall_gap = 0.0;
    check_layout(generate_fibre_layout(s), s);
}

TEST_CASE("stirring spreads the nearest-neighbour gaps that relaxation leaves at min_gap") {
    // Measured over 50 seeds: 97 % of fibres at the minimum gap unstirred, 1.6 % stirred (the
    // hard-disc equilibrium value at this density is about 1.5 %).
    double unstirred = 0.0, stirred = 0.0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        FibreLayoutSpec s;
        s.seed = seed;
        stirred += fraction_at_min_gap(generate_fibre_layout(s), s.min_gap) / 5.0;
        s.stir_sweeps = 0;
        unstirred += fraction_at_min_gap(generate_fibre_layout(s), s.min_gap) / 5.0;
    }
    CHECK(unstirred > 0.8);
    CHECK(stirred < 0.1);
}

TEST_CASE("truncated normal diameters: mean, s.d., truncation and shape") {
    std::mt19937_64 rng(42);
    const double mean = 6.6e-6, sd = 0.3106e-6;
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = 0.0;
    int within_one_sd = 0;
    for (int i = 0; i < n; ++i) {
        const double d = truncated_normal(rng, mean, sd);
        sum += d;
        sum2 += d * d;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
        within_one_sd += std::abs(d - mean) <= sd;
    }
    const double m = sum / n;
    const double s = std::sqrt(sum2 / n - m * m);
    // Truncation at +-3 s.d. shrinks the s.d. by the factor 0.98658 (standard formula).
    CHECK(std::abs(m - mean) < 5.0 * sd / std::sqrt(double(n)));
    CHECK(s == doctest::Approx(0.98658 * sd).epsilon(0.01));
    CHECK(lo >= mean - 3.0 * sd);
    CHECK(hi <= mean + 3.0 * sd);
    CHECK(lo < mean - 2.5 * sd);
    CHECK(hi > mean + 2.5 * sd);
    // P(|z| <= 1 | |z| <= 3) = 0.682689 / 0.997300 = 0.684537.
    const double p = 0.684537;
    CHECK(std::abs(double(within_one_sd) / n - p) < 5.0 * std::sqrt(p * (1.0 - p) / n));
}

TEST_CASE("layout diameters follow the requested distribution") {
    std::vector<double> d;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        FibreLayoutSpec s;
        s.seed = seed;
        s.stir_sweeps = 0;  // diameters do not depend on stirring
        for (const auto& f : generate_fibre_layout(s).fibres) d.push_back(2.0 * f.radius);
    }
    double m = 0.0, v = 0.0;
    for (double x : d) m += x / d.size();
    for (double x : d) v += (x - m) * (x - m) / (d.size() - 1);
    CAPTURE(d.size());
    CHECK(std::abs(m - 6.6e-6) < 0.05e-6);  // 5 s.e. of ~1400 draws is 0.042 um, + scale
    CHECK(std::sqrt(v) == doctest::Approx(0.98658 * 0.3106e-6).epsilon(0.12));
}

TEST_CASE("same seed gives the same layout, another seed another") {
    FibreLayoutSpec s;
    s.seed = 7;
    const FibreLayout a = generate_fibre_layout(s);
    const FibreLayout b = generate_fibre_layout(s);
    REQUIRE(a.fibres.size() == b.fibres.size());
    for (std::size_t i = 0; i < a.fibres.size(); ++i) {
        CHECK(a.fibres[i].centre == b.fibres[i].centre);
        CHECK(a.fibres[i].radius == b.fibres[i].radius);
    }
    CHECK(a.iterations == b.iterations);
    s.seed = 8;
    const FibreLayout c = generate_fibre_layout(s);
    CHECK(((c.fibres.size() != a.fibres.size()) || (c.fibres[0].centre - a.fibres[0].centre).norm() > 1e-9));
    CHECK(c.fibres[0].radius != a.fibres[0].radius);
}

TEST_CASE("fibre_containing is exact, across periodic edges and corners") {
    // Unit box and binary fractions, so distances on the boundary are exact.
    FibreLayout l{1.0, true, {{Vec<2>(0.875, 0.5), 0.25}, {Vec<2>(0.0625, 0.0625), 0.125}, {Vec<2>(0.4, 0.6), 0.1}}};
    CHECK(fibre_containing(l, Vec<2>(0.875, 0.5)) == 0);
    CHECK(fibre_containing(l, Vec<2>(0.0625, 0.5)) == 0);   // through the right edge
    CHECK(fibre_containing(l, Vec<2>(0.125, 0.5)) == 0);    // exactly on the rim, wrapped
    CHECK(fibre_containing(l, Vec<2>(0.1875, 0.5)) == -1);  // just past the rim
    CHECK(fibre_containing(l, Vec<2>(1.0625, 0.5)) == 0);   // outside the box: wrapped
    CHECK(fibre_containing(l, Vec<2>(0.984375, 0.984375)) == 1);  // corner: image at (-0.0625, -0.0625)
    CHECK(fibre_containing(l, Vec<2>(0.96875, 0.96875)) == -1);   // diagonal just past the rim
    CHECK(fibre_containing(l, Vec<2>(0.0625, 0.9375)) == 1);
    CHECK(fibre_containing(l, Vec<2>(0.0625, 0.1875)) == 1);  // on the rim
    CHECK(fibre_containing(l, Vec<2>(0.4, 0.6)) == 2);
    CHECK(fibre_containing(l, Vec<2>(0.3, 0.3)) == -1);     // matrix
    l.periodic = false;  // walls: no wrapping
    CHECK(fibre_containing(l, Vec<2>(0.0625, 0.5)) == -1);
    CHECK(fibre_containing(l, Vec<2>(0.984375, 0.984375)) == -1);
    CHECK(fibre_containing(l, Vec<2>(0.625, 0.5)) == 0);    // on the rim, inside the box
    CHECK(fibre_containing(l, Vec<2>(0.0625, 0.1875)) == 1);
}

TEST_CASE("min_surface_gap and min_wall_gap on hand-made layouts") {
    FibreLayout l{1.0, true, {{Vec<2>(0.05, 0.5), 0.1}, {Vec<2>(0.9, 0.5), 0.1}}};
    CHECK(min_surface_gap(l) == doctest::Approx(-0.05));  // overlap through the edge
    l.periodic = false;
    CHECK(min_surface_gap(l) == doctest::Approx(0.65));
    CHECK(min_wall_gap(l) == doctest::Approx(-0.05));     // first fibre crosses x = 0
    l.fibres[0].centre = Vec<2>(0.25, 0.5);
    CHECK(min_wall_gap(l) == doctest::Approx(0.0));       // second touches x = 1
    l.fibres.pop_back();
    CHECK(std::isinf(min_surface_gap(l)));
}

TEST_CASE("bad input names the parameter") {
    auto check = [](FibreLayoutSpec s, const std::string& name) {
        const std::string msg = invalid_message(s);
        CHECK_MESSAGE(contains(msg, "invalid " + name + " ="), msg);
    };
    const double nan = std::nan(""), inf = HUGE_VAL;
    FibreLayoutSpec s;
    for (double v : {0.0, -63e-6, nan, inf}) { auto t = s; t.box = v; check(t, "box"); }
    for (double v : {0.0, -0.1, 0.76, nan}) { auto t = s; t.volume_fraction = v; check(t, "volume_fraction"); }
    for (double v : {0.0, nan}) { auto t = s; t.mean_diameter = v; check(t, "mean_diameter"); }
    for (double v : {-1e-7, 2.3e-6, nan}) { auto t = s; t.diameter_sd = v; check(t, "diameter_sd"); }
    for (double v : {-1e-9, nan}) { auto t = s; t.min_gap = v; check(t, "min_gap"); }
    { auto t = s; t.periodic = false; t.wall_gap = -1e-9; check(t, "wall_gap"); }
    { auto t = s; t.max_iterations = 0; check(t, "max_iterations"); }
    { auto t = s; t.stir_sweeps = -1; check(t, "stir_sweeps"); }
    { auto t = s; t.box = 14e-6; check(t, "box"); }                   // periodic: < 2 x (d_max + gap)
    { auto t = s; t.box = 7e-6; t.periodic = false; check(t, "box"); }  // fibre wider than the box
    { auto t = s; t.volume_fraction = 1e-4; check(t, "volume_fraction"); }  // under half a fibre
    { auto t = s; t.volume_fraction = 0.7; t.min_gap = 0.5e-6; check(t, "min_gap"); }  // cover 0.83
    CHECK_THROWS_WITH_AS(generate_fibre_layout([] { FibreLayoutSpec t; t.volume_fraction = 0.8; return t; }()),
                         "invalid volume_fraction = 0.8: must lie in [0, 0.75]", crackle::InvalidArgument);
}

TEST_CASE("the relaxation's iteration limit is exact and throws IterationLimitError") {
    FibreLayoutSpec s;
    s.max_iterations = 3;
    CHECK_THROWS_AS(generate_fibre_layout(s), crackle::IterationLimitError);
    try {
        generate_fibre_layout(s);
    } catch (const crackle::IterationLimitError& e) {
        CHECK_MESSAGE(contains(e.what(), "max_iterations = 3"), e.what());
    }
    s.max_iterations = 100000;
    const int used = generate_fibre_layout(s).iterations;
    s.max_iterations = used;  // exactly enough
    CHECK(generate_fibre_layout(s).iterations == used);
    s.max_iterations = used - 1;
    CHECK_THROWS_AS(generate_fibre_layout(s), crackle::IterationLimitError);
}

TEST_CASE("write_fibres_csv writes one exact row per fibre") {
    namespace fs = std::filesystem;
    const fs::path dir = crackle::test::test_dir("fibre_layout");
    const fs::path path = dir / "fibre_layout_seed1.csv";
    const FibreLayout l = generate_fibre_layout(FibreLayoutSpec{});
    write_fibres_csv(l, path.string());
    std::ifstream in(path);
    std::string line;
    REQUIRE(std::getline(in, line));
    CHECK(line == "x_m,y_m,radius_m");
    std::size_t row = 0;
    while (std::getline(in, line)) {
        REQUIRE(row < l.fibres.size());
        std::stringstream ss(line);
        std::string a, b, c;
        std::getline(ss, a, ',');
        std::getline(ss, b, ',');
        std::getline(ss, c, ',');
        CHECK(std::stod(a) == l.fibres[row].centre.x());  // shortest round-trip text
        CHECK(std::stod(b) == l.fibres[row].centre.y());
        CHECK(std::stod(c) == l.fibres[row].radius);
        ++row;
    }
    CHECK(row == l.fibres.size());
    CHECK_THROWS_AS(write_fibres_csv(l, (dir / "no_such_dir" / "x.csv").string()), std::runtime_error);
}
