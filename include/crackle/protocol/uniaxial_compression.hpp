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
// The run stops at a target platen strain (wall approach over the initial gap), or once the
// stress has fallen below a fraction of its peak (the paper's failure criterion, 80 %), or
// after max_steps. E is the least-squares slope of stress against interior axial strain over
// an elastic window of the records before the peak; nu = -(slope of lateral against axial
// strain) over the same records. A run whose kinetic/strain energy ratio exceeds a threshold
// in that window was loaded too fast to be quasi-static: the result says so and a warning is
// printed.
//
// The protocol never chooses the time step: set it on the model (set_time_step or
// use_critical_fraction), preferably after constructing the protocol so it sees the wall
// springs (the model re-checks it at the first step in any case).
#include "crackle/boundary/wall.hpp"
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/progress.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/measure/strain.hpp"
#include "crackle/protocol/load_test_common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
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
    std::filesystem::path csv{};   // written as the run goes, one row per record; empty: no file
    std::string label = "compression";
    bool progress = true;          // io::Progress lines on stderr
    bool warn = true;              // print a warning on stderr when loaded too fast
    io::ProgressOptions progress_options{};
};

// One record. Strain and stress compression positive.
struct CompressionRecord {
    std::int64_t step = 0;         // steps since the protocol started
    double time = 0.0;             // s since the protocol started
    double platen_strain = 0.0;    // wall approach / initial gap
    double axial_strain = 0.0;     // -eps_aa of the interior affine fit
    double lateral_strain = 0.0;   // -eps_ll (mean over lateral axes in 3D): negative when bulging
    double stress = 0.0;           // Pa, mean of the two walls
    double stress_lower = 0.0;     // Pa, the wall on the - side
    double stress_upper = 0.0;     // Pa, the wall on the + side
    double kinetic_energy = 0.0;   // J (per unit thickness in 2D)
    double strain_energy = 0.0;    // J, pairs and wall contacts
    double energy_ratio = 0.0;     // kinetic / strain (infinity while nothing is strained)
    std::size_t broken_pairs = 0;  // pairs removed since the start
    double fit_residual = 0.0;     // m, rms misfit of the affine fit (non-affine motion)
};

struct CompressionResult {
    double youngs_modulus = std::numeric_limits<double>::quiet_NaN();  // Pa
    double poisson_ratio = std::numeric_limits<double>::quiet_NaN();
    LinearFit stress_fit;   // stress against axial strain over the window
    LinearFit lateral_fit;  // lateral against axial strain over the window
    double peak_stress = 0.0;          // Pa
    double peak_axial_strain = 0.0;    // interior axial strain at the peak
    double peak_platen_strain = 0.0;
    double final_axial_strain = 0.0;
    double final_platen_strain = 0.0;
    ElasticWindowBasis window_basis = ElasticWindowBasis::automatic;  // the one used
    double window_lo = 0.0, window_hi = 0.0;                      // as asked
    double window_strain_lo = 0.0, window_strain_hi = 0.0;        // axial strains of the records used
    std::size_t window_records = 0;
    double max_energy_ratio = std::numeric_limits<double>::quiet_NaN();  // in the window
    double quasi_static_threshold = 0.0;
    bool quasi_static = false;  // false: loaded too fast (or no window to judge it by)
    StopReason stop = StopReason::target_strain;
    std::int64_t steps = 0;
    double simulated_time = 0.0;   // s
    double wall_seconds = 0.0;     // s of computer time in run()
    double dt = 0.0;               // s, at the end of the run
    double critical_dt = 0.0;      // s, of the unscaled masses
    std::size_t particles = 0;
    std::size_t bonds = 0;         // active bonds (pairs of bond laws) at the start
    std::size_t broken_pairs = 0;
    std::size_t interior_particles = 0;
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
    UniaxialCompression(M& model, UniaxialCompressionOptions opt) : model_(model), opt_(std::move(opt)) {
        validate();
        const auto& p = model_.particles();
        if (p.size() < static_cast<std::size_t>(D + 1))
            throw InvalidArgument(fmt::format("UniaxialCompression: the model holds {} particles", p.size()));
        const int a = opt_.axis;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        Vec<D> elo = Vec<D>::Constant(lo), ehi = Vec<D>::Constant(hi);
        for (std::size_t i = 0; i < p.size(); ++i) {
            lo = std::min(lo, p.position[i][a] - p.radius[i]);
            hi = std::max(hi, p.position[i][a] + p.radius[i]);
            elo = elo.cwiseMin((p.position[i].array() - p.radius[i]).matrix());
            ehi = ehi.cwiseMax((p.position[i].array() + p.radius[i]).matrix());
        }
        gap0_ = hi - lo;
        if (opt_.cross_section > 0.0) {
            area_ = opt_.cross_section;
        } else {
            area_ = D == 2 ? Ball<2>::thickness : 1.0;
            for (int d = 0; d < D; ++d)
                if (d != a) area_ *= ehi[d] - elo[d];
        }
        double k = opt_.wall_stiffness;
        if (k == 0.0) {
            model_.for_each_pair_set([&](const auto& set) {
                for (std::size_t j = 0; j < set.size(); ++j)
                    if (!set.removed[j]) k = std::max(k, set.law.stiffness(set.params[j], set.state[j]).normal);
            });
            if (!(k > 0.0))
                throw InvalidArgument("UniaxialCompression: no pair has a normal stiffness to take the wall "
                                      "stiffness from; set options.wall_stiffness (N/m)");
        }
        stiffness_ = k;
        Vec<D> e = Vec<D>::Zero();
        e[a] = 1.0;
        Vec<D> at_lo = elo, at_hi = elo;
        at_lo[a] = lo;
        at_hi[a] = hi;
        auto lower = make_wall<D>(opt_.label + "_lower", at_lo, e, k);
        auto upper = make_wall<D>(opt_.label + "_upper", at_hi, -e, k);
        lower.velocity = opt_.wall_velocity * e;
        upper.velocity = -opt_.wall_velocity * e;
        lower_ = model_.add_wall(std::move(lower));
        upper_ = model_.add_wall(std::move(upper));
        reference_ = p.position;
        interior_ = measure::interior_particles<D>(reference_, opt_.interior_margin);
        model_.for_each_pair_set([&](const auto& set) {
            using Law = std::remove_cvref_t<decltype(set.law)>;
            if constexpr (Law::source == PairSource::bonds) bonds_ += set.active_count();
        });
        removals0_ = removals();
        step0_ = model_.step_count();
        time0_ = model_.time();
    }

    std::size_t lower_wall() const { return lower_; }
    std::size_t upper_wall() const { return upper_; }
    const std::vector<std::uint32_t>& interior() const { return interior_; }
    double initial_gap() const { return gap0_; }
    double cross_section() const { return area_; }
    double wall_stiffness() const { return stiffness_; }
    const UniaxialCompressionOptions& options() const { return opt_; }

    // Wall approach over the initial gap.
    double platen_strain() const {
        const auto& lw = model_.walls()[lower_];
        const auto& uw = model_.walls()[upper_];
        return 1.0 - (uw.point[opt_.axis] - lw.point[opt_.axis]) / gap0_;
    }

    // The current state as a record (wall forces as of the last step).
    CompressionRecord measure() const {
        const auto& p = model_.particles();
        CompressionRecord r;
        r.step = model_.step_count() - step0_;
        r.time = model_.time() - time0_;
        r.platen_strain = platen_strain();
        const auto fit = measure::affine_fit<D>(std::span<const Vec<D>>(reference_),
                                                std::span<const Vec<D>>(p.position),
                                                std::span<const std::uint32_t>(interior_));
        const int a = opt_.axis;
        r.axial_strain = -fit.strain(a, a);
        double lat = 0.0;
        for (int d = 0; d < D; ++d)
            if (d != a) lat += fit.strain(d, d);
        r.lateral_strain = -lat / (D - 1);
        r.fit_residual = fit.rms_residual;
        r.stress_lower = model_.walls()[lower_].normal_force() / area_;
        r.stress_upper = model_.walls()[upper_].normal_force() / area_;
        r.stress = 0.5 * (r.stress_lower + r.stress_upper);
        r.kinetic_energy = measure::kinetic_energy(model_);
        r.strain_energy = measure::strain_energy(model_);
        r.energy_ratio = r.strain_energy > 0.0 ? r.kinetic_energy / r.strain_energy
                                               : (r.kinetic_energy > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
        r.broken_pairs = removals() - removals0_;
        return r;
    }

    CompressionResult run() {
        const auto t_start = std::chrono::steady_clock::now();
        check_time_step();
        const double dt = model_.dt();
        const double approach = 2.0 * opt_.wall_velocity * dt;  // m per step at the start's dt
        const auto estimate = static_cast<std::int64_t>(std::ceil(opt_.target_strain * gap0_ / approach - 1e-9));
        const std::int64_t every = opt_.record_every > 0 ? opt_.record_every : std::max<std::int64_t>(1, estimate / 400);
        const std::int64_t limit = opt_.max_steps > 0 ? opt_.max_steps : std::numeric_limits<std::int64_t>::max();

        std::optional<io::CsvWriter> csv;
        if (!opt_.csv.empty())
            csv.emplace(opt_.csv, std::vector<std::string>{"step", "time_s", "platen_strain", "axial_strain",
                                                           "lateral_strain", "stress_Pa", "stress_lower_Pa",
                                                           "stress_upper_Pa", "kinetic_J", "strain_J",
                                                           "kinetic_over_strain", "broken_pairs", "fit_residual_m"});
        auto popt = opt_.progress_options;
        popt.quiet = popt.quiet || !opt_.progress;
        io::Progress progress(opt_.label, static_cast<long>(std::min(estimate, limit)), stderr, popt);

        CompressionResult res;
        auto& rec = res.records;
        std::size_t peak = 0;
        int below = 0;
        auto take = [&] {
            rec.push_back(measure());
            const auto& r = rec.back();
            if (csv)
                csv->row(r.step, r.time, r.platen_strain, r.axial_strain, r.lateral_strain, r.stress, r.stress_lower,
                         r.stress_upper, r.kinetic_energy, r.strain_energy, r.energy_ratio, r.broken_pairs,
                         r.fit_residual);
            if (r.stress > rec[peak].stress) peak = rec.size() - 1;
            const double pk = rec[peak].stress;
            below = (opt_.stop_fraction > 0.0 && pk > 0.0 && r.stress < opt_.stop_fraction * pk) ? below + 1 : 0;
        };
        take();
        std::int64_t s = 0;
        for (;;) {
            model_.step();
            ++s;
            const bool at_target = platen_strain() >= opt_.target_strain;
            const bool at_limit = s >= limit;
            if (s % every == 0 || at_target || at_limit) {
                take();
                const auto& r = rec.back();
                progress.update(static_cast<long>(s),
                                fmt::format("strain={:.3e} stress={:.4g} MPa KE/SE={:.1e} broken={}", r.axial_strain,
                                            r.stress * 1e-6, r.energy_ratio, r.broken_pairs));
            }
            if (below >= opt_.post_peak_records) { res.stop = StopReason::post_peak; break; }
            if (at_target) { res.stop = StopReason::target_strain; break; }
            if (at_limit) { res.stop = StopReason::max_steps; break; }
        }
        progress.finish(fmt::format("stopped: {}", to_string(res.stop)));

        res.steps = s;
        res.simulated_time = model_.time() - time0_;
        res.dt = model_.dt();
        res.critical_dt = model_.time_step_report().critical;
        res.particles = model_.size();
        res.bonds = bonds_;
        res.broken_pairs = rec.back().broken_pairs;
        res.interior_particles = interior_.size();
        res.cross_section = area_;
        res.initial_gap = gap0_;
        res.wall_velocity = opt_.wall_velocity;
        res.wall_stiffness = stiffness_;
        res.target_strain = opt_.target_strain;
        res.peak_stress = rec[peak].stress;
        res.peak_axial_strain = rec[peak].axial_strain;
        res.peak_platen_strain = rec[peak].platen_strain;
        res.final_axial_strain = rec.back().axial_strain;
        res.final_platen_strain = rec.back().platen_strain;
        analyse(res, peak);
        res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        if (opt_.warn) {
            if (res.window_records < 2)
                fmt::print(stderr, "warning: [{}] only {} record(s) in the elastic window: no E or nu (record more "
                                   "often or widen the window)\n", opt_.label, res.window_records);
            else if (!res.quasi_static)
                fmt::print(stderr,
                           "warning: [{}] loaded too fast: kinetic/strain energy ratio reached {:.3g} in the elastic "
                           "window (threshold {:.3g}); E and nu include inertia. Lower the wall velocity ({} m/s).\n",
                           opt_.label, res.max_energy_ratio, res.quasi_static_threshold, opt_.wall_velocity);
        }
        return res;
    }

private:
    void validate() const {
        if (opt_.axis < 0 || opt_.axis >= D) throw_invalid("compression axis", opt_.axis, fmt::format("must lie in [0, {}]", D - 1));
        require_positive("compression wall_velocity (m/s)", opt_.wall_velocity);
        require_non_negative("compression wall_stiffness (N/m)", opt_.wall_stiffness);
        if (!(opt_.target_strain > 0.0 && opt_.target_strain < 1.0))
            throw_invalid("compression target_strain", opt_.target_strain, "must lie in (0, 1)");
        require_in_range("compression stop_fraction", opt_.stop_fraction, 0.0, 1.0);
        if (opt_.post_peak_records < 1) throw_invalid("compression post_peak_records", opt_.post_peak_records, "must be >= 1");
        if (!(opt_.window_lo >= 0.0 && opt_.window_lo < opt_.window_hi && opt_.window_hi <= 1.0))
            throw InvalidArgument(fmt::format("invalid compression elastic window [{}, {}]: need 0 <= lo < hi <= 1",
                                              opt_.window_lo, opt_.window_hi));
        require_non_negative("compression cross_section (m^2)", opt_.cross_section);
        if (opt_.record_every < 0) throw_invalid("compression record_every", static_cast<double>(opt_.record_every), "must be >= 0");
        if (opt_.max_steps < 0) throw_invalid("compression max_steps", static_cast<double>(opt_.max_steps), "must be >= 0");
        require_positive("compression quasi_static_threshold", opt_.quasi_static_threshold);
    }

    // Only that there is one. Whether it suits the platens the model checks itself: the walls
    // made it dirty, so its first step rebuilds and re-applies the time step (a fraction of the
    // critical step is recomputed with the wall springs; a fixed dt above it is refused).
    void check_time_step() const {
        if (!(model_.dt() > 0.0))
            throw InvalidArgument("UniaxialCompression::run: no time step set; call set_time_step or "
                                  "use_critical_fraction after constructing the protocol (its walls add stiffness)");
    }

    std::size_t removals() const {
        if constexpr (M::has_events) return model_.events().removals();
        else return 0;
    }

    void analyse(CompressionResult& res, std::size_t peak) const {
        const auto& rec = res.records;
        auto basis = opt_.window_basis;
        if (basis == ElasticWindowBasis::automatic)
            basis = res.stop == StopReason::post_peak ? ElasticWindowBasis::peak_stress : ElasticWindowBasis::max_strain;
        res.window_basis = basis;
        res.window_lo = opt_.window_lo;
        res.window_hi = opt_.window_hi;
        res.quasi_static_threshold = opt_.quasi_static_threshold;
        double ref = 0.0;
        if (basis == ElasticWindowBasis::peak_stress) ref = rec[peak].stress;
        else
            for (std::size_t i = 0; i <= peak; ++i) ref = std::max(ref, rec[i].axial_strain);
        std::vector<double> ea, el, sg;
        double ratio = 0.0;
        res.window_strain_lo = std::numeric_limits<double>::infinity();
        res.window_strain_hi = -res.window_strain_lo;
        for (std::size_t i = 0; i <= peak; ++i) {
            const double v = basis == ElasticWindowBasis::peak_stress ? rec[i].stress : rec[i].axial_strain;
            if (!(ref > 0.0) || v < opt_.window_lo * ref || v > opt_.window_hi * ref) continue;
            ea.push_back(rec[i].axial_strain);
            el.push_back(rec[i].lateral_strain);
            sg.push_back(rec[i].stress);
            ratio = std::max(ratio, rec[i].energy_ratio);
            res.window_strain_lo = std::min(res.window_strain_lo, rec[i].axial_strain);
            res.window_strain_hi = std::max(res.window_strain_hi, rec[i].axial_strain);
        }
        res.window_records = ea.size();
        if (ea.empty()) res.window_strain_lo = res.window_strain_hi = std::numeric_limits<double>::quiet_NaN();
        res.stress_fit = fit_line(ea, sg);
        res.lateral_fit = fit_line(ea, el);
        res.youngs_modulus = res.stress_fit.slope;
        res.poisson_ratio = -res.lateral_fit.slope;
        res.max_energy_ratio = ea.empty() ? std::numeric_limits<double>::quiet_NaN() : ratio;
        res.quasi_static = ea.size() >= 2 && ratio <= opt_.quasi_static_threshold;
    }

    M& model_;
    UniaxialCompressionOptions opt_;
    std::size_t lower_ = 0, upper_ = 0;
    double gap0_ = 0.0, area_ = 0.0, stiffness_ = 0.0;
    std::vector<Vec<D>> reference_;
    std::vector<std::uint32_t> interior_;
    std::size_t bonds_ = 0, removals0_ = 0;
    std::int64_t step0_ = 0;
    double time0_ = 0.0;
};

// The result's numbers into a flat summary.json (keys with units in their names).
inline void add_to_summary(io::JsonSummary& s, const CompressionResult& r) {
    s.set("E_Pa", r.youngs_modulus)
        .set("nu", r.poisson_ratio)
        .set("E_fit_r2", r.stress_fit.r2)
        .set("nu_fit_r2", r.lateral_fit.r2)
        .set("peak_stress_Pa", r.peak_stress)
        .set("peak_axial_strain", r.peak_axial_strain)
        .set("peak_platen_strain", r.peak_platen_strain)
        .set("final_axial_strain", r.final_axial_strain)
        .set("final_platen_strain", r.final_platen_strain)
        .set("window_basis", to_string(r.window_basis))
        .set("window_lo", r.window_lo)
        .set("window_hi", r.window_hi)
        .set("window_strain_lo", r.window_strain_lo)
        .set("window_strain_hi", r.window_strain_hi)
        .set("window_records", r.window_records)
        .set("max_energy_ratio", r.max_energy_ratio)
        .set("quasi_static_threshold", r.quasi_static_threshold)
        .set("quasi_static", r.quasi_static ? 1 : 0)
        .set("stop_reason", to_string(r.stop))
        .set("steps", r.steps)
        .set("simulated_time_s", r.simulated_time)
        .set("wall_s", r.wall_seconds)
        .set("dt_s", r.dt)
        .set("critical_dt_s", r.critical_dt)
        .set("particles", r.particles)
        .set("bonds", r.bonds)
        .set("broken_pairs", r.broken_pairs)
        .set("interior_particles", r.interior_particles)
        .set("cross_section_m2", r.cross_section)
        .set("initial_gap_m", r.initial_gap)
        .set("wall_velocity_m_s", r.wall_velocity)
        .set("wall_stiffness_N_m", r.wall_stiffness)
        .set("target_strain", r.target_strain)
        .set("records", r.records.size());
}

}  // namespace crackle::protocol
