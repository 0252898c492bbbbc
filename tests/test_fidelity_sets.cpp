// The named readings of the paper shipped as parameter folders (docs/fidelity.md), pinned on
// 30 um RVE #1 at the quick envelope's settings (2e-4 strain per transit, dt 2 with density
// scaling: fast, not rate-converged; the converged 63 um numbers are in docs/fidelity.md). A
// change to a reading's files, to the interface law or to the runner that moves these numbers
// by more than 1 % fails here; the default set runs beside it, so the reading is shown to act.
#include "crackle/experiment/biaxial.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>

#include <array>

using namespace crackle;
using namespace crackle::specimen;
using experiment::BiaxialPath;

namespace {

struct Strengths {
    double yt, st, yc;  // MPa
};

Strengths quick_strengths(const RveMaterials& mat) {
    RveSpec spec;
    spec.box = 30e-6;
    spec.seed = 1;
    spec.bonding.installed.target = 1e6;
    with_materials(spec, mat);
    const Rve rve = make_rve(spec);
    std::array<double, 3> s{};
    const BiaxialPath paths[] = {BiaxialPath::tension, BiaxialPath::shear, BiaxialPath::compression};
    for (int k = 0; k < 3; ++k) {
        RveModel m = rve.model;
        const auto r = experiment::run_biaxial_test(m, {.path = paths[k], .strain_per_transit = 2e-4, .dt_factor = 2.0});
        CHECK(r.complete);
        s[k] = r.strength * 1e-6;
    }
    MESSAGE("Y_T " << s[0] << ", S_T " << s[1] << ", Y_C " << s[2] << " MPa");
    return {s[0], s[1], s[2]};
}

doctest::Approx within(double x, double rel) { return doctest::Approx(x).epsilon(rel); }

}  // namespace

TEST_CASE("plastic_interface: the reading closest to the paper's Table 4, pinned at 30 um") {
    const auto plastic = quick_strengths(rve_materials_from(default_parameters_dir() / "plastic_interface"));
    CHECK(plastic.yt == within(34.199, 0.01));
    CHECK(plastic.st == within(27.174, 0.01));
    CHECK(plastic.yc == within(196.25, 0.01));
    // The default reading on the same RVE at the same settings.
    const auto faithful = quick_strengths(shipped_rve_materials());
    CHECK(faithful.yt == within(14.576, 0.01));
    CHECK(faithful.yc == within(143.10, 0.01));
    CHECK(plastic.yt > 2.0 * faithful.yt);
}
