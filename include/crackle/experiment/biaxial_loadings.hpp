#pragma once
// Two small loadings of the biaxial tests (biaxial.hpp):
//  - EdgeServo: the form both servos below share (a speed from a stress error; see the class).
//  - RatioServo: drives the edge shear so that tau23 follows ratio x |sigma22| while the normal
//    load rises (proportional loading at a fixed stress ratio, the normal driven). Before each
//    step the edges' shear speed is set from the error, v = G (ratio |sigma22| - tau23), capped at
//    max_speed, with PFC's wall-servo gain from the edge particles' own stiffness (EdgeServo).
//  - RayNormalServo: proportional loading the other way round, the shear driven and the edges'
//    normal servoed so that sigma22 follows sign(ratio) x tau23 / |ratio|, per step as RatioServo.
//  - NormalServo: pure edge shear. The edges' normal stays velocity-driven (so the edges move
//    as rigid lines and the RVE cannot turn), at the speed that keeps sigma22 at a target (0 for
//    C2): v = (target - sigma22) s / (2 E_ref tau), capped at max_speed. A speed v changes the
//    normal strain at 2 v / s, so with a modulus E_ref the error decays with the time constant
//    tau; tau is a few wave transits, longer than the time the RVE takes to feel the edges move,
//    so the loop does not ring. Without it the fixed edges confine the dilatancy of the shear
//    band: on a 25 um RVE sigma22 reached -52 MPa at 2 % shear (docs/modelling_choices.md).
//  - SoftStart: brings a drive up to its speed linearly over a number of steps, so that a
//    boundary set moving at once does not send an impact wave (stress rho c v) through the RVE,
//    which reads as a peak and trips the 20 % drop rule.
//  - StressColumns: sigma22_Pa and tau23_Pa on every record, from whichever loading carries them.
#include "crackle/core/error.hpp"
#include "crackle/protocol/load_test.hpp"
#include "crackle/protocol/loading/edges.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace crackle::experiment {

// The one form of the servos: before each step the edges' speed along `axis` is set from a
// stress error (Pa), v = clamp(G error, +-max_speed), in one of two forms:
//  - time constant T > 0: G = alpha s / (2 E_ref T). A speed v changes the edge strain at 2 v / s,
//    so with a modulus E_ref the error decays at alpha / T (NormalServo: slow on purpose).
//  - per step (T = 0): G = alpha L / (k dt), PFC's wall servo (servo_platens.hpp) on the edges: k
//    is the stiffness on one edge's particles (the mean of the two; every pair's normal plus
//    shear stiffness, above either direction's alone), L the edge length. Moving the edge v dt
//    changes the edge stress by at most k v dt / L before the interior follows, so the servo
//    removes at most alpha of the error per step and converges without overshoot. k is taken
//    when the servo starts and every `stiffness_refresh` steps (bonds break). A gain from the
//    RVE's modulus instead (alpha s / (2 E_ref dt)) ignores that the edge layer answers first and
//    is tens of times stiffer: on a 15 um RVE at 2e-4 per transit it rang between its speed caps
//    and held tau23 / sigma22 at 0.04 for 0.27.
struct ServoGain {
    double stiffness = 0.0;      // Pa, E_ref (time-constant form)
    double alpha = 1.0;          // relaxation factor, (0, 1]
    double time_constant = 0.0;  // s; 0: per step, from the edge particles' stiffness
    std::int64_t stiffness_refresh = 500;  // per-step form: steps between stiffness sums
};

template <class M>
class EdgeServo : public protocol::Loading<M> {
public:
    // `name` prefixes the messages ("normal servo stiffness (Pa)") and names the speed column.
    // feed_forward (optional): a speed (m/s) added before the correction, the servo's guess of
    // the speed that keeps it on target (the correction then only removes what it misses).
    EdgeServo(protocol::Edges<M>& edges, int axis, std::function<double()> error, const ServoGain& gain,
              double max_speed, std::string name, std::function<double()> feed_forward = {})
        : edges_(edges), axis_(axis), error_(std::move(error)), feed_forward_(std::move(feed_forward)), gain_(gain),
          max_speed_(max_speed), name_(std::move(name)), column_(name_) {
        require_in_range(name_ + " alpha", gain_.alpha, 1e-6, 1.0);
        require_non_negative(name_ + " time constant (s)", gain_.time_constant);
        if (gain_.time_constant > 0.0) require_positive(name_ + " stiffness (Pa)", gain_.stiffness);
        if (gain_.stiffness_refresh < 1)
            throw_invalid(name_ + " stiffness_refresh (steps)", static_cast<double>(gain_.stiffness_refresh), "must be >= 1");
        require_positive(name_ + " max_speed (m/s)", max_speed_);
        std::replace(column_.begin(), column_.end(), ' ', '_');
        column_ += "_speed_m_s";
    }

    void start() {
        active_ = true;
        since_ = gain_.stiffness_refresh;  // sum the stiffness at the first step
    }
    void stop() { active_ = false; }
    double speed() const { return speed_; }

    void before_step(M& model) override {
        if (!active_) return;
        double gain = 0.0;
        if (gain_.time_constant > 0.0) {
            gain = gain_.alpha * edges_.separation() / (2.0 * gain_.stiffness * gain_.time_constant);
        } else {
            if (since_ >= gain_.stiffness_refresh) edge_stiffness_ = edge_stiffness(model), since_ = 0;
            ++since_;
            // An edge touching nothing has no stiffness: the cap alone limits its speed.
            gain = edge_stiffness_ > 0.0 ? gain_.alpha * edges_.edge_length() / (edge_stiffness_ * model.dt())
                                         : std::numeric_limits<double>::infinity();
        }
        const double e = error_();
        const double ff = feed_forward_ ? feed_forward_() : 0.0;
        speed_ = std::clamp(ff + (e == 0.0 ? 0.0 : gain * e), -max_speed_, max_speed_);
        if (axis_ == protocol::Edges<M>::shear_axis) edges_.drive_shear(speed_);
        else edges_.drive_normal(speed_);
    }
    struct SavedState {
        bool active;
        double speed, edge_stiffness;
        std::int64_t since;  // steps since the stiffness was summed
    };
    void save_state(io::ByteWriter& out) const override { out.put(SavedState{active_, speed_, edge_stiffness_, since_}); }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        active_ = s.active, speed_ = s.speed, edge_stiffness_ = s.edge_stiffness, since_ = s.since;
    }
    void columns(const M&, protocol::RecordRow& row) const override { row.add(column_, speed_); }
    double edge_stiffness() const { return edge_stiffness_; }  // N/m, the per-step form's k (0 before it starts)

private:
    double edge_stiffness(M& model) const {
        const auto k = model.stiffness_on_particles();
        double sum = 0.0;
        for (const auto* side : {&edges_.left(), &edges_.right()})
            for (const auto i : *side) sum += k.translational[i];
        return 0.5 * sum;
    }

    protocol::Edges<M>& edges_;
    int axis_;
    std::function<double()> error_, feed_forward_;
    ServoGain gain_;
    double max_speed_;
    std::string name_, column_;
    double speed_ = 0.0, edge_stiffness_ = 0.0;
    std::int64_t since_ = 0;
    bool active_ = false;
};

namespace detail {
// The feed-forward of the proportional servos: the speed of the servoed axis that keeps the
// ratio of the two edge strains as it is while the driven axis moves at its speed. On the ray,
// in the elastic range, tau23 = G gamma and sigma22 = E eps hold tau23 / sigma22 at G gamma / (E eps),
// so keeping gamma / eps keeps the ray; the correction takes up what softening changes. Without
// it the per-step correction alone lags a rising target by (target rate) / gain: 40 % of the
// ratio on the test lattice. Zero until the driven strain passes 1e-5.
template <class M>
double keep_strain_ratio(const protocol::Edges<M>& edges, int driven_axis) {
    const int other = 1 - driven_axis;
    const double driven = driven_axis == protocol::Edges<M>::shear_axis ? edges.shear_strain() : edges.normal_strain();
    const double servoed = other == protocol::Edges<M>::shear_axis ? edges.shear_strain() : edges.normal_strain();
    if (!(std::abs(driven) > 1e-5)) return 0.0;
    return edges.speed(driven_axis) * servoed / driven;
}
}  // namespace detail

// Proportional loading: the shear drive's error is ratio |sigma22| - tau23, per step.
template <class M>
class RatioServo : public EdgeServo<M> {
public:
    RatioServo(protocol::Edges<M>& edges, std::function<double()> sigma22, double ratio, double alpha, double max_speed)
        : EdgeServo<M>(edges, protocol::Edges<M>::shear_axis,
                       [&edges, s22 = std::move(sigma22), q = require_positive("ratio servo |ratio|", std::abs(ratio))] {
                           return q * std::abs(s22()) - edges.shear_stress();
                       },
                       {.alpha = alpha}, max_speed, "ratio servo",
                       [&edges] { return detail::keep_strain_ratio(edges, protocol::Edges<M>::normal_axis); }) {}
};

// Proportional loading with the shear driven: the normal drive's error is
// sign(ratio) tau23 / |ratio| - sigma22 (sigma22 tension positive; a ratio < 0 is the
// compression side), per step.
template <class M>
class RayNormalServo : public EdgeServo<M> {
public:
    RayNormalServo(protocol::Edges<M>& edges, std::function<double()> sigma22, double ratio, double alpha, double max_speed)
        : EdgeServo<M>(edges, protocol::Edges<M>::normal_axis,
                       [&edges, s22 = std::move(sigma22), q = require_positive("ray normal servo |ratio|", std::abs(ratio)),
                        sign = ratio < 0.0 ? -1.0 : 1.0] { return sign * std::abs(edges.shear_stress()) / q - s22(); },
                       {.alpha = alpha}, max_speed, "ray normal servo",
                       [&edges] { return detail::keep_strain_ratio(edges, protocol::Edges<M>::shear_axis); }) {}
};

// Pure shear: the normal drive's error is target - sigma22, with a time constant (> 0).
template <class M>
class NormalServo : public EdgeServo<M> {
public:
    NormalServo(protocol::Edges<M>& edges, double target, double stiffness, double time_constant, double max_speed)
        : EdgeServo<M>(edges, protocol::Edges<M>::normal_axis,
                       [&edges, t = require_finite("normal servo target sigma22 (Pa)", target)] {
                           return t - edges.normal_stress();
                       },
                       {.stiffness = stiffness,
                        .time_constant = require_positive("normal servo time constant (s)", time_constant)},
                       max_speed, "normal servo") {}
};

template <class M>
class SoftStart : public protocol::Loading<M> {
public:
    SoftStart(std::function<void(double)> set_speed, double speed, std::int64_t ramp_steps)
        : set_speed_(std::move(set_speed)), speed_(speed), ramp_(std::max<std::int64_t>(1, ramp_steps)) {
        require_finite("soft start speed (m/s)", speed_);
    }
    void start() {
        step_ = 0;
        active_ = true;
        set_speed_(speed_ / static_cast<double>(ramp_));
    }
    void before_step(M&) override {
        if (!active_ || step_ >= ramp_) return;
        ++step_;
        set_speed_(speed_ * static_cast<double>(step_) / static_cast<double>(ramp_));
    }
    void columns(const M&, protocol::RecordRow&) const override {}
    struct SavedState {
        bool active;
        std::int64_t step;
    };
    void save_state(io::ByteWriter& out) const override { out.put(SavedState{active_, step_}); }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        active_ = s.active, step_ = s.step;  // the drive's speed is its own state
    }

private:
    std::function<void(double)> set_speed_;
    double speed_;
    std::int64_t ramp_, step_ = 0;
    bool active_ = false;
};

template <class M>
class StressColumns : public protocol::Loading<M> {
public:
    StressColumns(std::function<double()> sigma22, std::function<double()> tau23)
        : sigma22_(std::move(sigma22)), tau23_(std::move(tau23)) {}
    void columns(const M&, protocol::RecordRow& row) const override {
        row.add("sigma22_Pa", sigma22_());
        row.add("tau23_Pa", tau23_());
    }

private:
    std::function<double()> sigma22_, tau23_;
};

}  // namespace crackle::experiment
