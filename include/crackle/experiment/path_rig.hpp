#pragma once
// The boundary a loading path (loading_path.hpp) drives, and its stages as load-test stages:
// what run_loading_path (biaxial.hpp) builds once the packing walls are gone. The edges always
// exist (their columns and the normal servo's are on every record, whatever the path), the
// platens when the path names them, a ray servo when a stage starts one, and one soft start
// per stage that starts a drive. Loadings act before each step in the order of loadings():
// the soft starts (stage order), the normal servo, the edges, the platens, the ray servo.
#include "crackle/experiment/biaxial_loadings.hpp"
#include "crackle/experiment/damage_columns.hpp"
#include "crackle/experiment/loading_path.hpp"
#include "crackle/protocol/loading/edges.hpp"
#include "crackle/protocol/loading/platens.hpp"
#include "crackle/protocol/loading/servo_platens.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

namespace crackle::experiment {

// The numbers the rig and its stages are built from: the loading speed, the rate, the steps.
struct PathPace {
    double speed = 0.0;            // m/s of each edge or platen
    double steps_per_strain = 0.0; // of the watched strain at the loading speed
    std::int64_t record_every = 1;
    std::int64_t soft_start_steps = 0;
    double arm_strain = 0.0, max_strain = 0.0;
};

namespace detail {
// The last load's strain origin, set as its first stage begins; a loading only to be kept in
// checkpoints (a resumed run does not begin that stage again).
template <class M>
class StrainOrigin : public protocol::Loading<M> {
public:
    std::shared_ptr<double> value = std::make_shared<double>(0.0);
    void columns(const M&, protocol::RecordRow&) const override {}
    void save_state(io::ByteWriter& out) const override { out.put(*value); }
    void restore_state(io::ByteReader& in) override { in.get(*value); }
};
}  // namespace detail

inline void validate(const LoadingPath& p) {
    const auto n = p.stages.size();
    if (n < 2 || p.stages[n - 1].until != Until::failure || p.stages[n - 2].until != Until::armed ||
        !p.stages[n - 2].new_load)
        throw InvalidArgument(fmt::format("loading path '{}': the last two stages must arm a new load and run it to "
                                          "failure (see last_load)", p.name));
    for (const auto& s : p.stages) {
        if ((s.watch.on == Watch::On::platens || s.drive == Drive::platens) && p.platens == PlatensOnX::none)
            throw InvalidArgument(fmt::format("loading path '{}': stage '{}' needs platens", p.name, s.name));
        if (s.drive == Drive::platens && p.platens == PlatensOnX::servo)
            throw InvalidArgument(fmt::format("loading path '{}': stage '{}' drives servo platens", p.name, s.name));
        if (s.ray != RayServo::none && p.ratio == 0.0)
            throw InvalidArgument(fmt::format("loading path '{}': stage '{}' has a ray servo but no ratio", p.name, s.name));
        if (s.until == Until::stress && !std::isfinite(s.target))
            throw InvalidArgument(fmt::format("loading path '{}': stage '{}' runs to a stress without a target", p.name, s.name));
    }
    require_positive(fmt::format("loading path '{}' max_strain", p.name), p.max_strain);
}

template <class M>
class PathRig {
public:
    protocol::Edges<M> edges;
    std::unique_ptr<protocol::Platens<M>> platens;  // a ServoPlatens for PlatensOnX::servo
    double loaded_length = 0.0;                     // platen gap or edge separation

    // Builds the boundary: the edges, the platens, the ray and normal servos (they need v).
    PathRig(M& model, const LoadingPath& path, const BiaxialTest& opt, double v, double wave_speed)
        : edges(model), stress_columns_([this] { return sigma22(); }, [this] { return edges.shear_stress(); }) {
        loaded_length = path.platens == PlatensOnX::none ? edges.separation() : extent_x(model);
        if (path.platens == PlatensOnX::constant_speed)
            platens = std::make_unique<protocol::Platens<M>>(model, protocol::PlatenOptions{.axis = 0, .wall_velocity = 0.0});
        if (path.platens == PlatensOnX::servo)
            platens = std::make_unique<protocol::ServoPlatens<M>>(
                model, protocol::PlatenOptions{.axis = 0, .label = "servo"},
                protocol::ServoOptions{.target_stress = path.platen_target, .alpha = opt.servo_alpha,
                                       .max_speed = opt.servo_speed_factor * v});
        const auto ray =
            std::find_if(path.stages.begin(), path.stages.end(), [](const auto& s) { return s.ray != RayServo::none; });
        const double ray_speed = opt.ratio_servo_speed_factor * v;
        auto s22 = [this] { return sigma22(); };
        if (ray != path.stages.end() && ray->ray == RayServo::normal_follows)
            ray_ = std::make_unique<RayNormalServo<M>>(edges, s22, path.ratio, opt.servo_alpha, ray_speed);
        else if (ray != path.stages.end())
            ray_ = std::make_unique<RatioServo<M>>(edges, s22, path.ratio, opt.servo_alpha, ray_speed);
        normal_servo_ = std::make_unique<NormalServo<M>>(edges, 0.0, opt.wave_modulus,
                                                         opt.normal_servo_transits * loaded_length / wave_speed,
                                                         opt.servo_speed_factor * v);
    }
    PathRig(const PathRig&) = delete;
    PathRig& operator=(const PathRig&) = delete;

    double sigma22() const { return platens ? -platens->stress() : edges.normal_stress(); }

    // One soft start per stage that starts a drive (once the time step, hence the pace, is set).
    void add_drives(const LoadingPath& path, const PathPace& pace) {
        for (const auto& s : path.stages) {
            if (s.drive == Drive::none) {
                soft_.push_back(nullptr);
                continue;
            }
            soft_.push_back(std::make_unique<SoftStart<M>>(drive_setter(s), pace.speed, pace.soft_start_steps));
        }
    }

    // The stages for protocol::run_load_test, their begin() acting on this rig.
    std::vector<protocol::Stage<M>> stages(const LoadingPath& path, const PathPace& pace, double final_drop) {
        std::vector<protocol::Stage<M>> out;
        bool relative = false;
        for (std::size_t k = 0; k < path.stages.size(); ++k) {
            const auto& s = path.stages[k];
            relative = relative || s.new_load;
            out.push_back({s.name, stage_monitor(s.watch, pace, relative), stop_rule(path, s, pace, final_drop),
                           [this, k, s](M&) { begin(s, k); }});
        }
        return out;
    }

    protocol::Monitor monitor(const Watch& w) const {
        if (w.on == Watch::On::edge_shear) return edges.shear_monitor();
        if (w.on == Watch::On::edge_normal) return edges.normal_monitor(w.sign);
        auto m = platens->monitor();
        m.strain_column = "platen_strain";  // the monitor's own strain, not the interior fit's
        return m;
    }
    double strain_offset() const { return *origin_.value; }

    std::vector<protocol::Loading<M>*> loadings(DamageColumns<M>& damage) {
        std::vector<protocol::Loading<M>*> out;
        for (const auto& s : soft_)
            if (s) out.push_back(s.get());
        out.push_back(normal_servo_.get());
        out.push_back(&edges);
        if (platens) out.push_back(platens.get());
        if (ray_) out.push_back(ray_.get());
        out.push_back(&stress_columns_);
        out.push_back(&origin_);
        out.push_back(&damage);
        return out;
    }

private:
    static double extent_x(const M& model) {  // the platens' gap, before they exist
        const auto& p = model.particles();
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (std::size_t i = 0; i < p.size(); ++i)
            lo = std::min(lo, p.position[i].x() - p.radius[i]), hi = std::max(hi, p.position[i].x() + p.radius[i]);
        return hi - lo;
    }

    std::function<void(double)> drive_setter(const PathStage& s) {
        switch (s.drive) {
            case Drive::edge_shear:
                return [this, normal = s.edge_normal](double v) {
                    edges.drive_shear(v);
                    if (normal == EdgeNormal::zero_stress) normal_servo_->start();
                    else if (normal == EdgeNormal::fixed) edges.drive_normal(0.0);
                };
            case Drive::edge_normal: return [this, sign = s.watch.sign](double v) { edges.drive_normal(sign * v); };
            case Drive::platens: return [this](double v) { platens->set_wall_speed(v); };
            case Drive::none: break;
        }
        return {};
    }

    protocol::Monitor stage_monitor(const Watch& w, const PathPace& pace, bool relative) const {
        auto m = monitor(w);
        // Estimated at the drive's full speed: a soft-started drive's own estimate reads the speed
        // it has when the stage begins, v / ramp (a slow large RVE was refused as needing 1e10 steps).
        m.steps_to = [sps = pace.steps_per_strain](double target, double) { return target * sps; };
        if (relative) m.strain = [raw = m.strain, offset = origin_.value] { return raw() - *offset; };
        return m;
    }

    static protocol::StopRule stop_rule(const LoadingPath& path, const PathStage& s, const PathPace& pace,
                                        double final_drop) {
        switch (s.until) {
            case Until::stress:
                if (std::isfinite(s.strain_cap)) return {.target_strain = s.strain_cap, .target_stress = s.target};
                return {.target_stress = s.target,
                        .max_steps = static_cast<std::int64_t>(2.0 * pace.max_strain * pace.steps_per_strain) + 1,
                        .record_every = pace.record_every};
            case Until::armed: return {.target_strain = pace.arm_strain, .record_every = pace.record_every};
            case Until::failure: break;
        }
        return {.target_strain = pace.max_strain, .stop_fraction = 1.0 - final_drop,
                .post_peak_records = path.post_peak_records, .record_every = pace.record_every};
    }

    void begin(const PathStage& s, std::size_t k) {
        if (s.new_load) *origin_.value = monitor(s.watch).strain();
        if (s.hold_shear_force) edges.hold_shear();
        if (s.ray != RayServo::none) ray_->start();
        if (soft_[k]) soft_[k]->start();
    }

    StressColumns<M> stress_columns_;
    std::unique_ptr<EdgeServo<M>> ray_;
    std::unique_ptr<NormalServo<M>> normal_servo_;
    std::vector<std::unique_ptr<SoftStart<M>>> soft_;
    detail::StrainOrigin<M> origin_;
};

}  // namespace crackle::experiment
