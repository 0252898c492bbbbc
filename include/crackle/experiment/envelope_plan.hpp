#pragma once
// The cases of a failure-envelope experiment (paper 5.1, Fig 18) in two stages: stage 1 the
// uniaxial C1 tension, C2 shear and C3 compression of each RVE; stage 2 the intermediate
// points, placed from that RVE's own stage-1 strengths: path A holds tau23 = k x St and pulls,
// path B holds sigma22 = -k x Yc and shears, each k strictly between 0 and 1, so that every
// intermediate point lies between the uniaxial ones. With compare_paths, stage 3 loads the RVE
// proportionally along the ray through each complete path-A and path-B point
// (envelope_sweep.hpp), so the loading paths meet at the same points.
//
//   auto plan = experiment::EnvelopePlan::quick();
//   auto first = experiment::uniaxial_cases(seed);                      // run these, then
//   auto second = experiment::intermediate_cases(plan, strengths, seed);  // from their strengths
#include "crackle/core/error.hpp"
#include "crackle/criteria/strengths.hpp"
#include "crackle/experiment/biaxial_options.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

namespace crackle::experiment {

struct EnvelopeCase {
    std::string id;  // file-name safe: s<seed>_C1, s<seed>_A0.25, ...
    BiaxialPath path = BiaxialPath::tension;
    double target = 0.0;    // BiaxialTest::target (Pa): tau23 held on path A, |sigma22| held on path B
    double fraction = 0.0;  // k of the target (0 for the uniaxial cases)
    int stage = 1;
    std::uint64_t seed = 1;  // RVE #seed
};

// The loading rate (strain per wave transit) of a case: C2 and path A shear an RVE with no normal
// confinement, and there the rate moved the strength at 63 um (3.33e-5 against 3x slower: C2
// +6.6 %, A0.55 +13 %; C1, C3 and B0.2 within 0.7 %, docs/envelope.md). C2 takes `shear_rate`
// when it is set (> 0); path A takes `path_a_rate` when set, else the shear rate, because under a
// held shear near St it moved again 3x slower than C2's converged rate (A0.8: -31 % from 1.11e-5
// to 3.7e-6, where C2 moved +1 %). Every other case takes `rate`.
inline double case_rate(BiaxialPath p, double rate, double shear_rate, double path_a_rate = 0.0) {
    if (p == BiaxialPath::path_a && path_a_rate > 0.0) return path_a_rate;
    return (p == BiaxialPath::shear || p == BiaxialPath::path_a) && shear_rate > 0.0 ? shear_rate : rate;
}

struct EnvelopePlan {
    std::vector<double> path_a_fractions;  // tau23 = k St, then tension
    std::vector<double> path_b_fractions;  // sigma22 = -k Yc, then shear
    bool compare_paths = false;            // stage 3: proportional loading through the stage-2 points

    // About 7 points: the three uniaxial ones and two on each path.
    static EnvelopePlan quick() { return {{0.3, 0.6}, {0.3, 0.6}}; }
    // 13 points as Fig 18: C1-C3, A1-A3 (Part A), B1-B7 (Part B).
    static EnvelopePlan paper() { return {{0.3, 0.55, 0.8}, {0.1, 0.2, 0.35, 0.5, 0.65, 0.75, 0.85}}; }
    std::size_t points() const {
        const std::size_t between = path_a_fractions.size() + path_b_fractions.size();
        return 3 + between + (compare_paths ? between : 0);
    }
};

inline void validate(const EnvelopePlan& p) {
    auto check = [](const std::vector<double>& ks, const char* name) {
        for (double k : ks)
            if (!(k > 0.0 && k < 1.0)) throw_invalid(name, k, "must lie strictly between 0 and 1");
    };
    check(p.path_a_fractions, "envelope path A fraction of St");
    check(p.path_b_fractions, "envelope path B fraction of Yc");
}

// The id of stage 3's proportional case through the point `id` (s1_A0.3 -> s1_PA0.3), and back
// (empty when `id` is not one).
inline std::string proportional_id(const std::string& id) {
    const auto at = id.find('_');
    if (at == std::string::npos) throw InvalidArgument(fmt::format("envelope case id '{}': no '_'", id));
    return id.substr(0, at + 1) + "P" + id.substr(at + 1);
}
inline std::string through_id(const std::string& proportional) {
    const auto at = proportional.find("_P");
    return at == std::string::npos ? std::string() : proportional.substr(0, at + 1) + proportional.substr(at + 2);
}

inline std::vector<EnvelopeCase> uniaxial_cases(std::uint64_t seed) {
    using enum BiaxialPath;
    std::vector<EnvelopeCase> out;
    int n = 1;
    for (auto p : {tension, shear, compression})
        out.push_back({fmt::format("s{}_C{}", seed, n++), p, 0.0, 0.0, 1, seed});
    return out;
}

// The stage-2 cases from the uniaxial strengths of the same RVE (Yc, St used; validated).
inline std::vector<EnvelopeCase> intermediate_cases(const EnvelopePlan& plan, const criteria::Strengths& s,
                                                    std::uint64_t seed) {
    validate(plan);
    criteria::validate(s);
    std::vector<EnvelopeCase> out;
    for (double k : plan.path_a_fractions)
        out.push_back({fmt::format("s{}_A{:g}", seed, k), BiaxialPath::path_a, k * s.St, k, 2, seed});
    for (double k : plan.path_b_fractions)
        out.push_back({fmt::format("s{}_B{:g}", seed, k), BiaxialPath::path_b, k * s.Yc, k, 2, seed});
    return out;
}

}  // namespace crackle::experiment
