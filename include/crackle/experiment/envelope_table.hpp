#pragma once
// The failure envelope as a table: one point per biaxial case (its stress at the strength,
// damage counts, crack band angle), carried through each case's flat summary.json so that a
// resumed sweep rebuilds the same table; the uniaxial strengths (Yt from C1, St from C2, Yc
// from C3, each the mean over the RVEs that have them); and the criteria's envelopes from those
// strengths (criteria.csv). A uniaxial point counts at its own axis for the criteria (C2's
// fixed edge normal reacts with some sigma22, which envelope.csv keeps as measured).
//
//   auto pt = experiment::envelope_point(c, result);         // in the case program
//   pt.to_summary(json);                                       // ... its summary.json
//   auto pt2 = experiment::envelope_point_from_summary(id, values);  // in the driver
//   auto s = experiment::uniaxial_strengths(points);           // criteria::Strengths
#include "crackle/core/error.hpp"
#include "crackle/criteria/hashin.hpp"
#include "crackle/criteria/puck.hpp"
#include "crackle/experiment/biaxial_options.hpp"
#include "crackle/experiment/envelope_plan.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace crackle::experiment {

struct EnvelopePoint {
    std::string id;
    BiaxialPath path = BiaxialPath::tension;
    std::uint64_t seed = 1;
    double target = 0.0, fraction = 0.0;
    double sigma22 = 0.0, tau23 = 0.0;  // Pa, at the strength
    double strength = 0.0;              // Pa, the peak (see strength_kind)
    double crack_angle_deg = std::numeric_limits<double>::quiet_NaN();  // band from +x; NaN: < 3 cracks
    std::size_t debonds = 0, matrix_cracks = 0, fibre_breaks = 0;      // up to the end of the run
    bool complete = false;
    StrengthEnd end = StrengthEnd::final_drop;  // strain_cap: the strength is a lower bound
    ProportionalDrive drive = ProportionalDrive::normal;  // proportional: which stress was driven

    bool uniaxial() const { return path == BiaxialPath::tension || path == BiaxialPath::shear || path == BiaxialPath::compression; }
    // Where the criteria read this point: a uniaxial one on its own axis.
    criteria::Stress23 criterion_point() const {
        switch (path) {
            case BiaxialPath::tension: return {strength, 0.0};
            case BiaxialPath::shear: return {0.0, strength};
            case BiaxialPath::compression: return {-strength, 0.0};
            default: return {sigma22, tau23};
        }
    }
    void to_summary(io::JsonSummary& js) const {
        js.set("path", to_string(path)).set("seed", seed).set("target_Pa", target).set("fraction", fraction);
        js.set("sigma22_Pa", sigma22).set("tau23_Pa", tau23).set("strength_Pa", strength);
        js.set("strength_kind", strength_kind(path, drive)).set("strength_end", to_string(end));
        if (path == BiaxialPath::proportional) js.set("drive", to_string(drive));
        js.set("crack_angle_deg", crack_angle_deg);
        js.set("debonds", debonds).set("matrix_cracks", matrix_cracks).set("fibre_breaks", fibre_breaks);
    }
};

template <class Result>
EnvelopePoint envelope_point(const EnvelopeCase& c, const Result& r) {
    EnvelopePoint p{c.id, c.path, c.seed, c.target, c.fraction, r.peak.sigma22, r.peak.tau23, r.strength};
    if (r.band_events >= 3) p.crack_angle_deg = r.band.angle_deg;
    p.debonds = r.at_end.debondings(), p.matrix_cracks = r.at_end.matrix_cracks();
    p.fibre_breaks = r.at_end.fibre_breaks();
    p.complete = r.complete;
    p.end = r.end;
    p.drive = r.drive;
    return p;
}

// From a case's summary values as the sweep read them (text); throws naming the case and key.
inline EnvelopePoint envelope_point_from_summary(const std::string& id,
                                                 const std::vector<std::pair<std::string, std::string>>& values) {
    auto text = [&](const char* key) -> const std::string& {
        for (const auto& [k, v] : values)
            if (k == key) return v;
        throw InvalidArgument(fmt::format("envelope case '{}': its summary.json has no '{}'", id, key));
    };
    auto number = [&](const char* key) {
        const std::string& t = text(key);
        if (t == "null") return std::numeric_limits<double>::quiet_NaN();
        char* end = nullptr;
        const double x = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end != '\0')
            throw InvalidArgument(fmt::format("envelope case '{}': summary '{}' is '{}', not a number", id, key, t));
        return x;
    };
    EnvelopePoint p{id, parse_biaxial_path(text("path")), static_cast<std::uint64_t>(number("seed")),
                    number("target_Pa"), number("fraction"), number("sigma22_Pa"), number("tau23_Pa"),
                    number("strength_Pa")};
    p.crack_angle_deg = number("crack_angle_deg");
    p.debonds = static_cast<std::size_t>(number("debonds"));
    p.matrix_cracks = static_cast<std::size_t>(number("matrix_cracks"));
    p.fibre_breaks = static_cast<std::size_t>(number("fibre_breaks"));
    p.complete = text("complete") == "true" || text("complete") == "1";  // a JSON bool, or read as a number
    // Summaries written before strength_end existed ended by the drop: they had no other way to be complete.
    const auto end = std::find_if(values.begin(), values.end(), [](const auto& kv) { return kv.first == "strength_end"; });
    if (end != values.end()) {
        if (end->second != "final_drop" && end->second != "strain_cap")
            throw InvalidArgument(fmt::format("envelope case '{}': summary 'strength_end' is '{}', not final_drop or "
                                              "strain_cap", id, end->second));
        p.end = end->second == "strain_cap" ? StrengthEnd::strain_cap : StrengthEnd::final_drop;
    }
    // Proportional summaries written before the shear drive existed drove the normal.
    const auto drive = std::find_if(values.begin(), values.end(), [](const auto& kv) { return kv.first == "drive"; });
    if (drive != values.end()) {
        p.drive = parse_proportional_drive(drive->second);
        if (p.drive == ProportionalDrive::automatic)
            throw InvalidArgument(fmt::format("envelope case '{}': summary 'drive' is automatic, not the drive used", id));
    }
    return p;
}

// Yt, St, Yc: the mean strength of the complete C1, C2, C3 points (of `seed` only when given);
// throws when one of them has none.
inline criteria::Strengths uniaxial_strengths(std::span<const EnvelopePoint> pts, double p = 0.22,
                                              std::optional<std::uint64_t> seed = std::nullopt) {
    auto mean = [&](BiaxialPath path, const char* name) {
        double sum = 0.0;
        int n = 0;
        for (const auto& q : pts)
            if (q.path == path && q.complete && (!seed || q.seed == *seed)) sum += q.strength, ++n;
        if (n == 0) throw InvalidArgument(fmt::format("envelope: no complete {} case to take {} from", to_string(path), name));
        return sum / n;
    };
    criteria::Strengths s{.Yc = mean(BiaxialPath::compression, "Yc"), .Yt = mean(BiaxialPath::tension, "Yt"),
                          .St = mean(BiaxialPath::shear, "St"), .p = p};
    return criteria::validate(s);
}

struct Exposures {
    double hashin = 0.0, puck_paper = 0.0, puck_search = 0.0;  // 1 on the criterion's envelope
};
inline Exposures exposures(const criteria::Strengths& s, const EnvelopePoint& pt) {
    const auto q = pt.criterion_point();
    return {criteria::hashin_exposure(s, q), criteria::puck_paper(s, q).exposure, criteria::puck_search(s, q).exposure};
}

namespace detail {
inline std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("nan"); }
inline std::string csv_number(std::optional<double> v) { return v ? csv_number(*v) : std::string("nan"); }
}  // namespace detail

// envelope.csv: one row per point, with each criterion's exposure at it.
inline void write_envelope_csv(const std::filesystem::path& path, std::span<const EnvelopePoint> pts,
                               const criteria::Strengths& s) {
    using detail::csv_number;
    std::string out = "case,path,seed,fraction,sigma22_Pa,tau23_Pa,strength_Pa,strength_kind,strength_end,crack_angle_deg,debonds,"
                      "matrix_cracks,fibre_breaks,hashin_exposure,puck_paper_exposure,puck_search_exposure\n";
    for (const auto& p : pts) {
        const auto e = exposures(s, p);
        out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.id, to_string(p.path), p.seed, p.fraction,
                           csv_number(p.sigma22), csv_number(p.tau23), csv_number(p.strength), strength_kind(p.path, p.drive),
                           to_string(p.end),
                           csv_number(p.crack_angle_deg), p.debonds, p.matrix_cracks, p.fibre_breaks,
                           csv_number(e.hashin), csv_number(e.puck_paper), csv_number(e.puck_search));
    }
    io::write_file_atomically(path, out);
}

struct CriteriaRow {
    double sigma22 = 0.0;  // Pa
    std::optional<double> hashin, puck_paper, puck_search;  // tau23 (Pa) on each envelope
};

// The three envelopes at `points` sigma22 values from -Yc to Yt, both ends exactly.
inline std::vector<CriteriaRow> criteria_table(const criteria::Strengths& s, int points = 101) {
    criteria::validate(s);
    if (points < 2) throw_invalid("criteria table points", points, "must be >= 2");
    std::vector<CriteriaRow> rows;
    for (int i = 0; i < points; ++i) {
        const double x = i + 1 == points ? s.Yt : -s.Yc + (s.Yt + s.Yc) * i / (points - 1);
        rows.push_back({x, criteria::hashin_envelope_tau23(s, x), criteria::puck_paper_envelope_tau23(s, x),
                        criteria::puck_search_envelope_tau23(s, x)});
    }
    return rows;
}

// A criterion with no envelope at some sigma22 for the run's strengths is refused (InvalidArgument
// naming it): no table of NaN from a run that says it is complete (envelope_summary makes it a
// problem).
inline void write_criteria_csv(const std::filesystem::path& path, std::span<const CriteriaRow> rows) {
    using detail::csv_number;
    for (const auto& r : rows)
        for (const auto& [name, v] : {std::pair{"Hashin", r.hashin}, std::pair{"Puck (Eq 35 plane)", r.puck_paper},
                                      std::pair{"Puck (action-plane search)", r.puck_search}})
            if (!v || !std::isfinite(*v))
                throw InvalidArgument(fmt::format("{}: {} has no envelope at sigma22 = {:g} Pa for this run's strengths",
                                                  path.string(), name, r.sigma22));
    std::string out = "sigma22_Pa,hashin_tau23_Pa,puck_paper_tau23_Pa,puck_search_tau23_Pa\n";
    for (const auto& r : rows)
        out += fmt::format("{},{},{},{}\n", r.sigma22, csv_number(r.hashin), csv_number(r.puck_paper),
                           csv_number(r.puck_search));
    io::write_file_atomically(path, out);
}

}  // namespace crackle::experiment
