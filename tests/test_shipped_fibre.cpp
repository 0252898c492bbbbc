// The shipped fibre calibration (data/parameters, scripts/calibrate-all.sh) over realisations
// (the fibre's nu spread, data/parameters/README.md). It is calibrated on the mean of three seeds of one size (calibrate
// --samples 3); the seed checks (calibrate --check-parameters on seeds 2 and 3) reproduce that
// run's per-seed values. Reads the shipped files, so a recalibration that drops the mean off
// the targets, lets its spread pass 1 %, or ships checks of other parameters, sizes, seeds or
// bond gaps fails here. The same for the set bonded at 0.01 r (data/parameters/gap0.01, the
// former default), whose nu spread is not met.
#include "crackle/io/json.hpp"
#include "crackle/materials/paper.hpp"
#include "crackle/specimen/rve_materials.hpp"

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace crackle;

#ifdef CRACKLE_DATA_DIR
namespace {

struct Seeds {
    std::vector<double> E, nu, nu_projected;  // nu_projected: empty for summaries from before it
    double size_um = NAN, gap_ratio = NAN;
};

// E and nu of seeds 1-3 of the fibre in `dir`: seed 1 from the calibration, 2 and 3 from the
// checks, each check tied to the calibration's parameters, size, bond gap and per-seed value.
Seeds seeds_of(const std::filesystem::path& dir) {
    const auto cal = io::read_flat_json(dir / "fibre.summary.json");
    const auto params = io::read_flat_json(dir / "fibre.json");
    REQUIRE(cal.at("complete") == 1.0);
    REQUIRE(cal.at("samples") == 3.0);
    REQUIRE(cal.at("seed") == 1.0);
    Seeds s{{cal.at("E_Pa_sample1")}, {cal.at("nu_sample1")}, {}, cal.at("size_um"),
            cal.contains("gap_ratio") ? cal.at("gap_ratio") : specimen::legacy_bond_gap_ratio};
    const bool projected = cal.contains("nu_projected_sample1");
    if (projected) s.nu_projected.push_back(cal.at("nu_projected_sample1"));
    for (const int seed : {2, 3}) {
        const auto name = fmt::format("fibre.check_seed{}.summary.json", seed);
        CAPTURE(name);
        const auto c = io::read_flat_json(dir / name);
        CHECK(c.at("complete") == 1.0);
        CHECK(c.at("seed") == seed);
        CHECK(c.at("size_um") == s.size_um);
        CHECK(c.at("alpha") == params.at("alpha"));  // the calibrated parameters, not an older set
        CHECK(c.at("kn") == params.at("contact_modulus_Pa"));
        CHECK((c.contains("gap_ratio") ? c.at("gap_ratio") : specimen::legacy_bond_gap_ratio) == s.gap_ratio);
        // A check is the calibration's own sample of that seed (protocol::calibration_sample).
        CHECK(c.at("nu") == doctest::Approx(cal.at(fmt::format("nu_sample{}", seed))).epsilon(1e-12));
        CHECK(c.at("E_Pa") == doctest::Approx(cal.at(fmt::format("E_Pa_sample{}", seed))).epsilon(1e-12));
        s.E.push_back(c.at("E_Pa"));
        s.nu.push_back(c.at("nu"));
        if (projected) s.nu_projected.push_back(c.at("nu_projected"));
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

// Bonded at 0.05 r (data/parameters/README.md): the bond network no longer follows the packing's
// locked-in stress, and the nu of the isotropic projection (C66 counted, blind to which axis is
// stiffer) spreads by at most 1 % over seeds 1-3, the fibre's nu spread target. The calibration's own
// nu, C12 over the mean of C11 and C22, still reads each sample's anisotropy (2.8 % here).
TEST_CASE("shipped fibre: the mean meets the targets, the projected nu spreads by at most 1 % over three seeds") {
    const auto dir = specimen::default_parameters_dir();
    const auto s = seeds_of(dir);
    CHECK(s.gap_ratio == 0.05);
    CHECK(specimen::read_bond_gap_ratio(dir / "fibre.json") == 0.05);
    CHECK(specimen::rve_materials_from(dir).bond_gap_ratio == 0.05);  // the matrix was bonded alike
    REQUIRE(s.nu_projected.size() == 3);
    const auto E = stats(s.E), nu = stats(s.nu), projected = stats(s.nu_projected);
    MESSAGE("fibre at " << s.size_um << " um, seeds 1-3: nu " << s.nu[0] << " " << s.nu[1] << " " << s.nu[2]
                        << " (spread " << 100 * nu.spread << " %), projected nu " << s.nu_projected[0] << " "
                        << s.nu_projected[1] << " " << s.nu_projected[2] << " (spread " << 100 * projected.spread
                        << " %), E spread " << 100 * E.spread << " %");
    // The calibration's tolerance (0.5 %) on the mean, Eqs 22-23.
    CHECK(std::abs(nu.mean / materials::fibre_targets.poisson_ratio - 1.0) <= 0.005);
    CHECK(std::abs(E.mean / materials::fibre_targets.youngs_modulus - 1.0) <= 0.005);
    CHECK(projected.spread <= 0.01);
    CHECK(std::abs(projected.mean / materials::fibre_targets.poisson_ratio - 1.0) <= 0.005);
    CHECK(E.spread <= 0.02);
    CHECK(nu.standard_error <= 0.01);
    CHECK(E.standard_error <= 0.01);
}

// The set bonded at 0.01 r: its mean meets the targets with a standard error within 1 %, but nu
// spreads 2.6 % over seeds 1-3 (2.5-3.7 % at 40-80 um, data/parameters/README.md), so the second
// case is expected to fail; the summaries predate the projected nu.
TEST_CASE("fibre at a 0.01 r bond gap: the mean of three seeds meets the targets, its standard error within 1 %") {
    const auto dir = specimen::default_parameters_dir() / "gap0.01";
    const auto s = seeds_of(dir);
    CHECK(s.gap_ratio == specimen::legacy_bond_gap_ratio);
    CHECK(!specimen::read_bond_gap_ratio(dir / "fibre.json").has_value());  // made before the key: 0.01
    const auto E = stats(s.E), nu = stats(s.nu);
    MESSAGE("gap 0.01, " << s.size_um << " um seeds 1-3: nu " << s.nu[0] << " " << s.nu[1] << " " << s.nu[2] << " (mean "
                         << nu.mean << ", standard error " << 100 * nu.standard_error << " %, spread "
                         << 100 * nu.spread << " %); E standard error " << 100 * E.standard_error << " %");
    CHECK(std::abs(nu.mean / materials::fibre_targets.poisson_ratio - 1.0) <= 0.005);
    CHECK(std::abs(E.mean / materials::fibre_targets.youngs_modulus - 1.0) <= 0.005);
    CHECK(nu.standard_error <= 0.01);
    CHECK(E.standard_error <= 0.01);
}

TEST_CASE("fibre at a 0.01 r bond gap: nu spreads by at most 1 % over three seeds (not met)" * doctest::should_fail()) {
    CHECK(stats(seeds_of(specimen::default_parameters_dir() / "gap0.01").nu).spread <= 0.01);
}
#endif
