#pragma once
// The packing walls of an RVE (make_rve keeps them) taken away before a test owns the boundary
// (the transverse tests, the loading paths): they back away slowly until they touch nothing
// (dropping their locked-in stress at once is a shock that breaks interfaces), are removed, and
// the RVE is relaxed to rest. The report (experiment/start_state.hpp's Preparation): walls
// removed, release steps, relaxation steps, damage events; warnings for an RVE not at rest and
// for damage during the release. Walls that still touch after 10 x relax_max_steps: an error.
#include "crackle/core/error.hpp"
#include "crackle/experiment/start_state.hpp"
#include "crackle/specimen/radius_expansion.hpp"

#include <fmt/format.h>

#include <string>

namespace crackle::experiment {

struct WallRelease {
    double speed = 0.0;        // m/s of each wall, outwards
    double per_transit = 0.0;  // the rate it came from, for the message
    double relax_ratio = 1e-3;
    long relax_max_steps = 20000;
};

template <class M>
Preparation release_packing_walls(M& model, const WallRelease& opt, const std::string& label) {
    Preparation out;
    const std::size_t walls = model.walls().size(), events0 = model.events().size();
    long release_steps = 0, relax_steps = 0;
    if (walls > 0) {
        model.use_critical_fraction(0.8);
        for (std::size_t k = 0; k < model.walls().size(); ++k)
            model.wall(k).velocity = -opt.speed * model.walls()[k].normal;
        auto touching = [&] {
            for (const auto& w : model.walls())
                if (w.contacts > 0) return true;
            return false;
        };
        model.compute_forces();
        while (touching() && release_steps < opt.relax_max_steps * 10) model.step(), ++release_steps;
        if (touching())
            throw InvalidArgument(fmt::format("{}: the packing walls still touch the RVE after {} release steps; raise "
                                              "release_per_transit (now {})", label, release_steps,
                                              opt.per_transit));
        while (!model.walls().empty()) model.remove_wall(model.walls().size() - 1);
        double ratio = 0.0;
        relax_steps = specimen::cycle_until(model, opt.relax_ratio, opt.relax_max_steps, 100, &ratio);
        if (!(ratio < opt.relax_ratio))
            out.warnings.push_back(fmt::format("[{}] after removing the {} packing walls the RVE was not at rest within "
                                               "{} steps (unbalanced-force ratio {:.3g} > {:.3g})",
                                               label, walls, opt.relax_max_steps, ratio, opt.relax_ratio));
    }
    const std::size_t events = model.events().size() - events0;
    if (events > 0)
        out.warnings.push_back(fmt::format("[{}] {} damage events while the packing walls were released (locked-in "
                                           "packing stress); they are not counted in the test", label, events));
    out.walls = walls, out.release_steps = release_steps, out.relax_steps = relax_steps, out.events = events;
    return out;
}

}  // namespace crackle::experiment
