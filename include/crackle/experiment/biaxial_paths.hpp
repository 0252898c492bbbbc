#pragma once
// The paper's loading paths (5.1, Fig 17) as values for run_loading_path (biaxial.hpp); what
// each does and how its strength is read: biaxial_options.hpp. Every path ends with the same
// last load: a stage that brings its drive up and arms the drop rule ("ramp"), then one that
// runs to final failure, named after the path.
#include "crackle/experiment/biaxial_options.hpp"
#include "crackle/experiment/loading_path.hpp"

#include <string>
#include <utility>
#include <vector>

namespace crackle::experiment {

// The last load: `drive` from rest (with what it holds) to final failure, watching `watch`.
inline std::vector<PathStage> last_load(std::string name, PathStage ramp) {
    ramp.name = "ramp";
    ramp.new_load = true;
    ramp.until = Until::armed;
    PathStage to_failure{.name = std::move(name), .watch = ramp.watch, .until = Until::failure};
    return {std::move(ramp), std::move(to_failure)};
}

// C1: the edges pulled apart along x, the shear direction free.
inline LoadingPath tension_path() {
    return {.name = "tension", .stages = last_load("tension", {.drive = Drive::edge_normal})};
}

// C2: the edges sheared along y; their normal servoed to sigma22 = 0 (pure) or fixed.
inline LoadingPath shear_path(bool pure = true) {
    const PathStage shear{.drive = Drive::edge_shear, .edge_normal = pure ? EdgeNormal::zero_stress : EdgeNormal::fixed,
                          .watch = {.on = Watch::On::edge_shear}};
    return {.name = "shear", .stages = last_load("shear", shear), .max_strain = 0.08};
}

// C3: two frictionless platens along x at the loading speed.
inline LoadingPath compression_path() {
    return {.name = "compression", .platens = PlatensOnX::constant_speed,
            .stages = last_load("compression", {.drive = Drive::platens, .watch = {.on = Watch::On::platens}}),
            .max_strain = 0.06};
}

// Path A: shear (normal fixed, as C2 with fixed edges) to tau23 = tau, each edge particle's
// shear force held from then on, and the edges pulled apart to failure. The shear stage gives
// up at C2's strain cap. Held forces fling the freed edge discs once the RVE has parted: the
// last stage stops at the first record below the drop.
inline LoadingPath path_a(double tau) {
    LoadingPath p{.name = "path_a", .held = {Held::What::tau23, tau}, .target = tau, .post_peak_records = 1};
    p.stages.push_back({.name = "shear", .drive = Drive::edge_shear, .edge_normal = EdgeNormal::fixed,
                        .watch = {.on = Watch::On::edge_shear}, .until = Until::stress, .target = tau,
                        .strain_cap = shear_path().max_strain});
    for (auto& s : last_load("path_a", {.drive = Drive::edge_normal, .hold_shear_force = true})) p.stages.push_back(s);
    return p;
}

// Path B: servo platens along x to sigma22 = -sigma and held there, then the edges sheared with
// their normal free (the platens carry the edge couple). Reaching the strain cap still standing
// is a strength (a lower bound).
inline LoadingPath path_b(double sigma) {
    LoadingPath p{.name = "path_b", .platens = PlatensOnX::servo, .platen_target = sigma,
                  .held = {Held::What::compression, sigma}, .strain_cap_is_strength = true, .target = sigma};
    p.stages.push_back({.name = "compress", .watch = {.on = Watch::On::platens}, .until = Until::stress, .target = sigma});
    for (auto& s : last_load("path_b", {.drive = Drive::edge_shear, .watch = {.on = Watch::On::edge_shear}}))
        p.stages.push_back(s);
    return p;
}

// Proportional loading on the ray tau23 = |ratio| x |sigma22| (ratio < 0: the compression side),
// one stress driven and a servo making the other follow (ProportionalDrive).
inline LoadingPath proportional_path(double ratio, ProportionalDrive drive) {
    const bool shear_driven = resolved_drive(drive, ratio) == ProportionalDrive::shear;
    const double sign = ratio < 0.0 ? -1.0 : 1.0;
    const PathStage ramp = shear_driven ? PathStage{.drive = Drive::edge_shear, .ray = RayServo::normal_follows,
                                                    .watch = {.on = Watch::On::edge_shear}}
                                        : PathStage{.drive = Drive::edge_normal, .ray = RayServo::shear_follows,
                                                    .watch = {.on = Watch::On::edge_normal, .sign = sign}};
    return {.name = "proportional", .ratio = ratio, .stages = last_load("proportional", ramp),
            .held = {Held::What::ratio, std::abs(ratio)}, .strain_cap_is_strength = shear_driven, .target = ratio};
}

// The path a BiaxialTest names.
inline LoadingPath biaxial_path(const BiaxialTest& t) {
    switch (t.path) {
        case BiaxialPath::tension: return tension_path();
        case BiaxialPath::shear: return shear_path(t.pure_shear);
        case BiaxialPath::compression: return compression_path();
        case BiaxialPath::path_a: return path_a(t.target);
        case BiaxialPath::path_b: return path_b(t.target);
        case BiaxialPath::proportional: return proportional_path(t.target, t.proportional_drive);
    }
    throw InvalidArgument("biaxial_path: unknown path");
}

}  // namespace crackle::experiment
