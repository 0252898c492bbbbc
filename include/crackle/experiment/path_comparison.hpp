#pragma once
// The loading paths compared at the same points (issue: "so that the three can be compared"):
// each proportional point of an envelope's stage 3 beside the path-A or path-B point whose ray it
// followed (envelope_sweep.hpp, proportional_cases_through). radius_ratio is the proportional
// point's distance from the origin of the stress plane over the other's: 1 when the path does
// not matter, > 1 when proportional loading reaches further out along the ray. Off the ray by
// the servo's error at most (held_tolerance), which ratio_at_peak shows.
//
//   auto rows = experiment::path_comparisons(points);
//   experiment::write_paths_csv(dir / "paths.csv", rows);
#include "crackle/experiment/envelope_table.hpp"

#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace crackle::experiment {

struct PathComparison {
    EnvelopePoint proportional, through;  // through: the path-A or path-B point of the same RVE
    double radius_ratio() const {
        return std::hypot(proportional.sigma22, proportional.tau23) / std::hypot(through.sigma22, through.tau23);
    }
    double ratio_at_peak() const { return proportional.tau23 / proportional.sigma22; }  // the target: proportional.target
};

// Every proportional point whose through_id names a point present (others are left out).
inline std::vector<PathComparison> path_comparisons(std::span<const EnvelopePoint> pts) {
    std::vector<PathComparison> out;
    for (const auto& p : pts) {
        if (p.path != BiaxialPath::proportional) continue;
        const auto id = through_id(p.id);
        for (const auto& q : pts)
            if (q.id == id && q.seed == p.seed) out.push_back({p, q});
    }
    return out;
}

inline void write_paths_csv(const std::filesystem::path& path, std::span<const PathComparison> rows) {
    using detail::csv_number;
    std::string out = "case,through,through_path,seed,ratio_target,ratio_at_peak,drive,sigma22_Pa,tau23_Pa,complete,"
                      "through_sigma22_Pa,through_tau23_Pa,through_strength_end,radius_ratio\n";
    for (const auto& r : rows) {
        const auto& p = r.proportional;
        const auto& q = r.through;
        out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.id, q.id, to_string(q.path), p.seed,
                           csv_number(p.target), csv_number(r.ratio_at_peak()), to_string(p.drive), csv_number(p.sigma22),
                           csv_number(p.tau23), p.complete ? 1 : 0, csv_number(q.sigma22), csv_number(q.tau23),
                           to_string(q.end), csv_number(r.radius_ratio()));
    }
    io::write_file_atomically(path, out);
}

}  // namespace crackle::experiment
