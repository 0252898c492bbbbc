#pragma once
// Reading a phase's calibrated micro-parameters (parameters.json, written by
// protocol::write_parameters) into a BondedMaterial, with nlohmann-json. The file is one flat
// object of numbers (null where a value was not calibrated). Refused, with the key's JSON
// pointer and the value in the message: malformed JSON (line and column), a duplicate key
// (JSON allows it, but which value won would be a guess), a missing required key, a value
// that is not a number, out of range, or a derived key (particle_kn_N_m, particle_ks_N_m)
// inconsistent with the moduli it follows from. Unknown keys are ignored (results the file
// also carries, E_Pa and the like). The bonding rule (/bond_gap_ratio) is read apart, by
// read_bond_gap_ratio: it belongs to the specimen, not to the material.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/specimen/bonding.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::specimen {

// A parameters file that cannot be used: the message starts with "source: /key:" (or
// "source:" for the whole file).
class ParametersFileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {
// Parses JSON refusing duplicate keys in any object; nlohmann's own error (with the byte
// position, line and column) otherwise.
inline nlohmann::json parse_json_unique(std::string_view text, std::string_view source) {
    std::vector<std::set<std::string>> keys;  // one per open object
    const auto cb = [&](int, nlohmann::json::parse_event_t ev, nlohmann::json& v) {
        using E = nlohmann::json::parse_event_t;
        if (ev == E::object_start) keys.emplace_back();
        else if (ev == E::object_end && !keys.empty()) keys.pop_back();
        else if (ev == E::key && !keys.empty() && !keys.back().insert(v.get<std::string>()).second)
            throw ParametersFileError(fmt::format("{}: /{}: duplicate key", source, v.get<std::string>()));
        return true;
    };
    try {
        return nlohmann::json::parse(text.begin(), text.end(), cb);
    } catch (const nlohmann::json::exception& e) {
        throw ParametersFileError(fmt::format("{}: not valid JSON: {}", source, e.what()));
    }
}

struct ParameterReader {
    const nlohmann::json& j;
    std::string_view source;

    [[noreturn]] void fail(std::string_view key, std::string_view why) const {
        throw ParametersFileError(fmt::format("{}: /{}: {}", source, key, why));
    }
    bool has(std::string_view key) const { return j.contains(key); }
    bool is_null(std::string_view key) const { return has(key) && j.at(std::string(key)).is_null(); }
    // A number in [lo, hi] (lo excluded when open_lo).
    double number(std::string_view key, double lo, double hi, bool open_lo = true) const {
        if (!has(key)) fail(key, "missing");
        const auto& v = j.at(std::string(key));
        if (!v.is_number()) fail(key, fmt::format("must be a number, got {}", v.dump()));
        const double x = v.get<double>();
        if (!std::isfinite(x) || (open_lo ? !(x > lo) : !(x >= lo)) || !(x <= hi))
            fail(key, fmt::format("must be in {}{}, {}], got {}", open_lo ? "(" : "[", lo, hi, x));
        return x;
    }
    void consistent(std::string_view key, double expected) const {
        if (!has(key)) return;
        const double x = number(key, 0.0, INFINITY);
        if (std::abs(x / expected - 1.0) > 1e-9)
            fail(key, fmt::format("{} disagrees with the moduli it follows from ({})", x, expected));
    }
};
}  // namespace detail

// A BondedMaterial from parameters.json text; strengths that are null (not calibrated) or
// absent keep the values of `defaults` (e.g. fibre_material() for a fibre file).
inline BondedMaterial parse_parameters_json(std::string_view text, std::string_view source = "<text>",
                                            const BondedMaterial& defaults = {}) {
    const auto j = detail::parse_json_unique(text, source);
    if (!j.is_object()) throw ParametersFileError(fmt::format("{}: must be a JSON object, got {}", source, j.type_name()));
    const detail::ParameterReader in{j, source};
    // Every key calibrate writes (protocol::write_parameters); any other is a typo ("fricton")
    // whose value would otherwise be ignored for the default.
    static constexpr std::string_view known[] = {
        "alpha", "contact_modulus_Pa", "particle_kn_N_m", "particle_ks_N_m", "bond_effective_modulus_Pa",
        "bond_stiffness_ratio", "bond_radius_multiplier", "bond_tensile_strength_Pa", "bond_shear_strength_Pa",
        "friction", "density_kg_m3", "E_Pa", "nu", "G_Pa", "G_probe_Pa", "strength_Pa", "bond_gap_ratio", "samples"};
    for (const auto& [key, value] : j.items())
        if (std::find(std::begin(known), std::end(known), key) == std::end(known))
            in.fail(key, "unknown key (a misspelling?); the keys are those calibrate writes: alpha, "
                         "contact_modulus_Pa, bond_effective_modulus_Pa, bond_stiffness_ratio, friction, "
                         "density_kg_m3, bond_tensile_strength_Pa, bond_shear_strength_Pa, ...");
    BondedMaterial m = defaults;
    m.contact_stiffness_ratio = in.number("alpha", 0.0, 1e6);
    m.contact_modulus = in.number("contact_modulus_Pa", 0.0, 1e15);
    m.bond_modulus = in.number("bond_effective_modulus_Pa", 0.0, 1e15);
    m.bond_stiffness_ratio = in.number("bond_stiffness_ratio", 0.0, 1e6);
    m.friction = in.number("friction", 0.0, 1e3, false);
    m.density = in.number("density_kg_m3", 0.0, 1e6);
    if (in.has("bond_radius_multiplier")) m.radius_multiplier = in.number("bond_radius_multiplier", 0.0, 1e3);
    for (auto [key, out] : {std::pair{"bond_tensile_strength_Pa", &m.tensile_strength},
                            std::pair{"bond_shear_strength_Pa", &m.shear_strength}})
        if (in.has(key) && !in.is_null(key)) *out = in.number(key, 0.0, INFINITY);
    in.consistent("particle_kn_N_m", m.contact().kn);
    in.consistent("particle_ks_N_m", m.contact().ks);
    return m;
}

inline BondedMaterial read_parameters_json(const std::filesystem::path& path, const BondedMaterial& defaults = {}) {
    return parse_parameters_json(io::read_text_file(path), path.string(), defaults);
}

// Every parameters.json written before the file recorded its bonding rule came from samples
// bonded at this gap ratio (BondingSpec's default then and now).
inline constexpr double legacy_bond_gap_ratio = 0.01;

// The bonding rule the parameters were calibrated on: /bond_gap_ratio in [0, 1]; none when the
// file predates the key (then it came from legacy_bond_gap_ratio, unless its run said otherwise).
inline std::optional<double> parse_bond_gap_ratio(std::string_view text, std::string_view source = "<text>") {
    const auto j = detail::parse_json_unique(text, source);
    if (!j.is_object()) throw ParametersFileError(fmt::format("{}: must be a JSON object, got {}", source, j.type_name()));
    const detail::ParameterReader in{j, source};
    if (!in.has("bond_gap_ratio")) return std::nullopt;
    return in.number("bond_gap_ratio", 0.0, 1.0, false);
}

inline std::optional<double> read_bond_gap_ratio(const std::filesystem::path& path) {
    return parse_bond_gap_ratio(io::read_text_file(path), path.string());
}

}  // namespace crackle::specimen
