#pragma once
// The two stages of a failure-envelope experiment as sweeps over one folder (sweep/run.hpp):
// stage 1 runs every RVE's C1, C2, C3; when all finished, stage 2 is the same sweep with each
// RVE's intermediate points (envelope_plan.hpp) placed from its own stage-1 strengths, so the
// uniaxial cases are skipped there (and every finished case on a rerun: resumable). With
// plan.compare_paths, stage 3 adds a proportional case along the ray through each complete
// path-A and path-B point (proportional_cases_through), once stage 2 finished. A case's
// summary.json carries its EnvelopePoint (envelope_table.hpp). Under mpirun every rank calls
// this alike; only rank 0 should write the driver's own files (sweep::is_lead_process, sweep/folder.hpp).
//
//   auto env = experiment::run_envelope_sweep(dir, {1}, plan, [&](const EnvelopeCase& c) { return args; }, opt);
//   env.points, env.problems (failed cases, missing strengths), env.cases
#include "crackle/core/error.hpp"
#include "crackle/experiment/envelope_plan.hpp"
#include "crackle/experiment/envelope_table.hpp"
#include "crackle/sweep/folder.hpp"
#include "crackle/sweep/sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <span>
#include <functional>
#include <string>
#include <vector>

namespace crackle::experiment {

struct EnvelopeSweep {
    std::vector<EnvelopePoint> points;  // of the finished cases, in the sweep's order
    std::vector<std::string> problems;  // empty when every case finished and reached its target
    std::size_t cases = 0;              // cases in the last sweep run
    std::string interrupted;            // why the sweep stopped early (sweep::Report::interrupted)
};

namespace detail {
// A failed case's problem names what its log says last (the case's own error), not only how
// it ended. An interrupted sweep's reason comes first.
inline void collect(const sweep::Report& rep, EnvelopeSweep& out) {
    out.points.clear();
    out.cases = rep.cases.size();
    if (!rep.interrupted.empty()) out.problems.push_back(rep.interrupted), out.interrupted = rep.interrupted;
    for (const auto& c : rep.cases)
        if (c.state == sweep::CaseState::failed) {
            const auto why = sweep::failure_reason(c, 1);
            out.problems.push_back(fmt::format("case {} failed: {}{}", c.id, c.error, why.empty() ? "" : ": " + why.back()));
        } else {
            out.points.push_back(envelope_point_from_summary(c.id, c.summary));
        }
}
}  // namespace detail

// Stage 3 of a plan with compare_paths: for each complete path-A or path-B point of RVE #seed, a
// proportional case on the ray through it (target tau23 / sigma22, negative on the compression
// side), id proportional_id (s1_A0.3 -> s1_PA0.3). A point at its strain cap (a lower bound) is
// a point of its ray all the same.
inline std::vector<EnvelopeCase> proportional_cases_through(std::span<const EnvelopePoint> pts, std::uint64_t seed) {
    std::vector<EnvelopeCase> out;
    for (const auto& p : pts) {
        if (p.seed != seed || !p.complete || (p.path != BiaxialPath::path_a && p.path != BiaxialPath::path_b)) continue;
        if (!(std::isfinite(p.sigma22) && std::isfinite(p.tau23) && p.sigma22 != 0.0 && p.tau23 > 0.0))
            throw InvalidArgument(fmt::format("envelope case '{}': no ray through sigma22 {} Pa, tau23 {} Pa", p.id,
                                              p.sigma22, p.tau23));
        out.push_back({proportional_id(p.id), BiaxialPath::proportional, p.tau23 / p.sigma22, p.fraction, 3, seed});
    }
    return out;
}

// `args(c)`: the arguments of case c's run of this program (with "{out}"; see sweep::self_case).
inline EnvelopeSweep run_envelope_sweep(const std::filesystem::path& dir, const std::vector<std::uint64_t>& seeds,
                                        const EnvelopePlan& plan,
                                        const std::function<std::vector<std::string>(const EnvelopeCase&)>& args,
                                        const sweep::Options& opt) {
    validate(plan);
    sweep::Sweep first{dir}, all{dir};
    for (auto k : seeds)
        for (const auto& c : uniaxial_cases(k)) first.add(sweep::self_case(c.id, args(c))), all.add(sweep::self_case(c.id, args(c)));
    EnvelopeSweep out;
    detail::collect(sweep::run(first, opt), out);
    if (!out.problems.empty()) return out;  // no strengths to place stage 2 from
    for (auto k : seeds)
        for (const auto& c : intermediate_cases(plan, uniaxial_strengths(out.points, 0.22, k), k))
            all.add(sweep::self_case(c.id, args(c)));
    detail::collect(sweep::run(all, opt), out);
    if (!plan.compare_paths || !out.problems.empty()) return out;
    const auto second = out.points;
    for (auto k : seeds)
        for (const auto& c : proportional_cases_through(second, k)) all.add(sweep::self_case(c.id, args(c)));
    detail::collect(sweep::run(all, opt), out);
    return out;
}

}  // namespace crackle::experiment
