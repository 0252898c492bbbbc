// The two readers a user feeds by hand: parameters.json (specimen/parameters_io.hpp) and the
// packing file (specimen/packing_io.hpp). Errors name the key path or line; a seeded mutation
// fuzz of each checks that any damaged file is either refused with the reader's own error or
// read into values that satisfy every rule (never another exception, never a bad value).
#include "crackle/protocol/calibration_report.hpp"
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/parameters_io.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

using namespace crackle;
using namespace crackle::specimen;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string error_of(const std::string& json) {
    try {
        parse_parameters_json(json, "p.json");
    } catch (const ParametersFileError& e) {
        return e.what();
    }
    return "(no ParametersFileError)";
}

// What write_parameters writes for the calibrated matrix of test_calibration_regression.
std::string parameters_text() {
    protocol::CalibrationResult r;
    r.material = BondedMaterial::tied(2.48399e9, 2.44976, 84.5344e6, 0.5, 1200.0);
    r.strength_calibrated = true;
    r.E = 3.1e9, r.nu = 0.259, r.G = 1.4e9, r.strength = 120e6;
    const auto path = std::filesystem::temp_directory_path() / "crackle_test_parameters.json";
    protocol::write_parameters(r, path);
    return io::read_text_file(path);
}

}  // namespace

TEST_CASE("parameters.json: what write_parameters writes reads back to the same material") {
    const auto m = parse_parameters_json(parameters_text());
    CHECK(m.contact_modulus == 2.48399e9);
    CHECK(m.bond_modulus == 2.48399e9);
    CHECK(m.contact_stiffness_ratio == 2.44976);
    CHECK(m.bond_stiffness_ratio == 2.44976);
    CHECK(m.tensile_strength == 84.5344e6);
    CHECK(m.shear_strength == 84.5344e6);
    CHECK(m.density == 1200.0);
    CHECK(m.friction == 0.5);
    // Strengths not calibrated (null) keep the defaults given: the fibre's here.
    const std::string fibre = R"({"alpha": 2.5, "contact_modulus_Pa": 7e10, "bond_effective_modulus_Pa": 7e10,
        "bond_stiffness_ratio": 2.5, "bond_tensile_strength_Pa": null, "friction": 0.5, "density_kg_m3": 2560})";
    const auto f = parse_parameters_json(fibre, "fibre.json", fibre_material());
    CHECK(f.tensile_strength == fibre_material().tensile_strength);
    CHECK(f.shear_strength == fibre_material().shear_strength);
}

TEST_CASE("parameters.json: the bonding rule reads back; none before the key; a bad one is named") {
    CHECK(parse_bond_gap_ratio(parameters_text()) == 0.01);  // CalibrationResult's default, as CalibrationOptions'
    CHECK(parse_bond_gap_ratio(R"({"bond_gap_ratio": 0.05})") == 0.05);
    CHECK(parse_bond_gap_ratio(R"({"bond_gap_ratio": 0})") == 0.0);
    CHECK_FALSE(parse_bond_gap_ratio(R"({"alpha": 2})").has_value());
    for (const char* bad : {R"({"bond_gap_ratio": -0.1})", R"({"bond_gap_ratio": 1.5})", R"({"bond_gap_ratio": null})",
                            R"({"bond_gap_ratio": "0.05"})"}) {
        std::string what = "(no ParametersFileError)";
        try {
            parse_bond_gap_ratio(bad, "p.json");
        } catch (const ParametersFileError& e) {
            what = e.what();
        }
        CAPTURE(bad);
        CHECK(contains(what, "p.json: /bond_gap_ratio"));
    }
}

TEST_CASE("parameters.json: a key calibrate does not write is refused with its path (a misspelling)") {
    std::string s = parameters_text();
    s.replace(s.find("\"friction\""), 10, "\"fricton\"");
    CHECK(contains(error_of(s), "p.json: /fricton: unknown key"));
    CHECK(contains(error_of(R"({"alpha": 2.5, "colour": "blue"})"), "p.json: /colour: unknown key"));
}

TEST_CASE("parameters.json: every bad input names the key path and the value") {
    const std::string ok = R"("alpha": 2.5, "contact_modulus_Pa": 3e9, "bond_effective_modulus_Pa": 3e9,
        "bond_stiffness_ratio": 2.5, "friction": 0.5, "density_kg_m3": 1200)";
    struct Case {
        std::string json, expect;
    };
    const Case cases[] = {
        {"{" + ok + ", \"alpha\": 3}", "p.json: /alpha: duplicate key"},
        {"{" + ok, "p.json: not valid JSON"},
        {"[1, 2]", "p.json: must be a JSON object, got array"},
        {R"({"alpha": 2.5})", "p.json: /contact_modulus_Pa: missing"},
        {"{" + ok + R"(, "bond_radius_multiplier": "one"})", "/bond_radius_multiplier: must be a number, got \"one\""},
        {"{" + ok + R"(, "bond_tensile_strength_Pa": -5})", "/bond_tensile_strength_Pa: must be in (0, inf], got -5"},
        {"{" + ok + R"(, "particle_kn_N_m": 1e9})", "/particle_kn_N_m: 1000000000 disagrees with the moduli"},
        {R"({"alpha": null, "contact_modulus_Pa": 3e9})", "/alpha: must be a number, got null"},
        {R"({"alpha": 0, "contact_modulus_Pa": 3e9})", "/alpha: must be in (0, 1000000], got 0"},
        {"{" + ok + R"(, "nested": {"a": 1, "a": 2}})", "/a: duplicate key"},
    };
    for (const auto& c : cases) {
        CAPTURE(c.json);
        const auto msg = error_of(c.json);
        CAPTURE(msg);
        CHECK(contains(msg, c.expect));
    }
    CHECK(contains(error_of("{" + ok + "}"), "no ParametersFileError"));  // the base case is valid
    // The JSON parser's position: line and column.
    CHECK(contains(error_of("{\n  \"alpha\": 2.5,\n  oops\n}"), "line 3"));
}

TEST_CASE("packing file: a radius-expansion packing's overlaps are within the reader's tolerance") {
    PackingSpec spec;
    spec.width = 8e-6;
    spec.seed = 2;
    const auto p = pack_radius_expansion(spec);
    const auto stats = contact_stats(p);
    MESSAGE("max overlap " << stats.max_overlap << " x the smaller radius");
    CHECK(stats.max_overlap < PackingReadOptions{}.max_overlap / 2);
    CHECK(parse_packing_csv(packing_csv_string(p)).size() == p.size());
}

namespace {

// One random mutation of `s`: a byte replaced, deleted or duplicated, a line duplicated or
// deleted, or a number's digit changed: the damage files get by hand edits and truncation.
std::string mutate(std::string s, std::mt19937_64& rng) {
    if (s.empty()) return s;
    static const std::string alphabet = "0123456789.,-+eE:{}[]\"\n #nulaif";
    auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
    const std::size_t at = pick(s.size());
    switch (pick(6)) {
        case 0: s[at] = alphabet[pick(alphabet.size())]; break;
        case 1: s.erase(at, 1); break;
        case 2: s.insert(at, 1, s[at]); break;
        case 3: s.insert(at, 1, alphabet[pick(alphabet.size())]); break;
        case 4: {  // duplicate the line around `at`
            const auto b = s.rfind('\n', at), e = s.find('\n', at);
            const auto from = b == std::string::npos ? 0 : b + 1;
            const auto line = s.substr(from, (e == std::string::npos ? s.size() : e + 1) - from);
            s.insert(from, line);
            break;
        }
        default: s.resize(at); break;  // truncated
    }
    return s;
}

}  // namespace

TEST_CASE("fuzz: damaged parameters files are refused by the reader or read to valid materials") {
    const auto base = parameters_text();
    std::mt19937_64 rng(20240611);
    int refused = 0, read = 0;
    for (int k = 0; k < 3000; ++k) {
        std::string s = base;
        for (int n = 1 + static_cast<int>(rng() % 3); n > 0; --n) s = mutate(s, rng);
        CAPTURE(s);
        try {
            const auto m = parse_parameters_json(s, "fuzz.json");
            ++read;
            CHECK(std::isfinite(m.contact_modulus));
            CHECK(m.contact_modulus > 0);
            CHECK(m.bond_modulus > 0);
            CHECK(m.contact_stiffness_ratio > 0);
            CHECK(m.density > 0);
            CHECK(m.friction >= 0);
            CHECK(m.tensile_strength > 0);
        } catch (const ParametersFileError&) {
            ++refused;
        }  // any other exception fails the test case
    }
    MESSAGE(read << " read, " << refused << " refused");
    CHECK(refused > 1000);  // the mutations do damage
    CHECK(read > 10);       // and some leave a valid file (a changed digit)
}

TEST_CASE("fuzz: damaged packing files are refused by the reader or read to valid packings") {
    PackingSpec spec;
    spec.width = 4e-6;
    spec.seed = 5;
    const auto base = packing_csv_string(pack_radius_expansion(spec));
    std::mt19937_64 rng(7);
    int refused = 0, read = 0;
    for (int k = 0; k < 1500; ++k) {
        std::string s = base;
        for (int n = 1 + static_cast<int>(rng() % 3); n > 0; --n) s = mutate(s, rng);
        try {
            const auto p = parse_packing_csv(s, "fuzz.csv");
            ++read;
            bool valid = p.radius.size() == p.size() && p.phase.size() == p.size();
            for (std::size_t i = 0; i < p.size(); ++i)
                valid = valid && p.radius[i] > 0 && std::isfinite(p.radius[i]) && p.position[i].x() >= 0 &&
                        p.position[i].x() <= p.width && p.position[i].y() >= 0 && p.position[i].y() <= p.height;
            CHECK(valid);
            const auto stats = contact_stats(p);
            CHECK(stats.max_overlap <= PackingReadOptions{}.max_overlap);
        } catch (const PackingFileError&) {
            ++refused;
        }
    }
    MESSAGE(read << " read, " << refused << " refused");
    CHECK(refused > 500);
    CHECK(read > 10);
}
