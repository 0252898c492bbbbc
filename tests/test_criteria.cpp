// Hashin and Puck in the sigma22-tau23 plane against hand calculations (paper Eqs 29-35).
#include "test_messages.hpp"
#include "crackle/criteria/hashin.hpp"
#include "crackle/criteria/puck.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace crackle;
using namespace crackle::criteria;

namespace {
constexpr double MPa = 1e6;
const Strengths table4{};  // 159.5, 35, 71.5 MPa, p = 0.22

// Puck's uniaxial-compression plane: cos^2 theta = 1/(2(1+p)) (derivation in puck.hpp).
double puck_compression_angle_deg(double p) { return std::acos(std::sqrt(1.0 / (2.0 * (1.0 + p)))) / deg; }

// Stress states spread over all directions of the sigma22-tau23 plane, of 1-200 MPa.
std::vector<Stress23> sample_states(int n) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), size(1.0 * MPa, 200.0 * MPa);
    std::vector<Stress23> out;
    for (int i = 0; i < n; ++i) {
        const double a = angle(rng), r = size(rng);
        out.push_back({r * std::cos(a), r * std::sin(a)});
    }
    return out;
}
// Only an InvalidArgument counts: another exception propagates and fails the test.
std::string message_of(auto&& f) { return test::message_of<InvalidArgument>(f); }
}  // namespace

TEST_CASE("Strengths: defaults are Table 4 and bad values name the field") {
    CHECK(table4.Yc == 159.5 * MPa);
    CHECK(table4.Yt == 35.0 * MPa);
    CHECK(table4.St == 71.5 * MPa);
    CHECK(table4.p == 0.22);
    CHECK(table4.R_A() == doctest::Approx(159.5 * MPa / 2.44));
    Strengths s;
    s.Yc = std::numeric_limits<double>::quiet_NaN();
    CHECK(message_of([&] { validate(s); }).find("Strengths.Yc = nan") != std::string::npos);
    s = {}, s.Yt = -1.0;
    CHECK(message_of([&] { hashin_index(s, {}); }).find("Strengths.Yt = -1") != std::string::npos);
    s = {}, s.St = INFINITY;
    CHECK(message_of([&] { validate(s); }).find("Strengths.St = inf") != std::string::npos);
    s = {}, s.p = 1.0;
    CHECK(message_of([&] { puck_search(s, {}); }).find("Strengths.p = 1") != std::string::npos);
    CHECK(message_of([&] { puck_paper(table4, {NAN, 0.0}); }).find("sigma22 = nan") != std::string::npos);
    CHECK(message_of([&] { hashin_envelope_tau23(table4, INFINITY); }).find("sigma22 = inf") != std::string::npos);
    CHECK(message_of([&] { puck_paper(table4, {0.0, 1.0}, {.friction_angle_deg = 90.0}); })
              .find("friction_angle_deg = 90") != std::string::npos);
}

TEST_CASE("Hashin: uniaxial and shear points give back the strengths") {
    CHECK(hashin_index(table4, {35.0 * MPa, 0.0}) == doctest::Approx(1.0));
    CHECK(hashin_index(table4, {-159.5 * MPa, 0.0}) == doctest::Approx(1.0));
    CHECK(hashin_index(table4, {0.0, 71.5 * MPa}) == doctest::Approx(1.0));
    CHECK(hashin_exposure(table4, {-159.5 * MPa, 0.0}) == doctest::Approx(1.0));
    CHECK(hashin_exposure(table4, {0.0, -2.0 * 71.5 * MPa}) == doctest::Approx(2.0));
    CHECK(hashin_envelope_tau23(table4, 0.0).value() == doctest::Approx(71.5 * MPa));
    CHECK(hashin_envelope_tau23(table4, 35.0 * MPa).value() < 1.0);  // Pa: the square root of rounding
    CHECK(hashin_envelope_tau23(table4, -159.5 * MPa).value() < 1.0);
    CHECK_FALSE(hashin_envelope_tau23(table4, 36.0 * MPa).has_value());
    CHECK_FALSE(hashin_envelope_tau23(table4, -160.0 * MPa).has_value());
    // By hand at sigma22 = -80 MPa: 1 - (80/143)^2 + 0.24408 * 80/159.5 = 0.80944, x 71.5^2.
    CHECK(hashin_envelope_tau23(table4, -80.0 * MPa).value() == doctest::Approx(64.328 * MPa).epsilon(1e-4));
}

TEST_CASE("Hashin: exposure is homogeneous, symmetric in tau23, and the ray envelope matches the closed form") {
    for (const auto& st : sample_states(50)) {
        CAPTURE(st.sigma22);
        CAPTURE(st.tau23);
        const double e = hashin_exposure(table4, st);
        CHECK(hashin_exposure(table4, {3.0 * st.sigma22, 3.0 * st.tau23}) == doctest::Approx(3.0 * e));
        CHECK(hashin_exposure(table4, {st.sigma22, -st.tau23}) == doctest::Approx(e));
        CHECK(hashin_index(table4, {st.sigma22 / e, st.tau23 / e}) == doctest::Approx(1.0));
    }
    auto exposure = [](Stress23 st) { return hashin_exposure(table4, st); };
    for (double s : {-159.0, -120.0, -60.0, -1.0, 0.0, 1.0, 20.0, 34.9}) {
        CAPTURE(s);
        CHECK(envelope_tau23(exposure, s * MPa).value() == doctest::Approx(hashin_envelope_tau23(table4, s * MPa).value()));
    }
    CHECK_FALSE(envelope_tau23(exposure, 40.0 * MPa).has_value());
}

TEST_CASE("Puck action plane: Eqs 33-34 with the corrected first term of 34") {
    const Stress23 st{-10.0 * MPa, 4.0 * MPa};
    const auto a0 = action_plane_stress(st, 0.0);
    CHECK(a0.sigma_n == doctest::Approx(-10.0 * MPa));
    CHECK(a0.tau_nt == doctest::Approx(4.0 * MPa));
    // theta = 30: sigma_n = -10 (1.5)/2 + 4 sin 60 = -4.0359; tau_nt = 10 sin60/2 + 4 cos60 = 6.3301.
    const auto a30 = action_plane_stress(st, 30.0 * deg);
    CHECK(a30.sigma_n == doctest::Approx(-4.0359 * MPa).epsilon(1e-4));
    CHECK(a30.tau_nt == doctest::Approx(6.3301 * MPa).epsilon(1e-4));
    // The plane at 90 degrees carries sigma33 = 0 and tau23 with its sign reversed.
    const auto a90 = action_plane_stress(st, 90.0 * deg);
    CHECK(a90.sigma_n == doctest::Approx(0.0).epsilon(1e-9));
    CHECK(a90.tau_nt == doctest::Approx(-4.0 * MPa));
}

TEST_CASE("Puck search: closed forms of uniaxial compression, tension and pure shear") {
    SUBCASE("uniaxial compression fails at -Yc on cos 2theta = -p/(1+p)") {
        for (double p : {0.0, 0.22, 0.3}) {
            CAPTURE(p);
            Strengths s;
            s.p = p;
            const auto r = puck_search(s, {-s.Yc, 0.0});
            CHECK(r.exposure == doctest::Approx(1.0).epsilon(1e-10));
            CHECK(r.angle_deg == doctest::Approx(puck_compression_angle_deg(p)).epsilon(1e-7));
        }
        CHECK(puck_compression_angle_deg(0.22) == doctest::Approx(50.194).epsilon(1e-4));
    }
    SUBCASE("uniaxial tension fails at Yt on theta = 0") {
        const auto r = puck_search(table4, {35.0 * MPa, 0.0});
        CHECK(r.exposure == doctest::Approx(1.0).epsilon(1e-10));
        CHECK(r.angle_deg == doctest::Approx(0.0).epsilon(1e-6));
    }
    SUBCASE("pure shear: Yt <= R/(1+p) puts the fracture on the principal tensile plane, at tau23 = Yt") {
        // sin 2theta = x: exposure = sqrt(A^2 x^2 + (1-x^2)/R^2) + p x/R rises to x = 1 when
        // A = 1/Yt - p/R exceeds 1/R; Table 4: R/(1+p) = 53.6 MPa > 35.
        REQUIRE(table4.Yt <= table4.R_A() / (1.0 + table4.p));
        const auto r = puck_search(table4, {0.0, 20.0 * MPa});
        CHECK(r.exposure == doctest::Approx(20.0 / 35.0).epsilon(1e-10));
        CHECK(r.angle_deg == doctest::Approx(45.0).epsilon(1e-6));
        CHECK(puck_search_envelope_tau23(table4, 0.0).value() == doctest::Approx(35.0 * MPa).epsilon(1e-9));
    }
    SUBCASE("the envelope passes through both uniaxial strengths") {
        CHECK(puck_search_envelope_tau23(table4, -159.5 * MPa).value() < 1e3);  // Pa
        CHECK(puck_search_envelope_tau23(table4, 35.0 * MPa).value() < 1e3);
        CHECK_FALSE(puck_search_envelope_tau23(table4, -170.0 * MPa).has_value());
    }
}

TEST_CASE("Puck search: the maximum of a brute-force 0.01 degree scan, homogeneous, symmetric in tau23") {
    for (const auto& st : sample_states(40)) {
        CAPTURE(st.sigma22);
        CAPTURE(st.tau23);
        const auto r = puck_search(table4, st);
        double brute = 0.0;
        for (int k = 0; k < 18000; ++k)
            brute = std::max(brute, puck_plane_exposure(table4, action_plane_stress(st, (-90.0 + 0.01 * k) * deg)));
        CHECK(r.exposure >= brute * (1.0 - 1e-12));
        CHECK(r.exposure <= brute * (1.0 + 1e-7));  // a 0.01 degree grid is within 1e-7 of the peak
        CHECK(puck_search(table4, {2.5 * st.sigma22, 2.5 * st.tau23}).exposure == doctest::Approx(2.5 * r.exposure));
        CHECK(puck_search(table4, {st.sigma22, -st.tau23}).exposure == doctest::Approx(r.exposure));
        const double on = puck_search(table4, {st.sigma22 / r.exposure, st.tau23 / r.exposure}).exposure;
        CHECK(on == doctest::Approx(1.0));
    }
}

TEST_CASE("Puck paper variant (Eq 35): hand values with phi = 23 degrees") {
    // Uniaxial compression: xi = 56.5, exposure = (s/R)(cos xi sqrt(sin^2 xi + p^2 cos^2 xi) - p cos^2 xi).
    const auto c = puck_paper(table4, {-159.5 * MPa, 0.0});
    CHECK(c.angle_deg == doctest::Approx(56.5));
    CHECK(c.conjugate_angle_deg == doctest::Approx(-56.5));
    CHECK(c.exposure == doctest::Approx(159.5 / 164.2075).epsilon(1e-6));
    CHECK(puck_paper(table4, {-164.207545 * MPa, 0.0}).exposure == doctest::Approx(1.0).epsilon(1e-8));
    CHECK(puck_paper_envelope_tau23(table4, -164.2075 * MPa).value() < 0.1 * MPa);  // tau ~ sqrt(distance)
    CHECK_FALSE(puck_paper_envelope_tau23(table4, -164.21 * MPa).has_value());
    // As printed, uniaxial tension also gets the 56.5 degree plane: 87.39 MPa, far from Yt.
    const auto t = puck_paper(table4, {1.0 * MPa, 0.0});
    CHECK(t.angle_deg == doctest::Approx(56.5));
    CHECK(1.0 / t.exposure == doctest::Approx(87.388).epsilon(1e-4));
    // Pure shear: beta = -90 (limit from compression), planes 11.5 (theta+) and -101.5 = 78.5; 54.06 MPa.
    const auto s = puck_paper(table4, {0.0, 1.0 * MPa});
    CHECK(s.beta_deg == doctest::Approx(-90.0));
    CHECK(s.angle_deg == doctest::Approx(11.5));
    CHECK(s.conjugate_angle_deg == doctest::Approx(78.5));
    CHECK(puck_paper_envelope_tau23(table4, 0.0).value() == doctest::Approx(54.057 * MPa).epsilon(1e-4));
    // From the tension side the printed beta jumps to +90: 77.95 MPa.
    CHECK(puck_paper_envelope_tau23(table4, 1.0).value() == doctest::Approx(77.955 * MPa).epsilon(1e-4));
}

TEST_CASE("Puck paper variant: phi from p reproduces Puck's compression plane and Yc") {
    const double phi = puck_friction_angle_deg(0.22);
    CHECK(phi == doctest::Approx(std::asin(0.22 / 1.22) / deg));
    const auto r = puck_paper(table4, {-159.5 * MPa, 0.0}, {.friction_angle_deg = phi});
    CHECK(r.exposure == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(r.angle_deg == doctest::Approx(puck_compression_angle_deg(0.22)).epsilon(1e-9));
    CHECK(message_of([] { puck_friction_angle_deg(-0.1); }).find("p = -0.1") != std::string::npos);
}

TEST_CASE("Puck paper variant: conjugate planes tie, the search is never below it, homogeneous") {
    for (const auto ref : {BetaReference::printed, BetaReference::compressive}) {
        for (const auto& st : sample_states(40)) {
            CAPTURE(st.sigma22);
        CAPTURE(st.tau23);
            const auto r = puck_paper(table4, st, {.beta_reference = ref});
            const double other =
                puck_plane_exposure(table4, action_plane_stress(st, r.conjugate_angle_deg * deg));
            CHECK(other == doctest::Approx(r.exposure).epsilon(1e-12));
            CHECK(puck_search(table4, st).exposure >= r.exposure * (1.0 - 1e-12));
            CHECK(puck_paper(table4, {4.0 * st.sigma22, 4.0 * st.tau23}, {.beta_reference = ref}).exposure ==
                  doctest::Approx(4.0 * r.exposure));
            const auto m = puck_paper(table4, {st.sigma22, -st.tau23}, {.beta_reference = ref});
            CHECK(m.exposure == doctest::Approx(r.exposure));
        }
    }
}

TEST_CASE("Puck paper variant: the compressive beta reference is continuous at sigma22 = 0") {
    const PuckPaperOptions c{.beta_reference = BetaReference::compressive};
    const double at0 = puck_paper_envelope_tau23(table4, 0.0, c).value();
    CHECK(at0 == doctest::Approx(54.057 * MPa).epsilon(1e-4));
    CHECK(puck_paper_envelope_tau23(table4, 0.01 * MPa, c).value() == doctest::Approx(at0).epsilon(1e-3));
    CHECK(puck_paper_envelope_tau23(table4, -0.01 * MPa, c).value() == doctest::Approx(at0).epsilon(1e-3));
    // Uniaxial tension: the planes at 90 -+ 56.5 degrees from the compressive axis 3.
    const auto t = puck_paper(table4, {1.0 * MPa, 0.0}, c);
    CHECK(std::abs(t.angle_deg) == doctest::Approx(33.5));
}
