#pragma once
// The RVE's materials from calibration outputs (paper 3.2-3.3 and 4.1), no placeholders:
//  - DIR/matrix.json and DIR/fibre.json: parameters.json files of calibrate runs (read with
//    read_parameters_json); DIR itself must be a finished run folder (io::require_complete_run:
//    summary.json with "complete": true), as scripts/calibrate-all.sh leaves data/parameters.
//  - The matrix file must carry a calibrated bond strength; the fibre's strength is not
//    calibrated (the paper gives no fibre strength test) and stays fibre_material()'s [assumed].
//  - The interface as the paper states (4.1, Eq 25): the fibre's calibrated stiffness, strength =
//    the cohesion c = Y_mc (1 - sin phi) / (2 cos phi), phi 23 deg, of the matrix's calibrated
//    compressive strength (the file's strength_Pa, the verified Y_mc), in both modes.
//  - The bonding rule: both files' /bond_gap_ratio (0.01 when a file predates the key) must agree;
//    the RVE is bonded by it (RveSpec via with_materials, rve.hpp).
//  - An optional DIR/interface.json names a reading of what the paper leaves open about the
//    interface (its softening, its strength basis: interface_parameters.hpp); without it, the
//    default reading above.
// The shipped files live in the source tree's data/parameters (CRACKLE_DATA_DIR, set by CMake).
#include "crackle/core/error.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/run_folder.hpp"
#include "crackle/law/mohr_coulomb.hpp"
#include "crackle/law/softening_interface.hpp"
#include "crackle/specimen/interface_parameters.hpp"
#include "crackle/specimen/parameters_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

namespace crackle::specimen {

// Interface (paper 4.1, Eq 25): the fibre's stiffness, the cohesion of the matrix's compressive
// strength Y_mc (Pa) as its strength in tension and shear.
inline law::InterfaceMaterial interface_material(const BondedMaterial& fibre, double matrix_compressive_strength) {
    require_positive("matrix compressive strength Y_mc (Pa)", matrix_compressive_strength);
    law::InterfaceMaterial m;
    m.effective_modulus = fibre.bond_modulus;
    m.stiffness_ratio = fibre.bond_stiffness_ratio;
    m.tensile_strength = m.shear_strength =
        law::mohr_coulomb_cohesion(matrix_compressive_strength, materials::interface_friction_angle);
    return m;
}

// Materials by phase of an RVE, and where they came from (for each run's summary).
struct RveMaterials {
    BondedMaterial matrix{};
    BondedMaterial fibre = fibre_material();
    law::InterfaceMaterial interface = interface_material(fibre_material(), materials::matrix_table1.compressive_strength);
    std::string matrix_file = "(built-in Table 2 / Table 1 values, not calibrated)";
    std::string fibre_file = "(built-in Table 2 values, not calibrated)";
    double matrix_compressive_strength = materials::matrix_table1.compressive_strength;  // Pa, Y_mc behind the interface
    InterfaceReading interface_reading{};  // applied to `interface` already; its strength basis by assemble_rve
    // The gap ratio both files were calibrated at (parameters_io.hpp): the RVE must be bonded by
    // the same rule (assemble_rve refuses another). NaN for the built-in values: no rule to keep.
    double bond_gap_ratio = NAN;
};

// data/parameters of the source tree; throws when the build did not say where it is.
inline std::filesystem::path default_parameters_dir() {
#ifdef CRACKLE_DATA_DIR
    return std::filesystem::path(CRACKLE_DATA_DIR) / "parameters";
#else
    throw InvalidArgument("no default parameters folder: this build did not define CRACKLE_DATA_DIR (CMake sets it "
                          "to the source tree's data/); pass the folder of matrix.json and fibre.json explicitly");
#endif
}

// The calibration runs a parameters folder's summary.json names (matrix_run, fibre_run: as
// scripts/calibrate-all.sh writes it) must be there: without them nothing vouches for
// matrix.json and fibre.json. A folder whose summary names none (made by hand) is not checked.
inline void require_named_calibration_runs(const std::filesystem::path& dir) {
    const auto summary = dir / io::run_summary_name;
    const auto named = io::parse_flat_json_strings(io::read_text_file(summary), summary.string());
    for (const char* key : {"matrix_run", "fibre_run"})
        if (const auto it = named.find(key); it != named.end() && !std::filesystem::exists(dir / it->second))
            throw ParametersFileError(fmt::format("{}: /{} names '{}', which is not there: the folder is not the "
                                                  "calibration it says it is; copy that run's summary beside the "
                                                  "parameters",
                                                  summary.string(), key, (dir / it->second).string()));
}

// The materials of an RVE from DIR/matrix.json and DIR/fibre.json (see above). Errors name the
// folder or the file and key (RunFolderError, ParametersFileError).
inline RveMaterials rve_materials_from(const std::filesystem::path& dir) {
    io::require_complete_run(dir);
    require_named_calibration_runs(dir);
    RveMaterials m;
    // A named reading may keep its calibration elsewhere (interface.json's materials_from), so
    // that it shares the calibrated files instead of copying them.
    m.interface_reading = read_interface_reading(dir);
    const auto cal = m.interface_reading.materials_from.empty()
                         ? dir
                         : (dir / m.interface_reading.materials_from).lexically_normal();
    if (cal != dir) {
        io::require_complete_run(cal);
        require_named_calibration_runs(cal);
        if (std::filesystem::exists(cal / "interface.json"))
            throw ParametersFileError(fmt::format("{}: /materials_from: '{}' has an interface.json of its own; name a "
                                                  "folder of calibrated files, not another reading",
                                                  m.interface_reading.file, cal.string()));
    }
    const auto mf = cal / "matrix.json", ff = cal / "fibre.json";
    const std::string text = io::read_text_file(mf);
    BondedMaterial uncal;  // strengths NaN: a matrix file must bring its own
    uncal.set_bond_strength(NAN);
    m.matrix = parse_parameters_json(text, mf.string(), uncal);
    if (!std::isfinite(m.matrix.tensile_strength) || !std::isfinite(m.matrix.shear_strength))
        throw ParametersFileError(fmt::format("{}: /bond_tensile_strength_Pa: the matrix bond strength is not "
                                              "calibrated (null or missing); calibrate the matrix with strength",
                                              mf.string()));
    const auto j = detail::parse_json_unique(text, mf.string());
    const detail::ParameterReader in{j, mf.string()};
    m.matrix_compressive_strength = in.number("strength_Pa", 0.0, INFINITY);
    m.fibre = read_parameters_json(ff, fibre_material());
    // One bonding rule for the whole RVE: the two phases' parameters belong to the networks they
    // were fitted on, and bond_pairs has one gap ratio.
    const double matrix_gap = parse_bond_gap_ratio(text, mf.string()).value_or(legacy_bond_gap_ratio),
                 fibre_gap = read_bond_gap_ratio(ff).value_or(legacy_bond_gap_ratio);
    if (matrix_gap != fibre_gap)
        throw ParametersFileError(fmt::format("{}: /bond_gap_ratio: the matrix was calibrated on samples bonded at gap "
                                              "ratio {}, the fibre ({}) at {}; an RVE has one bonding rule, so "
                                              "calibrate both alike", mf.string(), matrix_gap, ff.string(), fibre_gap));
    m.bond_gap_ratio = matrix_gap;
    m.interface = m.interface_reading.applied_to(interface_material(m.fibre, m.matrix_compressive_strength));
    m.matrix_file = std::filesystem::absolute(mf).lexically_normal().string();
    m.fibre_file = std::filesystem::absolute(ff).lexically_normal().string();
    return m;
}

// The shipped calibration (default_parameters_dir()), read once.
inline const RveMaterials& shipped_rve_materials() {
    static const RveMaterials m = rve_materials_from(default_parameters_dir());
    return m;
}

}  // namespace crackle::specimen
