// The crack-band inclination on synthetic damage maps: a band in noise, crossing bands,
// no band, weights, the reference axis and bad input.
#include "test_messages.hpp"
#include "crackle/measure/crack_angle.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace crackle;
using measure::crack_angle;
using measure::CrackAngleOptions;

namespace {
constexpr double deg = std::numbers::pi / 180.0;

// Events in the unit square: n_band along a line at angle_deg through (cx, cy), spread
// uniformly across a thickness, plus n_noise uniform events.
struct Map {
    std::vector<Vec<2>> x;
    std::vector<double> w;
    std::mt19937 rng{42};
    void band(int n, double angle_deg, double thickness, double weight = 1.0, double cx = 0.5, double cy = 0.5) {
        std::uniform_real_distribution<double> along(-1.0, 1.0), across(-0.5 * thickness, 0.5 * thickness);
        const Vec<2> t(std::cos(angle_deg * deg), std::sin(angle_deg * deg)), nrm(-t.y(), t.x());
        while (n > 0) {
            const Vec<2> p = Vec<2>(cx, cy) + along(rng) * t + across(rng) * nrm;
            if (p.x() < 0.0 || p.x() > 1.0 || p.y() < 0.0 || p.y() > 1.0) continue;
            x.push_back(p), w.push_back(weight), --n;
        }
    }
    void noise(int n) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int i = 0; i < n; ++i) x.push_back({u(rng), u(rng)}), w.push_back(1.0);
    }
};

const measure::Box<2> unit_square{Vec<2>(0.0, 0.0), Vec<2>(1.0, 1.0)};

// Only an InvalidArgument counts: another exception propagates and fails the test.
std::string message_of(auto&& f) { return test::message_of<InvalidArgument>(f); }
}  // namespace

TEST_CASE("crack_angle: a 53 degree band in uniform noise") {
    Map m;
    m.band(300, 53.0, 0.01);
    m.noise(1200);
    const auto r = crack_angle(m.x, {}, {.band_width = 0.02, .domain = unit_square});
    CHECK(r.points == 1500);
    CHECK(r.angle_deg == doctest::Approx(53.0).epsilon(1.0 / 53.0));  // 53 +- 1
    CHECK(r.normal_deg == doctest::Approx(143.0).epsilon(1.0 / 143.0));
    CHECK(r.offset == doctest::Approx(0.0).epsilon(0.01));  // through the centre, to ~ the band width
    // 300 of 1500 in the band plus ~ 2 % of the noise; a strip of 0.02 through the centre holds
    // about 0.02 x 1.25 (chord) of the square.
    CHECK(r.band_fraction == doctest::Approx(0.2 + 0.8 * 0.025).epsilon(0.15));
    CHECK(r.expected_fraction == doctest::Approx(0.025).epsilon(0.05));
    CHECK(r.score > 0.15);
    CHECK(r.significance > 20.0);
}

TEST_CASE("crack_angle: the reference axis turns the answer, not the band") {
    Map m;
    m.band(300, 53.0, 0.01);
    m.noise(600);
    const auto along_y = crack_angle(m.x, {}, {.band_width = 0.02, .axis_deg = 90.0});
    CHECK(along_y.angle_deg == doctest::Approx(143.0).epsilon(1.0 / 143.0));  // 53 - 90 + 180
    const auto along_x = crack_angle(m.x, {}, {.band_width = 0.02});
    CHECK(along_x.angle_deg == doctest::Approx(53.0).epsilon(1.0 / 53.0));
    CHECK(along_x.score == doctest::Approx(along_y.score).epsilon(0.05));
}

TEST_CASE("crack_angle: of two crossing bands the denser wins; weights count") {
    Map m;
    m.band(300, 127.0, 0.01);
    m.band(150, 40.0, 0.01);
    m.noise(600);
    const auto dense = crack_angle(m.x, m.w, {.band_width = 0.02, .domain = unit_square});
    CHECK(dense.angle_deg == doctest::Approx(127.0).epsilon(1.0 / 127.0));
    // The sparser band's events weighed 3 x: 450 against 300.
    for (std::size_t i = 300; i < 450; ++i) m.w[i] = 3.0;
    const auto heavy = crack_angle(m.x, m.w, {.band_width = 0.02, .domain = unit_square});
    CHECK(heavy.angle_deg == doctest::Approx(40.0).epsilon(1.0 / 40.0));
    // Zero weights drop events entirely.
    for (std::size_t i = 0; i < 300; ++i) m.w[i] = 0.0;
    CHECK(crack_angle(m.x, m.w, {.band_width = 0.02}).points == 750);
}

TEST_CASE("crack_angle: scattered damage has a low score whatever the scan picks") {
    for (int n : {600, 3000}) {
        CAPTURE(n);
        Map m;
        m.noise(n);
        const auto r = crack_angle(m.x, {}, {.band_width = 0.02, .domain = unit_square});
        CHECK(r.score < 0.05);
        CHECK(r.significance < 6.0);  // the scan's best of many trials: 3.5-4.6 typically
    }
    // Without the null model a diagonal's long central strips would win: over 40 noise maps,
    // 27 answers fall within 10 degrees of 45 or 135 that way, against 40 x 40/180 = 8.9 by chance
    // (13 here).
    int diagonal = 0;
    for (unsigned seed = 1; seed <= 40; ++seed) {
        Map m;
        m.rng.seed(seed);
        m.noise(800);
        const double a = crack_angle(m.x, {}, {.band_width = 0.02, .domain = unit_square}).angle_deg;
        diagonal += std::abs(a - 45.0) < 10.0 || std::abs(a - 135.0) < 10.0;
    }
    CHECK(diagonal <= 18);
}

TEST_CASE("crack_angle: the uniform null's strip share is exact for a square") {
    // Centred strip of width w at 45 degrees in a unit square: the chord L(s) = sqrt(2) - 2|s|
    // for |s| <= sqrt(2)/2; its integral over [-w/2, w/2] is sqrt(2) w - w^2 / 2.
    const Vec<2> n45(-std::sin(45.0 * deg), std::cos(45.0 * deg));
    const measure::detail::StripShare diag(0.5, 0.5, n45);
    CHECK(diag(-0.05, 0.05) == doctest::Approx(std::sqrt(2.0) * 0.1 - 0.01 / 2.0));
    CHECK(diag(-1.0, 1.0) == doctest::Approx(1.0));
    const measure::detail::StripShare axis(0.5, 0.25, Vec<2>(0.0, 1.0));  // 1 x 0.5 box, strips along x
    CHECK(axis(-0.05, 0.05) == doctest::Approx(0.2));
    CHECK(axis(0.2, 0.3) == doctest::Approx(0.1));  // half the strip lies outside
}

TEST_CASE("crack_angle: empty input and bad input") {
    const std::vector<Vec<2>> none;
    const auto r = crack_angle(none, {}, {.band_width = 1e-6});
    CHECK(r.points == 0);
    CHECK(r.score == 0.0);
    const std::vector<Vec<2>> two{{0.0, 0.0}, {1.0, 1.0}};
    CHECK(message_of([&] { crack_angle(two, {}, {}); }).find("band_width = 0") != std::string::npos);
    CHECK(message_of([&] { crack_angle(two, {}, {.band_width = NAN}); }).find("band_width = nan") != std::string::npos);
    const std::vector<double> one{1.0};
    CHECK(message_of([&] { crack_angle(two, one, {.band_width = 0.1}); }).find("1 weights for 2 points") !=
          std::string::npos);
    const std::vector<double> bad{1.0, -2.0};
    CHECK(message_of([&] { crack_angle(two, bad, {.band_width = 0.1}); }).find("weight 1 = -2") != std::string::npos);
    const std::vector<Vec<2>> inf{{0.0, 0.0}, {INFINITY, 1.0}};
    CHECK(message_of([&] { crack_angle(inf, {}, {.band_width = 0.1}); }).find("point 1 = (inf, 1)") !=
          std::string::npos);
    CHECK(message_of([&] { crack_angle(two, {}, {.band_width = 0.1, .coarse_step_deg = 0.0}); })
              .find("coarse_step_deg = 0") != std::string::npos);
    const measure::Box<2> flat{Vec<2>(0.0, 0.0), Vec<2>(1.0, 0.0)};
    CHECK(message_of([&] { crack_angle(two, {}, {.band_width = 0.1, .domain = flat}); }).find("has no area") !=
          std::string::npos);
    // Collinear events: the default domain widens by the band width instead of failing.
    const std::vector<Vec<2>> line{{0.0, 0.0}, {0.5, 0.0}, {1.0, 0.0}};
    CHECK(crack_angle(line, {}, {.band_width = 0.1}).angle_deg == doctest::Approx(0.0).epsilon(1e-9));
}
