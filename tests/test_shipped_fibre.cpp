// The shipped fibre calibration (data/parameters, scripts/calibrate-all.sh) is converged over
// realisations (issue 8 item 1): its parameters, probed on the samples of seeds 2 and 3 of the
// calibration's size, give nu within 1 % of each other and of the calibration's seed. Reads the
// shipped files, so a recalibration on a sample too small to converge fails here.
#include "crackle/io/json.hpp"
#include "crackle/materials/paper.hpp"
#include "crackle/specimen/rve_materials.hpp"

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace crackle;

#ifdef CRACKLE_DATA_DIR
TEST_CASE("shipped fibre: E and nu over three seeds, nu spread within 1 %") {
    const auto dir = specimen::default_parameters_dir();
    const auto cal = io::read_flat_json(dir / "fibre.summary.json");
    const auto params = io::read_flat_json(dir / "fibre.json");
    const double E_t = materials::fibre_targets.youngs_modulus, nu_t = materials::fibre_targets.poisson_ratio;
    REQUIRE(cal.at("complete") == 1.0);
    std::vector<double> nu{cal.at("nu")}, E{cal.at("E_Pa")}, seeds{cal.at("seed")};
    for (const int seed : {2, 3}) {
        const auto name = fmt::format("fibre.check_seed{}.summary.json", seed);
        CAPTURE(name);
        const auto c = io::read_flat_json(dir / name);
        CHECK(c.at("complete") == 1.0);
        CHECK(c.at("seed") == seed);
        CHECK(c.at("size_um") == cal.at("size_um"));  // the same sample size as the calibration
        CHECK(c.at("alpha") == params.at("alpha"));   // the shipped parameters, not an older set
        CHECK(c.at("kn") == params.at("contact_modulus_Pa"));
        nu.push_back(c.at("nu"));
        E.push_back(c.at("E_Pa"));
        seeds.push_back(c.at("seed"));
    }
    CHECK(std::find(seeds.begin() + 1, seeds.end(), seeds.front()) == seeds.end());  // three realisations
    const auto spread = [](const std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        double mean = 0.0;
        for (const double x : v) mean += x / static_cast<double>(v.size());
        return (*hi - *lo) / mean;
    };
    MESSAGE("fibre at " << cal.at("size_um") << " um: nu " << nu[0] << " " << nu[1] << " " << nu[2] << " (spread "
                        << 100 * spread(nu) << " %), E " << E[0] << " " << E[1] << " " << E[2] << " (spread "
                        << 100 * spread(E) << " %)");
    CHECK(spread(nu) <= 0.01);
    // The targets (Eqs 22-23): the calibrated seed within the calibration's 0.5 %, every seed
    // within 2 % (E spreads a little more than nu over realisations).
    CHECK(std::abs(nu[0] / nu_t - 1.0) <= 0.005);
    CHECK(std::abs(E[0] / E_t - 1.0) <= 0.005);
    for (std::size_t k = 0; k < nu.size(); ++k) {
        CAPTURE(k);
        CHECK(std::abs(nu[k] / nu_t - 1.0) <= 0.02);
        CHECK(std::abs(E[k] / E_t - 1.0) <= 0.02);
    }
}
#endif
