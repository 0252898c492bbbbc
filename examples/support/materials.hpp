#pragma once
// The RVE materials options every RVE program shares (transverse_*, biaxial_envelope,
// bench/rve_convergence): --parameters DIR (matrix.json and fibre.json of a finished calibration
// run; default the shipped data/parameters), --sigma0 PA (stress installed on the packing
// walls before bonding, as make_rve; 0 = as packed) and --spatial-order. What they resolve to goes into each run's
// summary.json and, for a sweep, into the text that identifies its settings.
#include "cli.hpp"

#include "crackle/io/file.hpp"
#include "crackle/io/json.hpp"
#include "crackle/specimen/rve.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace examples {

struct MaterialsOptions {
    std::string parameters;  // empty: specimen::default_parameters_dir()
    double sigma0 = 1e6;     // Pa; 1 MPa as make_rve and the calibration (protocol/calibration.hpp)
    bool spatial_order = false;  // RveSpec::spatial_order

    std::filesystem::path dir() const {
        return parameters.empty() ? crackle::specimen::default_parameters_dir() : std::filesystem::path(parameters);
    }
};

inline void add_materials_options(CLI::App& app, MaterialsOptions& o) {
    app.add_option("--parameters", o.parameters, "folder of matrix.json and fibre.json (a finished calibration run "
                                                 "folder); default: the shipped data/parameters (bonded at 0.05 r); "
                                                 "data/parameters/gap0.01 is the set bonded at 0.01 r. The RVE is "
                                                 "bonded by the files' gap")
        ->check(CLI::ExistingDirectory);
    app.add_option("--sigma0", o.sigma0, "isotropic stress (Pa) installed on the packing walls before bonding, at "
                                         "most 1e8 (a stress the bonds could not hold); 0: as packed")
        ->check(number_in(0.0, max_installed_stress))->capture_default_str();
    app.add_flag("--spatial-order", o.spatial_order, "number the RVE's particles along a space-filling curve: faster "
                                                     "steps, the same discs in another summation order (off: as every "
                                                     "RVE result on record)");
}

// The calibrated materials, their bonding rule and sigma_0 into `spec` (errors name the folder,
// file and key).
inline void apply_materials(const MaterialsOptions& o, crackle::specimen::RveSpec& spec) {
    crackle::specimen::with_materials(spec, crackle::specimen::rve_materials_from(o.dir()));
    spec.bonding.installed.target = o.sigma0;
    spec.spatial_order = o.spatial_order;
}

// FNV-1a of a file's bytes: a sweep folder's settings then change when the files do, even in
// the same folder (a recalibration), not only when the folder's name does.
inline std::uint64_t file_digest(const std::string& path) {
    std::uint64_t h = 14695981039346656037ull;
    for (const unsigned char c : crackle::io::read_text_file(path)) h = (h ^ c) * 1099511628211ull;
    return h;
}

// "matrix FILE (digest) fibre FILE (digest) sigma0 PA", of materials resolved by apply_materials.
inline std::string materials_text(const crackle::specimen::RveSpec& spec) {
    const auto& m = spec.materials;
    // The order only when asked, so that folders made before the option resume as they were.
    // The interface reading only when the folder has one, likewise.
    const std::string iface = m.interface_reading.file.empty()
                                  ? std::string()
                                  : fmt::format(" interface_file {} ({:016x})", m.interface_reading.file,
                                                file_digest(m.interface_reading.file));
    return fmt::format("matrix_file {} ({:016x}) fibre_file {} ({:016x}) sigma0 {}{}{}", m.matrix_file,
                       file_digest(m.matrix_file), m.fibre_file, file_digest(m.fibre_file), spec.bonding.installed.target,
                       spec.spatial_order ? " spatial_order 1" : "", iface);
}

// What the RVE was built from and what the installation did, for a run's summary.json.
// The materials' files and sigma0 (a driver's summary); with the RVE, what bonding did too.
inline void set_materials_summary(crackle::io::JsonSummary& js, const crackle::specimen::RveSpec& spec) {
    const auto& m = spec.materials;
    js.set("matrix_file", m.matrix_file).set("fibre_file", m.fibre_file);
    // The values the run used: a file at the same path may have been recalibrated since.
    js.set("matrix_bond_modulus_Pa", m.matrix.bond_modulus).set("matrix_stiffness_ratio", m.matrix.bond_stiffness_ratio);
    js.set("matrix_bond_strength_Pa", m.matrix.tensile_strength).set("fibre_bond_modulus_Pa", m.fibre.bond_modulus);
    js.set("fibre_stiffness_ratio", m.fibre.bond_stiffness_ratio);
    js.set("sigma0_Pa", spec.bonding.installed.target).set("bond_gap_ratio", spec.bonding.gap_ratio);
    js.set("spatial_order", spec.spatial_order ? 1 : 0);
    const auto& r = m.interface_reading;
    js.set("interface_reading", r.name).set("interface_file", r.file.empty() ? std::string("(none)") : r.file);
    js.set("interface_softening_ratio", m.interface.softening_ratio)
        .set("interface_never_fails", std::isinf(m.interface.plastic_displacement_limit) ? 1 : 0)
        .set("interface_strength_basis", crackle::specimen::to_string(r.strength_basis));
}
// The options that give a case process the same materials.
inline std::vector<std::string> materials_args(const MaterialsOptions& o) {
    std::vector<std::string> args{"--parameters", o.parameters, "--sigma0", fmt::format("{}", o.sigma0)};
    if (o.spatial_order) args.push_back("--spatial-order");
    return args;
}
inline void set_materials_summary(crackle::io::JsonSummary& js, const crackle::specimen::RveSpec& spec,
                                  const crackle::specimen::Rve& rve) {
    set_materials_summary(js, spec);
    js.set("wall_stress_before_Pa", rve.bonding.installed.before).set("wall_stress_after_Pa", rve.bonding.installed.after);
    js.set("install_radius_factor", rve.bonding.installed.radius_factor);
    js.set("matrix_bonds", rve.counts.matrix_bonds).set("fibre_bonds", rve.counts.fibre_bonds);
    js.set("interface_pairs", rve.counts.interface_pairs).set("extra_bonds", rve.bonding.extra_bonds);
}

}  // namespace examples
