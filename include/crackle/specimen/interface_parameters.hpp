#pragma once
// The interface's open choices as data: an optional DIR/interface.json beside a parameter
// folder's matrix.json and fibre.json. Without it the interface is the paper's as read by
// default (rve_materials.hpp): fibre stiffness, the matrix cohesion as strength, softening
// ratio 2, strength per pair width. With it, a named reading of the paper changes what the paper
// leaves open, and every program that takes `--parameters DIR` builds its RVEs with it:
//
//   { "reading": "ductile interface",        free text, shown in the summaries
//     "softening_ratio": 1000,               U / elastic peak displacement (> 0), optional
//     "never_fails": false,                  true: perfectly plastic (U infinite), optional
//     "strength_basis": "pair_width",        or "fibre_perimeter" (interface_perimeter.hpp), optional
//     "materials_from": ".." }               the folder of matrix.json and fibre.json, relative to
//                                            this one (default: this one), optional
//
// Any other key is refused with its path, so a misspelt choice never falls back silently.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/law/softening_interface.hpp"
#include "crackle/specimen/parameters_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

namespace crackle::specimen {

enum class InterfaceStrengthBasis { pair_width, fibre_perimeter };

constexpr const char* to_string(InterfaceStrengthBasis b) {
    return b == InterfaceStrengthBasis::pair_width ? "pair_width" : "fibre_perimeter";
}

struct InterfaceReading {
    std::string name = "paper (default)";
    double softening_ratio = 0.0;  // 0: the material's own (SofteningInterface's default 2)
    bool never_fails = false;
    InterfaceStrengthBasis strength_basis = InterfaceStrengthBasis::pair_width;
    std::string materials_from;  // the calibration's folder relative to this one; empty: this one
    std::string file;            // where it was read; empty for the default

    law::InterfaceMaterial applied_to(law::InterfaceMaterial m) const {
        if (softening_ratio > 0.0) m.softening_ratio = softening_ratio;
        if (never_fails) m.plastic_displacement_limit = INFINITY;
        return m;
    }
};

inline InterfaceReading parse_interface_json(std::string_view text, std::string_view source) {
    const auto j = detail::parse_json_unique(text, source);
    if (!j.is_object()) throw ParametersFileError(fmt::format("{}: must be a JSON object, got {}", source, j.type_name()));
    for (const auto& [key, value] : j.items())
        if (key != "reading" && key != "softening_ratio" && key != "never_fails" && key != "strength_basis" &&
            key != "materials_from")
            throw ParametersFileError(fmt::format("{}: /{}: unknown key (known: reading, softening_ratio, never_fails, "
                                                  "strength_basis, materials_from)", source, key));
    const detail::ParameterReader in{j, source};
    InterfaceReading r;
    r.file = std::string(source);
    if (in.has("reading")) {
        if (!j["reading"].is_string()) in.fail("reading", fmt::format("must be a string, got {}", j["reading"].dump()));
        r.name = j["reading"].get<std::string>();
    }
    if (in.has("softening_ratio")) r.softening_ratio = in.number("softening_ratio", 0.0, 1e12);
    if (in.has("never_fails")) {
        if (!j["never_fails"].is_boolean())
            in.fail("never_fails", fmt::format("must be true or false, got {}", j["never_fails"].dump()));
        r.never_fails = j["never_fails"].get<bool>();
    }
    if (in.has("strength_basis")) {
        const auto& b = j["strength_basis"];
        if (b == "pair_width") r.strength_basis = InterfaceStrengthBasis::pair_width;
        else if (b == "fibre_perimeter") r.strength_basis = InterfaceStrengthBasis::fibre_perimeter;
        else in.fail("strength_basis", fmt::format("must be \"pair_width\" or \"fibre_perimeter\", got {}", b.dump()));
    }
    if (in.has("materials_from")) {
        const auto& v = j["materials_from"];
        if (!v.is_string() || v.get<std::string>().empty())
            in.fail("materials_from", fmt::format("must be a folder path (a non-empty string), got {}", v.dump()));
        r.materials_from = v.get<std::string>();
    }
    if (r.never_fails && r.softening_ratio > 0.0)
        in.fail("never_fails", "true together with softening_ratio: a perfectly plastic interface has no ratio");
    return r;
}

// DIR/interface.json when there is one, else the default reading.
inline InterfaceReading read_interface_reading(const std::filesystem::path& dir) {
    const auto f = dir / "interface.json";
    if (!std::filesystem::exists(f)) return {};
    return parse_interface_json(io::read_text_file(f), std::filesystem::absolute(f).lexically_normal().string());
}

}  // namespace crackle::specimen
