// The failure envelopes tau23(sigma22) of Hashin (Eqs 29-30) and of Puck in both variants (the
// paper's Eq 35 plane and Puck's own maximum-exposure search; criteria/puck.hpp says how they
// differ) for given strengths, as CSV over sigma22 from -Yc to Yt:
//   sigma22_Pa,hashin_tau23_Pa,puck_paper_tau23_Pa,puck_search_tau23_Pa
// Strengths for which a criterion has no envelope at some sigma22 are refused (exit 1), naming
// the criterion and the stress: the table never holds NaN.
//
//   criteria                                   (the paper's Table 4 strengths, to stdout)
//   criteria --yt 40e6 --points 201 --out out/criteria.csv
//   criteria --phi-from-p                      (Eq 35 with phi = asin(p/(1+p)), see puck.hpp)
#include "support/cli.hpp"
#include "crackle/criteria/hashin.hpp"
#include "crackle/criteria/puck.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

using namespace crackle;

namespace {
// Strengths a failure envelope can be drawn for: magnitudes a lamina can have, and compression
// stronger than tension (Puck's R_A = Yc / (2(1+p)) and Hashin's compression term are built on
// it). Returns why not, naming the options; empty when they are fine.
std::string strengths_problem(const criteria::Strengths& s) {
    if (!(s.Yc > s.Yt))
        return fmt::format("--yc {:g} is not above --yt {:g}: the criteria take a lamina stronger in compression "
                           "than in tension (Puck's R_A = Yc / (2(1+p)) and Hashin's compression branch are undefined "
                           "otherwise); give Yc > Yt",
                           s.Yc, s.Yt);
    return {};
}

// The rows, computed before anything is written: a criterion with no envelope at some sigma22
// for these strengths refuses them all, naming the column and the stress (no table of NaN).
std::vector<std::array<double, 4>> envelope_rows(const criteria::Strengths& s, const criteria::PuckPaperOptions& paper,
                                                 int points) {
    std::vector<std::array<double, 4>> rows;
    for (int i = 0; i < points; ++i) {
        // The ends exactly: the uniaxial strengths, not -Yc + k h rounded past them.
        const double sigma = i + 1 == points ? s.Yt : -s.Yc + (s.Yt + s.Yc) * i / (points - 1);
        const std::optional<double> tau[3] = {criteria::hashin_envelope_tau23(s, sigma),
                                              criteria::puck_paper_envelope_tau23(s, sigma, paper),
                                              criteria::puck_search_envelope_tau23(s, sigma)};
        static constexpr const char* names[3] = {"Hashin", "Puck (Eq 35 plane)", "Puck (action-plane search)"};
        for (int k = 0; k < 3; ++k)
            if (!tau[k] || !std::isfinite(*tau[k]))
                throw InvalidArgument(fmt::format(
                    "{} has no envelope at sigma22 = {:g} Pa for --yc {:g} --yt {:g} --st {:g} --p {:g}: these "
                    "strengths are outside where the criterion is defined (a larger Yc / Yt or a smaller --p)",
                    names[k], sigma, s.Yc, s.Yt, s.St, s.p));
        rows.push_back({sigma, *tau[0], *tau[1], *tau[2]});
    }
    return rows;
}
}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Hashin and Puck failure envelopes in the sigma22-tau23 plane (paper 5.1) as CSV", "criteria"};
    criteria::Strengths s;
    criteria::PuckPaperOptions paper;
    int points = 101;
    bool phi_from_p = false, compressive_beta = false;
    std::string out;
    // Strengths from 1 kPa to 1 TPa: beyond, the criteria's squares leave double's range.
    app.add_option("--yc", s.Yc, "transverse compressive strength (Pa), a magnitude, above --yt")
        ->check(examples::number_in(1e3, 1e12))->capture_default_str();
    app.add_option("--yt", s.Yt, "transverse tensile strength (Pa)")->check(examples::number_in(1e3, 1e12))->capture_default_str();
    app.add_option("--st", s.St, "transverse shear strength (Pa), Hashin's S_T")
        ->check(examples::number_in(1e3, 1e12))->capture_default_str();
    // Puck recommends 0.20-0.30 for p_perp_perp; past 0.8 the action-plane search has no envelope
    // near uniaxial tension for the paper's strengths.
    app.add_option("--p", s.p, "Puck's inclination parameter p_perp_perp, in [0, 0.8]")
        ->check(examples::number_in(0.0, 0.8))->capture_default_str();
    auto* phi = app.add_option("--phi-deg", paper.friction_angle_deg, "friction angle of Eq 35 (degrees); the paper's 23")
        ->check(examples::number_in(0.0, 89.0))->capture_default_str();
    app.add_flag("--phi-from-p", phi_from_p, "Eq 35 with phi = asin(p/(1+p)), Puck's compression plane")->excludes(phi);
    app.add_flag("--compressive-beta", compressive_beta,
                 "refer Eq 35's beta to the most compressive principal axis (continuous at sigma22 = 0)");
    app.add_option("--points", points, "sigma22 values, evenly spaced from -Yc to Yt")
        ->check(CLI::Range(2, 100000))->capture_default_str();
    app.add_option("--out", out, "CSV file (default: stdout)");
    try {
        examples::check_numbers_strictly(app);
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return examples::command_line_exit(app, e);
    }
    if (phi_from_p) paper.friction_angle_deg = criteria::puck_friction_angle_deg(s.p);
    if (compressive_beta) paper.beta_reference = criteria::BetaReference::compressive;

    try {
        if (const auto why = strengths_problem(s); !why.empty()) throw InvalidArgument(why);
        const auto rows = envelope_rows(s, paper, points);
        std::FILE* f = stdout;
        if (!out.empty() && !(f = std::fopen(out.c_str(), "w"))) {
            fmt::print(stderr, "criteria: error: --out: cannot open '{}' for writing\n", out);
            return 1;
        }
        fmt::print(f, "sigma22_Pa,hashin_tau23_Pa,puck_paper_tau23_Pa,puck_search_tau23_Pa\n");
        for (const auto& r : rows) fmt::print(f, "{},{},{},{}\n", r[0], r[1], r[2], r[3]);
        if (f != stdout && std::fclose(f) != 0) {
            fmt::print(stderr, "criteria: error: --out: writing '{}' failed\n", out);
            return 1;
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "criteria: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
