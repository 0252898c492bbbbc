// Transverse compression of a fibre RVE to final failure (paper 4.2, Figs 10-12, 15): two
// frictionless platens along y, lateral sides free; the curve to 20 % below the peak, strength,
// strain at peak, failure strain, E and nu, damage maps at the paper's 0.7 / 1.3 / 1.7 % and the
// damage counts along the curve (examples/support/transverse.hpp lists the files). Exits 2 when
// final failure was not reached.
//
//   transverse_compression --size-um 63 --seed 1 --out out/compression1
//   transverse_compression --size-um 25 --maps-at 0.005 --maps-at 0.01 --out out/c25
//
// Loading: 1.11e-5 strain per wave transit at 0.8 x the critical step on true masses by default,
// within 2 % of 3x slower at half the step at 30 and 63 um (docs/rve_experiments.md, "Rate and step convergence").
#include "support/transverse.hpp"

int main(int argc, char** argv) {
    CLI::App app{"Transverse compression of a fibre RVE to final failure (paper 4.2)", "transverse_compression"};
    examples::TransverseCli o{.common = {.out = "out/transverse_compression"}};
    o.test.kind = crackle::experiment::TransverseKind::compression;
    o.test.maps_at = {0.007, 0.013, 0.017};
    examples::add_transverse_options(app, o);
    return examples::run_main(argc, argv, app, [&] { examples::run_transverse(app, o); });
}
