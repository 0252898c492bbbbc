#pragma once
// One case of a failure-envelope experiment on a fibre RVE, and the files of the whole envelope.
//
//   auto run = experiment::run_envelope_case(rve, c, test, dir);   // dir/curve.csv, dir/damage.svg
//   run.point.to_summary(json);
//   experiment::write_envelope_files(dir, points, strengths, "RVE #1");
//
// Case files: curve.csv (the record table as it is written, sigma22_Pa and tau23_Pa on every
// record) and damage.svg/png (the events since loading began, on the RVE as it ended).
// Envelope files: envelope.csv, criteria.csv, envelope.svg, debonds.svg, matrix_cracks.svg
// (each SVG with a PNG where a converter is installed), and paths.csv when proportional points
// run through path-A / path-B points (path_comparison.hpp).
#include "crackle/damage.hpp"
#include "crackle/experiment/biaxial.hpp"
#include "crackle/experiment/envelope_plot.hpp"
#include "crackle/experiment/envelope_sweep.hpp"
#include "crackle/experiment/path_comparison.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/png.hpp"
#include "crackle/specimen/rve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <span>
#include <string>

namespace crackle::experiment {

struct EnvelopeCaseRun {
    BiaxialResult result;
    EnvelopePoint point;
    DamageMapFiles map;
};

// Runs case `c` with the loading settings of `test` (its path, target, label and csv are the
// case's) on `rve`, writing the case files into `dir`. With test.checkpoint set, a stop request
// returns an interrupted result, without point or map.
inline EnvelopeCaseRun run_envelope_case(specimen::Rve& rve, const EnvelopeCase& c, BiaxialTest test,
                                         const std::filesystem::path& dir) {
    test.path = c.path;
    test.target = c.target;
    test.label = c.id;
    test.csv = dir / "curve.csv";
    const std::size_t before = rve.model.events().size();
    EnvelopeCaseRun run;
    run.result = run_biaxial_test(rve.model, test);
    if (run.result.interrupted) return run;  // no point yet: its checkpoint continues it
    run.point = envelope_point(c, run.result);
    const auto& ev = rve.model.events().events();
    const std::size_t from = std::min(ev.size(), before + run.result.release_events);  // loading's own events
    io::SvgOptions o;
    o.width_px = 900;
    o.title = fmt::format("{} ({}): sigma22 {:.1f} MPa, tau23 {:.1f} MPa", c.id, to_string(c.path),
                          run.point.sigma22 * 1e-6, run.point.tau23 * 1e-6);
    run.map = write_damage_map(dir / "damage.svg", rve.model, std::span(ev.data() + from, ev.size() - from),
                               specimen::current_fibre_outlines(rve), all_steps, o);
    return run;
}

// The case's summary.json: its point, run facts, and "complete" (with the reasons when false).
inline io::JsonSummary envelope_case_summary(const EnvelopeCaseRun& run) {
    const auto& r = run.result;
    io::JsonSummary js;
    run.point.to_summary(js);
    js.set("particles", r.particles).set("steps", r.steps).set("release_events", r.release_events);
    js.set("strength_records_Pa", r.record_strength);  // the largest record (strength_Pa is the per-step peak)
    js.set("held_worst_relative", r.held.worst_relative()).set("held_error_at_peak", r.held_error_at_peak);
    js.set("interface_yields", r.at_end.interface_yields());
    js.set("wall_s", r.wall_seconds).set("complete", r.complete);
    std::string why;
    for (const auto& w : r.warnings) why += (why.empty() ? "" : "; ") + w;
    if (!r.complete) js.set("failure", why);
    return js;
}

namespace detail {
inline void write_svg_and_png(const std::filesystem::path& svg, const std::string& text) {
    io::write_file_atomically(svg, text);
    auto png = svg;
    io::svg_to_png(svg, png.replace_extension(".png"));
}
}  // namespace detail

// The envelope's tables and pictures from its points and the strengths the criteria use.
inline void write_envelope_files(const std::filesystem::path& dir, std::span<const EnvelopePoint> pts,
                                 const criteria::Strengths& s, const std::string& title, int criteria_points = 201) {
    write_envelope_csv(dir / "envelope.csv", pts, s);
    const auto rows = criteria_table(s, criteria_points);
    write_criteria_csv(dir / "criteria.csv", rows);
    const std::string heading = fmt::format("{}: Yt {:.1f}, St {:.1f}, Yc {:.1f} MPa, p {:g}", title, s.Yt * 1e-6,
                                            s.St * 1e-6, s.Yc * 1e-6, s.p);
    detail::write_svg_and_png(dir / "envelope.svg", envelope_plot(pts, rows, heading).svg());
    detail::write_svg_and_png(dir / "debonds.svg",
                              bar_chart_svg(title + ": fibre/matrix debonds per case (Fig 21)", "debonds",
                                            damage_bars(pts, [](const EnvelopePoint& p) { return p.debonds; }), "#d55e00"));
    detail::write_svg_and_png(dir / "matrix_cracks.svg",
                              bar_chart_svg(title + ": matrix cracks per case (Fig 22)", "matrix cracks",
                                            damage_bars(pts, [](const EnvelopePoint& p) { return p.matrix_cracks; }), "#333333"));
    if (const auto paths = path_comparisons(pts); !paths.empty()) write_paths_csv(dir / "paths.csv", paths);
}

// The driver's summary of a finished sweep, after the `js` it is given (the run's settings):
// cases, points, Yt/Yc/St (and, on the lead process, the envelope files titled `title`),
// wall_s, complete, problem_N. Missing uniaxial strengths are a problem, not an exception.
inline io::JsonSummary envelope_summary(const std::filesystem::path& dir, EnvelopeSweep& env, io::JsonSummary js,
                                        const std::string& title, double wall_seconds) {
    auto& [pts, problems, cases, interrupted] = env;
    js.set("cases", cases).set("points", pts.size());
    if (std::any_of(pts.begin(), pts.end(), [](const EnvelopePoint& p) { return p.uniaxial(); })) try {
            const auto st = uniaxial_strengths(pts);
            js.set("Yt_Pa", st.Yt).set("Yc_Pa", st.Yc).set("St_Pa", st.St);
            if (sweep::is_lead_process()) write_envelope_files(dir, pts, st, title);
        } catch (const InvalidArgument& e) {
            problems.push_back(e.what());
        }
    if (const auto paths = path_comparisons(pts); !paths.empty()) {  // stage 3 (compare_paths)
        double lo = 1e300, hi = -1e300;
        for (const auto& c : paths) lo = std::min(lo, c.radius_ratio()), hi = std::max(hi, c.radius_ratio());
        js.set("paths_compared", paths.size()).set("paths_radius_ratio_min", lo).set("paths_radius_ratio_max", hi);
    }
    js.set("wall_s", wall_seconds).set("complete", problems.empty());
    if (!problems.empty()) js.set("failure", problems.front());
    for (std::size_t i = 0; i < problems.size(); ++i) js.set(fmt::format("problem_{}", i + 1), problems[i]);
    return js;
}

}  // namespace crackle::experiment
