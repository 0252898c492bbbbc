#pragma once
// Direct (simple) shear by prescribed boundary-particle velocities (paper 3.1, Fig 5b, 2D):
// the particles of the specimen's outer layer (any part of the disc within `boundary_layer`
// of the bounding box of the discs) are fixed (fix_all) and driven with the velocity field
// of simple shear about the centre line, v_x = gdot (y - y_c), v_y = 0, spin -gdot/2 (the
// field's rigid rotation), so the boundary follows an affine simple shear exactly and the
// interior is sheared through the bonds.
//
//   protocol::DirectShear test(model, {.shear_rate = 1e3, .target_strain = 1e-3});
//   model.use_critical_fraction(0.8);
//   const auto r = test.run();          // r.shear_modulus, r.peak_shear_stress, r.records
//
// Measured in each record:
//  - shear strain gamma = 2 eps_xy of the least-squares affine fit of the interior particles'
//    displacements (measure/strain.hpp; interior = centres a margin fraction from every side);
//  - shear stress: the average (Love-Weber) stress of the interior box (the centres' box shrunk
//    by the same margin), sum over pairs of -f_j (x) (x_j - x_i) weighted by the fraction of
//    the branch vector inside the box, over the box area (tension positive; sigma_xy > 0 for
//    gamma > 0). Interior, not boundary reactions: the
//    fixed layer and the corners carry non-affine forces that the reactions would include;
//  - kinetic energy (all particles), strain energy (all pairs) and their ratio, the
//    quasi-static indicator as in the compression protocol.
// G is the least-squares slope of shear stress against interior gamma over an elastic window
// of the records before the peak (window rules as in UniaxialCompression); the peak shear
// stress and its strain are reported. A run whose energy ratio in the window exceeds the
// threshold was loaded too fast: the result says so and a warning is printed.
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/io/csv.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/progress.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/measure/strain.hpp"
#include "crackle/protocol/load_test_common.hpp"
#include "crackle/storage/soa_particles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle::protocol {

struct DirectShearOptions {
    double shear_rate = 0.0;          // 1/s, engineering gamma-dot; 0: 2 boundary_velocity / height
    double boundary_velocity = 5e-3;  // m/s of the top and bottom layers (opposite), the paper's 5 mm/s
    double target_strain = 2e-3;      // stop at this imposed gamma (gdot x time)
    double boundary_layer = 0.0;      // m; 0: the largest particle diameter
    double stop_fraction = 0.0;       // stop when the shear stress falls below this x peak; 0 never
    int post_peak_records = 3;
    double window_lo = 0.1;           // elastic window, fractions of the basis (as in compression)
    double window_hi = 0.5;
    ElasticWindowBasis window_basis = ElasticWindowBasis::automatic;
    double interior_margin = 0.2;     // strain and stress region: this fraction of the size in from each side
    std::int64_t record_every = 0;    // 0: about 400 records up to the target strain
    double quasi_static_threshold = 1e-2;
    std::int64_t max_steps = 0;       // 0: no limit beyond the target strain
    std::filesystem::path csv{};
    std::string label = "shear";
    bool progress = true;
    bool warn = true;
    io::ProgressOptions progress_options{};
};

struct ShearRecord {
    std::int64_t step = 0;
    double time = 0.0;
    double imposed_strain = 0.0;  // gdot x time: the boundary's gamma
    double shear_strain = 0.0;    // 2 eps_xy of the interior fit
    double strain_xx = 0.0, strain_yy = 0.0;  // interior fit, tension positive (dilatancy)
    double shear_stress = 0.0;    // Pa, sigma_xy of the interior
    double stress_xx = 0.0, stress_yy = 0.0;  // Pa, tension positive
    double kinetic_energy = 0.0, strain_energy = 0.0, energy_ratio = 0.0;
    std::size_t broken_pairs = 0;
    double fit_residual = 0.0;
};

struct ShearResult {
    double shear_modulus = std::numeric_limits<double>::quiet_NaN();  // Pa
    LinearFit stress_fit;  // shear stress against interior gamma over the window
    double peak_shear_stress = 0.0, peak_shear_strain = 0.0, peak_imposed_strain = 0.0;
    double final_shear_strain = 0.0, final_imposed_strain = 0.0;
    ElasticWindowBasis window_basis = ElasticWindowBasis::automatic;
    double window_strain_lo = 0.0, window_strain_hi = 0.0;
    std::size_t window_records = 0;
    double max_energy_ratio = std::numeric_limits<double>::quiet_NaN();
    double quasi_static_threshold = 0.0;
    bool quasi_static = false;
    StopReason stop = StopReason::target_strain;
    std::int64_t steps = 0;
    double simulated_time = 0.0, wall_seconds = 0.0, dt = 0.0, critical_dt = 0.0;
    double shear_rate = 0.0;  // 1/s
    std::size_t particles = 0, boundary_particles = 0, interior_particles = 0, broken_pairs = 0;
    double region_area = 0.0;  // m^2 of the interior box (unit thickness)
    std::vector<ShearRecord> records;
};

template <class M>
class DirectShear {
public:
    static constexpr int D = M::dim;
    static_assert(D == 2, "DirectShear: the simple-shear boundary field is written for 2D");

    // Picks boundary and interior particles from the current state, fixes the boundary and
    // gives it the simple-shear velocity field (the displacements are from now).
    DirectShear(M& model, DirectShearOptions opt) : model_(model), opt_(std::move(opt)) {
        validate();
        auto& p = model_.particles();
        if (p.size() < 8) throw InvalidArgument(fmt::format("DirectShear: the model holds {} particles", p.size()));
        Vec<2> lo = Vec<2>::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
        double rmax = 0.0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            lo = lo.cwiseMin((p.position[i].array() - p.radius[i]).matrix());
            hi = hi.cwiseMax((p.position[i].array() + p.radius[i]).matrix());
            rmax = std::max(rmax, p.radius[i]);
        }
        const double layer = opt_.boundary_layer > 0.0 ? opt_.boundary_layer : 2.0 * rmax;
        height_ = hi.y() - lo.y();
        yc_ = 0.5 * (lo.y() + hi.y());
        rate_ = opt_.shear_rate > 0.0 ? opt_.shear_rate : 2.0 * opt_.boundary_velocity / height_;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec<2>& x = p.position[i];
            const double r = p.radius[i];
            if (x.x() - r < lo.x() + layer || x.x() + r > hi.x() - layer || x.y() - r < lo.y() + layer ||
                x.y() + r > hi.y() - layer)
                boundary_.push_back(static_cast<std::uint32_t>(i));
        }
        reference_ = p.position;
        interior_ = measure::interior_particles<2>(reference_, opt_.interior_margin);
        const auto box = measure::bounding_box<2>(std::span<const Vec<2>>(reference_));
        region_ = box;
        const Vec<2> m = opt_.interior_margin * box.extent();
        region_.lo += m;
        region_.hi -= m;
        area_ = region_.extent().prod() * Ball<2>::thickness;
        for (const auto i : interior_)
            if (std::binary_search(boundary_.begin(), boundary_.end(), i))
                throw InvalidArgument("DirectShear: interior and boundary particles overlap; raise interior_margin "
                                      "or lower boundary_layer");
        for (const auto i : boundary_) {
            p.fixity[i] = fix_all;
            p.velocity[i] = Vec<2>(rate_ * (p.position[i].y() - yc_), 0.0);
            if constexpr (M::has_rotation) p.spin[i] = -0.5 * rate_;
        }
        step0_ = model_.step_count();
        time0_ = model_.time();
        removals0_ = removals();
    }

    const std::vector<std::uint32_t>& boundary() const { return boundary_; }
    const std::vector<std::uint32_t>& interior() const { return interior_; }
    double shear_rate() const { return rate_; }
    double region_area() const { return area_; }

    // Average stress of the interior box: each pair's -f_j (x) l weighted by the fraction of
    // its branch vector l = x_j - x_i inside the box (exact for a homogeneous field, where a
    // 0/1 count of the pairs by contact point is off by the rows the box edges happen to cut).
    measure::Tensor<2> interior_stress() const {
        measure::Tensor<2> s = measure::Tensor<2>::Zero();
        const auto& p = model_.particles();
        model_.for_each_pair_set([&](const auto& set) {
            using Law = std::remove_cvref_t<decltype(set.law)>;
            for (std::size_t k = 0; k < set.size(); ++k) {
                if (set.removed[k]) continue;
                const auto i = set.first[k], j = set.second[k];
                const double w = inside_fraction(p.position[i], p.position[j]);
                if (w <= 0.0) continue;
                const Vec<2> f = model_.template pair_force<Law>(k).force_on_j;
                s -= w * (f * (p.position[j] - p.position[i]).transpose());
            }
        });
        return 0.5 * (s + s.transpose()) / area_;
    }

    // Fraction of the segment a-b inside the interior box (Liang-Barsky clipping).
    double inside_fraction(const Vec<2>& a, const Vec<2>& b) const {
        double t0 = 0.0, t1 = 1.0;
        const Vec<2> d = b - a;
        for (int k = 0; k < 2; ++k) {
            if (d[k] == 0.0) {
                if (a[k] < region_.lo[k] || a[k] > region_.hi[k]) return 0.0;
                continue;
            }
            double ta = (region_.lo[k] - a[k]) / d[k], tb = (region_.hi[k] - a[k]) / d[k];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        return std::max(0.0, t1 - t0);
    }

    ShearRecord measure() const {
        const auto& p = model_.particles();
        ShearRecord r;
        r.step = model_.step_count() - step0_;
        r.time = model_.time() - time0_;
        r.imposed_strain = rate_ * r.time;
        const auto fit = measure::affine_fit<2>(std::span<const Vec<2>>(reference_),
                                                std::span<const Vec<2>>(p.position),
                                                std::span<const std::uint32_t>(interior_));
        r.shear_strain = 2.0 * fit.strain(0, 1);
        r.strain_xx = fit.strain(0, 0);
        r.strain_yy = fit.strain(1, 1);
        r.fit_residual = fit.rms_residual;
        const auto s = interior_stress();
        r.shear_stress = s(0, 1);
        r.stress_xx = s(0, 0);
        r.stress_yy = s(1, 1);
        r.kinetic_energy = measure::kinetic_energy(model_);
        r.strain_energy = measure::strain_energy(model_);
        r.energy_ratio = r.strain_energy > 0.0 ? r.kinetic_energy / r.strain_energy
                                               : (r.kinetic_energy > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
        r.broken_pairs = removals() - removals0_;
        return r;
    }

    ShearResult run() {
        const auto t_start = std::chrono::steady_clock::now();
        if (!(model_.dt() > 0.0))
            throw InvalidArgument("DirectShear::run: no time step set; call set_time_step or use_critical_fraction");
        const auto estimate =
            static_cast<std::int64_t>(std::ceil(opt_.target_strain / (rate_ * model_.dt()) - 1e-9));
        const std::int64_t every = opt_.record_every > 0 ? opt_.record_every : std::max<std::int64_t>(1, estimate / 400);
        const std::int64_t limit = opt_.max_steps > 0 ? opt_.max_steps : std::numeric_limits<std::int64_t>::max();
        std::optional<io::CsvWriter> csv;
        if (!opt_.csv.empty())
            csv.emplace(opt_.csv, std::vector<std::string>{"step", "time_s", "imposed_strain", "shear_strain",
                                                           "strain_xx", "strain_yy", "shear_stress_Pa",
                                                           "stress_xx_Pa", "stress_yy_Pa", "kinetic_J", "strain_J",
                                                           "kinetic_over_strain", "broken_pairs", "fit_residual_m"});
        auto popt = opt_.progress_options;
        popt.quiet = popt.quiet || !opt_.progress;
        io::Progress progress(opt_.label, static_cast<long>(std::min(estimate, limit)), stderr, popt);
        ShearResult res;
        auto& rec = res.records;
        std::size_t peak = 0;
        int below = 0;
        auto take = [&] {
            rec.push_back(measure());
            const auto& r = rec.back();
            if (csv)
                csv->row(r.step, r.time, r.imposed_strain, r.shear_strain, r.strain_xx, r.strain_yy, r.shear_stress,
                         r.stress_xx, r.stress_yy, r.kinetic_energy, r.strain_energy, r.energy_ratio, r.broken_pairs,
                         r.fit_residual);
            if (r.shear_stress > rec[peak].shear_stress) peak = rec.size() - 1;
            const double pk = rec[peak].shear_stress;
            below = (opt_.stop_fraction > 0.0 && pk > 0.0 && r.shear_stress < opt_.stop_fraction * pk) ? below + 1 : 0;
        };
        take();
        std::int64_t s = 0;
        for (;;) {
            model_.step();
            ++s;
            const bool at_target = rate_ * (model_.time() - time0_) >= opt_.target_strain;
            const bool at_limit = s >= limit;
            if (s % every == 0 || at_target || at_limit) {
                take();
                const auto& r = rec.back();
                progress.update(static_cast<long>(s), fmt::format("gamma={:.3e} tau={:.4g} MPa KE/SE={:.1e} broken={}",
                                                                  r.shear_strain, r.shear_stress * 1e-6,
                                                                  r.energy_ratio, r.broken_pairs));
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
        res.shear_rate = rate_;
        res.particles = model_.size();
        res.boundary_particles = boundary_.size();
        res.interior_particles = interior_.size();
        res.region_area = area_;
        res.broken_pairs = rec.back().broken_pairs;
        res.peak_shear_stress = rec[peak].shear_stress;
        res.peak_shear_strain = rec[peak].shear_strain;
        res.peak_imposed_strain = rec[peak].imposed_strain;
        res.final_shear_strain = rec.back().shear_strain;
        res.final_imposed_strain = rec.back().imposed_strain;
        analyse(res, peak);
        res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        if (opt_.warn) {
            if (res.window_records < 2)
                fmt::print(stderr, "warning: [{}] only {} record(s) in the elastic window: no G\n", opt_.label,
                           res.window_records);
            else if (!res.quasi_static)
                fmt::print(stderr,
                           "warning: [{}] loaded too fast: kinetic/strain energy ratio reached {:.3g} in the elastic "
                           "window (threshold {:.3g}); G includes inertia. Lower the shear rate ({:.4g} 1/s).\n",
                           opt_.label, res.max_energy_ratio, res.quasi_static_threshold, rate_);
        }
        return res;
    }

private:
    void validate() const {
        require_non_negative("shear shear_rate (1/s)", opt_.shear_rate);
        if (opt_.shear_rate == 0.0) require_positive("shear boundary_velocity (m/s)", opt_.boundary_velocity);
        if (!(opt_.target_strain > 0.0 && opt_.target_strain < 1.0))
            throw_invalid("shear target_strain", opt_.target_strain, "must lie in (0, 1)");
        require_non_negative("shear boundary_layer (m)", opt_.boundary_layer);
        require_in_range("shear stop_fraction", opt_.stop_fraction, 0.0, 1.0);
        if (opt_.post_peak_records < 1) throw_invalid("shear post_peak_records", opt_.post_peak_records, "must be >= 1");
        if (!(opt_.window_lo >= 0.0 && opt_.window_lo < opt_.window_hi && opt_.window_hi <= 1.0))
            throw InvalidArgument(fmt::format("invalid shear elastic window [{}, {}]: need 0 <= lo < hi <= 1",
                                              opt_.window_lo, opt_.window_hi));
        if (opt_.record_every < 0) throw_invalid("shear record_every", static_cast<double>(opt_.record_every), "must be >= 0");
        if (opt_.max_steps < 0) throw_invalid("shear max_steps", static_cast<double>(opt_.max_steps), "must be >= 0");
        require_positive("shear quasi_static_threshold", opt_.quasi_static_threshold);
    }

    std::size_t removals() const {
        if constexpr (M::has_events) return model_.events().removals();
        else return 0;
    }

    void analyse(ShearResult& res, std::size_t peak) const {
        const auto& rec = res.records;
        auto basis = opt_.window_basis;
        if (basis == ElasticWindowBasis::automatic)
            basis = res.stop == StopReason::post_peak ? ElasticWindowBasis::peak_stress : ElasticWindowBasis::max_strain;
        res.window_basis = basis;
        res.quasi_static_threshold = opt_.quasi_static_threshold;
        double ref = 0.0;
        if (basis == ElasticWindowBasis::peak_stress) ref = rec[peak].shear_stress;
        else
            for (std::size_t i = 0; i <= peak; ++i) ref = std::max(ref, rec[i].shear_strain);
        std::vector<double> g, t;
        double ratio = 0.0;
        res.window_strain_lo = std::numeric_limits<double>::infinity();
        res.window_strain_hi = -res.window_strain_lo;
        for (std::size_t i = 0; i <= peak; ++i) {
            const double v = basis == ElasticWindowBasis::peak_stress ? rec[i].shear_stress : rec[i].shear_strain;
            if (!(ref > 0.0) || v < opt_.window_lo * ref || v > opt_.window_hi * ref) continue;
            g.push_back(rec[i].shear_strain);
            t.push_back(rec[i].shear_stress);
            ratio = std::max(ratio, rec[i].energy_ratio);
            res.window_strain_lo = std::min(res.window_strain_lo, rec[i].shear_strain);
            res.window_strain_hi = std::max(res.window_strain_hi, rec[i].shear_strain);
        }
        res.window_records = g.size();
        if (g.empty()) res.window_strain_lo = res.window_strain_hi = std::numeric_limits<double>::quiet_NaN();
        res.stress_fit = fit_line(g, t);
        res.shear_modulus = res.stress_fit.slope;
        res.max_energy_ratio = g.empty() ? std::numeric_limits<double>::quiet_NaN() : ratio;
        res.quasi_static = g.size() >= 2 && ratio <= opt_.quasi_static_threshold;
    }

    M& model_;
    DirectShearOptions opt_;
    std::vector<std::uint32_t> boundary_, interior_;
    std::vector<Vec<2>> reference_;
    measure::Box<2> region_;
    double height_ = 0.0, yc_ = 0.0, rate_ = 0.0, area_ = 0.0;
    std::int64_t step0_ = 0;
    double time0_ = 0.0;
    std::size_t removals0_ = 0;
};

inline void add_to_summary(io::JsonSummary& s, const ShearResult& r) {
    s.set("G_Pa", r.shear_modulus)
        .set("G_fit_r2", r.stress_fit.r2)
        .set("peak_shear_stress_Pa", r.peak_shear_stress)
        .set("peak_shear_strain", r.peak_shear_strain)
        .set("final_shear_strain", r.final_shear_strain)
        .set("final_imposed_strain", r.final_imposed_strain)
        .set("window_basis", to_string(r.window_basis))
        .set("window_strain_lo", r.window_strain_lo)
        .set("window_strain_hi", r.window_strain_hi)
        .set("window_records", r.window_records)
        .set("max_energy_ratio", r.max_energy_ratio)
        .set("quasi_static", r.quasi_static ? 1 : 0)
        .set("stop_reason", to_string(r.stop))
        .set("steps", r.steps)
        .set("wall_s", r.wall_seconds)
        .set("dt_s", r.dt)
        .set("shear_rate_1_s", r.shear_rate)
        .set("particles", r.particles)
        .set("boundary_particles", r.boundary_particles)
        .set("interior_particles", r.interior_particles)
        .set("broken_pairs", r.broken_pairs);
}

}  // namespace crackle::protocol
