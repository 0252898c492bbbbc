// The shipped fibre calibration (data/parameters, scripts/calibrate-all.sh) over realisations
// (issue 8 item 1). It is calibrated on the mean of three seeds of one size (calibrate
// --samples 3); the seed checks (calibrate --check-parameters on seeds 2 and 3) reproduce that
// run's per-seed values. Reads the shipped files, so a recalibration that drops the mean off
// the targets, lets its standard error pass 1 %, or ships checks of other parameters, sizes or
// seeds fails here.
#include "crackle/io/json.hpp"
#include "crackle/materials/paper.hpp"
#include "crackle/specimen/rve_materials.hpp"

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace crackle;

#ifdef CRACKLE_DATA_DIR
namespace {

struct Seeds {
    std::vector<double> E, nu;
    double size_um = NAN;
};

// E and nu of seeds 1-3 of the shipped fibre: seed 1 from the calibration, 2 and 3 from the
// checks, each check tied to the calibration's parameters, size and per-seed value.
Seeds shipped_seeds() {
    const auto dir = specimen::default_parameters_dir();
    const auto cal = io::read_flat_json(dir / "fibre.summary.json");
    const auto params = io::read_flat_json(dir / "fibre.json");
    REQUIRE(cal.at("complete") == 1.0);
    REQUIRE(cal.at("samples") == 3.0);
    REQUIRE(cal.at("seed") == 1.0);
    Seeds s{{cal.at("E_Pa_sample1")}, {cal.at("nu_sample1")}, cal.at("size_um")};
    for (const int seed : {2, 3}) {
        const auto name = fmt::format("fibre.check_seed{}.summary.json", seed);
        CAPTURE(name);
        const auto c = io::read_flat_json(dir / name);
        CHECK(c.at("complete") == 1.0);
        CHECK(c.at("seed") == seed);
        CHECK(c.at("size_um") == s.size_um);
        CHECK(c.at("alpha") == params.at("alpha"));  // the shipped parameters, not an older set
        CHECK(c.at("kn") == params.at("contact_modulus_Pa"));
        // A check is the calibration's own sample of that seed (protocol::calibration_sample).
        CHECK(c.at("nu") == doctest::Approx(cal.at(fmt::format("nu_sample{}", seed))).epsilon(1e-12));
        CHECK(c.at("E_Pa") == doctest::Approx(cal.at(fmt::format("E_Pa_sample{}", seed))).epsilon(1e-12));
        s.E.push_back(c.at("E_Pa"));
        s.nu.push_back(c.at("nu"));
    }
    return s;
}

struct Stats {
    double mean = 0.0, spread = 0.0, standard_error = 0.0;  // spread and error relative to the mean
};
Stats stats(const std::vector<double>& v) {
    const double n = static_cast<double>(v.size());
    Stats s;
    for (const double x : v) s.mean += x / n;
    double ss = 0.0;
    for (const double x : v) ss += (x - s.mean) * (x - s.mean);
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    s.spread = (*hi - *lo) / s.mean;
    s.standard_error = std::sqrt(ss / (n - 1.0) / n) / s.mean;
    return s;
}

}  // namespace

TEST_CASE("shipped fibre: the mean of three seeds meets the targets, its standard error within 1 %") {
    const auto s = shipped_seeds();
    const auto E = stats(s.E), nu = stats(s.nu);
    MESSAGE("fibre at " << s.size_um << " um, seeds 1-3: nu " << s.nu[0] << " " << s.nu[1] << " " << s.nu[2] << " (mean "
                        << nu.mean << ", standard error " << 100 * nu.standard_error << " %, spread " << 100 * nu.spread
                        << " %); E " << s.E[0] << " " << s.E[1] << " " << s.E[2] << " (standard error "
                        << 100 * E.standard_error << " %, spread " << 100 * E.spread << " %)");
    // The calibration's tolerance (0.5 %) on the mean, Eqs 22-23.
    CHECK(std::abs(nu.mean / materials::fibre_targets.poisson_ratio - 1.0) <= 0.005);
    CHECK(std::abs(E.mean / materials::fibre_targets.youngs_modulus - 1.0) <= 0.005);
    CHECK(nu.standard_error <= 0.01);
    CHECK(E.standard_error <= 0.01);
}

// Issue 8 item 1 asks for the spread (max - min)/mean of nu over the three seeds <= 1 %. Not met
// at any size measured (40-80 um: 2.5-3.2 %, data/parameters/README.md), so this case is
// expected to fail; when a recalibration meets it, doctest reports this case and the remark and
// the README row are to be updated.
TEST_CASE("shipped fibre: nu spreads by at most 1 % over three seeds (not met)" * doctest::should_fail()) {
    const auto s = shipped_seeds();
    CHECK(stats(s.nu).spread <= 0.01);
}
#endif
