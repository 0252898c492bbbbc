#pragma once
// Uniaxial compression between two rigid, frictionless platens (paper 3.1, Fig 5a): two walls
// are placed touching the specimen's extreme particles on either side of the loading axis and
// move toward each other at a constant velocity each; the lateral sides are free.
//
//   protocol::UniaxialCompression test(model, {.wall_velocity = 0.05, .target_strain = 1e-3});
//   model.use_critical_fraction(0.5);   // after the walls exist: they add stiffness
//   const auto r = test.run();          // r.youngs_modulus, r.poisson_ratio, r.records, ...
//
// Each record holds the platen stress (mean normal force of the two walls over the loaded
// cross-section, compression positive), the axial and lateral strain of the least-squares
// affine fit of the displacements of the interior particles (measure/strain.hpp; compression
// positive, so lateral strain is negative when the specimen bulges), the kinetic and strain
// energy and their ratio (the quasi-static indicator) and the pairs broken so far.
//
// A thin wrapper over the load-test pipeline: a Platens loading (loading/platens.hpp) run as
// one stage by single_stage.hpp (run_load_test, the elastic-window fit, the common part of
// the result); this file adds only the platens' numbers. Walls already in
// the model are refused unless remove_existing_walls says to take them out.
//
// The run stops at a target platen strain (wall approach over the initial gap), or once the
// stress has fallen below a fraction of its peak (the paper's failure criterion, 80 %), or
// after max_steps. E is the least-squares slope of stress against interior axial strain over
// an elastic window of the records before the peak; nu = -(slope of lateral against axial
// strain) over the same records. A run whose kinetic/strain energy ratio exceeds a threshold
// in that window was loaded too fast to be quasi-static: the result says so and carries a
// warning (nothing is printed; progress goes to options.on_progress).
//
// The protocol never chooses the time step: set it on the model (set_time_step or
// use_critical_fraction), preferably after constructing the protocol so it sees the wall
// springs (the model re-checks it at the first step in any case).
#include "crackle/core/error.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/progress.hpp"
#include "crackle/protocol/load_test.hpp"
#include "crackle/protocol/loading/platens.hpp"
#include "crackle/protocol/single_stage.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace crackle::protocol {

struct UniaxialCompressionOptions {
    int axis = 1;                  // loading axis: 0 x, 1 y (2 z in 3D); walls on its - and + sides
    double wall_velocity = 5e-3;   // m/s of each wall (the paper's 5 mm/s); approach speed is twice this
    double wall_stiffness = 0.0;   // N/m per particle contact; 0: the largest normal stiffness of any pair
    double target_strain = 0.01;   // stop at this platen strain (wall approach / initial gap), in (0, 1)
    double stop_fraction = 0.8;    // stop when the stress falls below this x peak; 0 never
    int post_peak_records = 3;     // ... for this many records in a row (a single noisy record does not)
    double window_lo = 0.1;        // elastic window, as fractions of the basis below
    double window_hi = 0.5;
    ElasticWindowBasis window_basis = ElasticWindowBasis::automatic;
    double interior_margin = 0.2;  // strain from particles this fraction of the size away from every side
    double cross_section = 0.0;    // m^2 the platen force acts on; 0: the particles' lateral extent
                                   // (edge to edge) x unit thickness in 2D, the product of the extents in 3D
    std::int64_t record_every = 0;  // steps between records; 0: about 400 records up to the target strain
    double quasi_static_threshold = 1e-2;  // largest kinetic/strain energy ratio allowed in the window
    std::int64_t max_steps = 0;    // 0: no limit beyond the target strain
    double step_limit = 1e9;       // a run estimated to need more steps is refused up front
    bool remove_existing_walls = false;  // false: walls already in the model are refused
    std::filesystem::path csv{};   // written as the run goes, one row per record; empty: no file
    std::string label = "compression";
    ProgressCallback on_progress{};  // e.g. progress_lines(stderr) (protocol/progress_lines.hpp)
    bool progress = true;          // false: on_progress is not called
    // Deprecated, kept for callers outside the protocol: the library no longer prints.
    // Warnings are in the result; pass on_progress for progress lines.
    bool warn = true;
    io::ProgressOptions progress_options{};
    CheckpointOptions checkpoint{};  // checkpoints and resume (load_test.hpp)
};

// One record. Strain and stress compression positive.
struct CompressionRecord : LoadRecord {
    double platen_strain = 0.0;    // wall approach / initial gap
    double axial_strain = 0.0;     // -eps_aa of the interior affine fit
    double lateral_strain = 0.0;   // -eps_ll (mean over lateral axes in 3D): negative when bulging
    double stress = 0.0;           // Pa, mean of the two walls
    double stress_lower = 0.0;     // Pa, the wall on the - side
    double stress_upper = 0.0;     // Pa, the wall on the + side
};

// The common part (stop, steps, times, window, warnings, counts) is SingleStageReport's.
struct CompressionResult : SingleStageReport {
    double youngs_modulus = std::numeric_limits<double>::quiet_NaN();  // Pa
    double poisson_ratio = std::numeric_limits<double>::quiet_NaN();
    LinearFit stress_fit;   // stress against axial strain over the window
    LinearFit lateral_fit;  // lateral against axial strain over the window
    double peak_stress = 0.0;          // Pa, the largest record (what calibration fits)
    double peak_stress_any_step = 0.0; // Pa, the largest at any step (>= peak_stress; for comparison)
    double peak_axial_strain = 0.0;    // interior axial strain at the peak
    double peak_platen_strain = 0.0;
    double final_axial_strain = 0.0;
    double final_platen_strain = 0.0;
    double window_lo = 0.0, window_hi = 0.0;  // as asked
    std::size_t bonds = 0;         // active bonds (pairs of bond laws) at the start
    double cross_section = 0.0;    // m^2 used for stress
    double initial_gap = 0.0;      // m between the walls
    double wall_velocity = 0.0;    // m/s of each wall
    double wall_stiffness = 0.0;   // N/m
    double target_strain = 0.0;
    std::vector<CompressionRecord> records;
};

template <class M>
class UniaxialCompression {
public:
    static constexpr int D = M::dim;

    // Validates the options, places the two walls touching the extreme particles, picks the
    // interior particles and keeps the reference positions (the displacements are from now).
    UniaxialCompression(M& model, UniaxialCompressionOptions opt)
        : model_(model), opt_(validated(std::move(opt))), platens_(model, platen_options(opt_)) {
        model_.for_each_pair_set([&](const auto& set) {
            using Law = std::remove_cvref_t<decltype(set.law)>;
            if constexpr (Law::source == PairSource::bonds) bonds_ += set.active_count();
        });
    }

    std::size_t lower_wall() const { return platens_.lower_wall(); }
    std::size_t upper_wall() const { return platens_.upper_wall(); }
    const std::vector<std::uint32_t>& interior() const { return platens_.interior(); }
    double initial_gap() const { return platens_.initial_gap(); }
    double cross_section() const { return platens_.cross_section(); }
    double wall_stiffness() const { return platens_.wall_stiffness(); }
    const UniaxialCompressionOptions& options() const { return opt_; }
    // Set once the run folder exists (it holds the checkpoint), before run().
    void set_checkpoint(CheckpointOptions c) { opt_.checkpoint = std::move(c); }
    double platen_strain() const { return platens_.platen_strain(); }

    CompressionResult run() {
        auto run = run_single_stage(model_, platens_, platens_.monitor(), opt_, "compression", "axial_strain");
        const auto& t = run.records();
        CompressionResult res;
        fill_report(res, run, opt_.quasi_static_threshold, opt_.label,
                    "no E or nu (record more often or widen the window)",
                    fmt::format("E and nu include inertia. Lower the wall velocity ({} m/s).", opt_.wall_velocity));
        res.particles = model_.size();
        res.bonds = bonds_;
        res.interior_particles = platens_.interior().size();
        res.cross_section = platens_.cross_section();
        res.initial_gap = platens_.initial_gap();
        res.wall_velocity = opt_.wall_velocity;
        res.wall_stiffness = platens_.wall_stiffness();
        res.target_strain = opt_.target_strain;
        res.records = records(t);
        const auto& peak = res.records[run.stage().peak_record];
        res.peak_stress = peak.stress;
        res.peak_stress_any_step = run.stage().step_peak_stress;
        res.peak_axial_strain = peak.axial_strain;
        res.peak_platen_strain = peak.platen_strain;
        res.broken_pairs = res.records.back().broken_pairs;
        res.final_axial_strain = res.records.back().axial_strain;
        res.final_platen_strain = res.records.back().platen_strain;
        res.window_lo = opt_.window_lo;
        res.window_hi = opt_.window_hi;
        res.stress_fit = fit_columns(t, run.window.rows, "axial_strain", "stress_Pa");
        res.lateral_fit = fit_columns(t, run.window.rows, "axial_strain", "lateral_strain");
        res.youngs_modulus = res.stress_fit.slope;
        res.poisson_ratio = -res.lateral_fit.slope;
        return res;
    }

private:
    static UniaxialCompressionOptions validated(UniaxialCompressionOptions o) {
        if (o.axis < 0 || o.axis >= D) throw_invalid("compression axis", o.axis, fmt::format("must lie in [0, {}]", D - 1));
        require_positive("compression wall_velocity (m/s)", o.wall_velocity);
        require_non_negative("compression wall_stiffness (N/m)", o.wall_stiffness);
        require_non_negative("compression cross_section (m^2)", o.cross_section);
        validate_single_stage(o, "compression");
        return o;
    }
    static PlatenOptions platen_options(const UniaxialCompressionOptions& o) {
        return {o.axis, o.wall_velocity, o.wall_stiffness, o.cross_section, o.interior_margin, o.label,
                o.remove_existing_walls};
    }
    static std::vector<CompressionRecord> records(const RecordTable& t) {
        return read_records<CompressionRecord>(t, {{"platen_strain", &CompressionRecord::platen_strain},
                                     {"axial_strain", &CompressionRecord::axial_strain},
                                     {"lateral_strain", &CompressionRecord::lateral_strain},
                                     {"stress_Pa", &CompressionRecord::stress},
                                     {"stress_lower_Pa", &CompressionRecord::stress_lower},
                                     {"stress_upper_Pa", &CompressionRecord::stress_upper}});
    }

    M& model_;
    UniaxialCompressionOptions opt_;
    Platens<M> platens_;
    std::size_t bonds_ = 0;
};

// The result's numbers into a flat summary.json (keys with units in their names).
inline void add_to_summary(io::JsonSummary& s, const CompressionResult& r) {
    add_to_summary(s, static_cast<const SingleStageReport&>(r));
    s.set("E_Pa", r.youngs_modulus)
        .set("nu", r.poisson_ratio)
        .set("E_fit_r2", r.stress_fit.r2)
        .set("nu_fit_r2", r.lateral_fit.r2)
        .set("peak_stress_Pa", r.peak_stress)
        .set("peak_stress_any_step_Pa", r.peak_stress_any_step)
        .set("peak_axial_strain", r.peak_axial_strain)
        .set("peak_platen_strain", r.peak_platen_strain)
        .set("final_axial_strain", r.final_axial_strain)
        .set("final_platen_strain", r.final_platen_strain)
        .set("window_lo", r.window_lo)
        .set("window_hi", r.window_hi)
        .set("bonds", r.bonds)
        .set("cross_section_m2", r.cross_section)
        .set("initial_gap_m", r.initial_gap)
        .set("wall_velocity_m_s", r.wall_velocity)
        .set("wall_stiffness_N_m", r.wall_stiffness)
        .set("target_strain", r.target_strain)
        .set("records", r.records.size());
}

}  // namespace crackle::protocol
