// Transverse shear of a fibre RVE to final failure (paper 4.3, Figs 13-14, 16): the particles of
// the left and right edges driven tangentially (along y) in opposite directions at constant
// velocity, their x servoed to keep sigma22 at 0 (pure shear; --fixed-normal: x fixed, the
// paper's boundary, which confines the band's dilatancy; free x lets the block rotate rigidly),
// top and bottom free; sigma22 is the curve's sigma22_Pa column; the curve
// to 20 % below the peak, strength, strain at peak, failure strain, G, damage maps at the paper's
// 0.87 / 1.51 / 2.13 % and the damage counts along the curve (examples/support/transverse.hpp
// lists the files). Exits 2 when final failure was not reached.
//
//   transverse_shear --size-um 63 --seed 1 --out out/shear1
//
// G of a square RVE with free top and bottom reads low by O(width / height), and a bonded disc
// packing is softer in tension than in compression: docs/rve_experiments.md quantifies both.
#include "support/transverse.hpp"

int main(int argc, char** argv) {
    CLI::App app{"Transverse shear of a fibre RVE to final failure (paper 4.3)", "transverse_shear"};
    examples::TransverseCli o{.common = {.out = "out/transverse_shear"}};
    o.test.kind = crackle::experiment::TransverseKind::shear;
    o.test.maps_at = {0.0087, 0.0151, 0.0213};
    examples::add_transverse_options(app, o);
    bool fixed_normal = false;
    app.add_flag("--fixed-normal", fixed_normal,
                 "hold the edges' x fixed (the paper's boundary: sigma22 builds up) instead of servoing sigma22 to 0");
    return examples::run_main(argc, argv, app, [&] {
        o.test.pure_shear = !fixed_normal;
        examples::run_transverse(app, o);
    });
}
