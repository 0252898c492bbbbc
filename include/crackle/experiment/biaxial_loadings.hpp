#pragma once
// Two small loadings of the biaxial tests (biaxial.hpp):
//  - EdgeServo: the form both servos below share (a speed from a stress error; see the class).
//  - RatioServo: drives the edge shear so that tau23 follows ratio x |sigma22| while the normal
//    load rises (proportional loading at a fixed stress ratio). Before each step the edges' shear
//    speed is set from the error, v = G (ratio |sigma22| - tau23), capped at max_speed, with
//    G = alpha s / (2 E_ref dt): a speed v changes the shear strain by 2 v dt / s per step (s the
//    edge separation), so with a shear stiffness of E_ref the error would shrink by alpha per
//    step; E_ref (the wave modulus) is above the RVE's shear stiffness, so the servo
//    under-corrects and converges instead of overshooting.
//  - RayNormalServo: proportional loading the other way round, the shear driven and the edges'
//    normal servoed so that sigma22 follows sign(ratio) x tau23 / |ratio|, with a time constant
//    as NormalServo: per step (as RatioServo) it rang at its speed cap on the test lattice, the
//    edge stress answering the edges' normal motion only a wave transit later.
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
#include <string>
#include <utility>
#include <vector>

namespace crackle::experiment {

// The one form of both servos: before each step the edges' speed along `axis` is set from a
// stress error (Pa), v = clamp(alpha s error / (2 E_ref T), +-max_speed). A speed v changes the
// edge strain at 2 v / s, so with a stiffness E_ref the error decays at alpha / T: T a fixed time
// constant, or (0) the model's time step, the error then shrinking by alpha per step.
struct ServoGain {
    double stiffness = 0.0;      // Pa, E_ref
    double alpha = 1.0;          // relaxation factor, (0, 1]
    double time_constant = 0.0;  // s; 0: one time step
};

template <class M>
class EdgeServo : public protocol::Loading<M> {
public:
    // `name` prefixes the messages ("normal servo stiffness (Pa)") and names the speed column.
    EdgeServo(protocol::Edges<M>& edges, int axis, std::function<double()> error, const ServoGain& gain,
              double max_speed, std::string name)
        : edges_(edges), axis_(axis), error_(std::move(error)), gain_(gain), max_speed_(max_speed),
          name_(std::move(name)), column_(name_) {
        require_positive(name_ + " stiffness (Pa)", gain_.stiffness);
        require_in_range(name_ + " alpha", gain_.alpha, 1e-6, 1.0);
        require_non_negative(name_ + " time constant (s)", gain_.time_constant);
        require_positive(name_ + " max_speed (m/s)", max_speed_);
        std::replace(column_.begin(), column_.end(), ' ', '_');
        column_ += "_speed_m_s";
    }

    void start() { active_ = true; }
    void stop() { active_ = false; }
    double speed() const { return speed_; }

    void before_step(M& model) override {
        if (!active_) return;
        const double t = gain_.time_constant > 0.0 ? gain_.time_constant : model.dt();
        const double gain = gain_.alpha * edges_.separation() / (2.0 * gain_.stiffness * t);
        speed_ = std::clamp(gain * error_(), -max_speed_, max_speed_);
        if (axis_ == protocol::Edges<M>::shear_axis) edges_.drive_shear(speed_);
        else edges_.drive_normal(speed_);
    }
    std::vector<double> saved_state() const override { return {active_ ? 1.0 : 0.0, speed_}; }
    void restore_saved_state(const std::vector<double>& v) override {
        if (v.size() != 2) throw InvalidArgument(fmt::format("{}: checkpoint state of {} values, not 2", name_, v.size()));
        active_ = v[0] != 0.0, speed_ = v[1];
    }
    void columns(const M&, protocol::RecordRow& row) const override { row.add(column_, speed_); }

private:
    protocol::Edges<M>& edges_;
    int axis_;
    std::function<double()> error_;
    ServoGain gain_;
    double max_speed_;
    std::string name_, column_;
    double speed_ = 0.0;
    bool active_ = false;
};

// Proportional loading: the shear drive's error is ratio |sigma22| - tau23, per step (T = dt).
template <class M>
class RatioServo : public EdgeServo<M> {
public:
    RatioServo(protocol::Edges<M>& edges, std::function<double()> sigma22, double ratio, double stiffness,
               double alpha, double max_speed)
        : EdgeServo<M>(edges, protocol::Edges<M>::shear_axis,
                       [&edges, s22 = std::move(sigma22), q = require_positive("ratio servo |ratio|", std::abs(ratio))] {
                           return q * std::abs(s22()) - edges.shear_stress();
                       },
                       {.stiffness = stiffness, .alpha = alpha}, max_speed, "ratio servo") {}
};

// Proportional loading with the shear driven: the normal drive's error is
// sign(ratio) tau23 / |ratio| - sigma22 (sigma22 tension positive; a ratio < 0 is the
// compression side), with a time constant (> 0). Following a target that rises steadily it lags
// by the time constant: a fraction T / t of the stress at time t into the load.
template <class M>
class RayNormalServo : public EdgeServo<M> {
public:
    RayNormalServo(protocol::Edges<M>& edges, std::function<double()> sigma22, double ratio, double stiffness,
                   double time_constant, double max_speed)
        : EdgeServo<M>(edges, protocol::Edges<M>::normal_axis,
                       [&edges, s22 = std::move(sigma22), q = require_positive("ray normal servo |ratio|", std::abs(ratio)),
                        sign = ratio < 0.0 ? -1.0 : 1.0] { return sign * std::abs(edges.shear_stress()) / q - s22(); },
                       {.stiffness = stiffness,
                        .time_constant = require_positive("ray normal servo time constant (s)", time_constant)},
                       max_speed, "ray normal servo") {}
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
    std::vector<double> saved_state() const override { return {active_ ? 1.0 : 0.0, static_cast<double>(step_)}; }
    void restore_saved_state(const std::vector<double>& v) override {
        if (v.size() != 2) throw InvalidArgument(fmt::format("soft start: checkpoint state of {} values, not 2", v.size()));
        active_ = v[0] != 0.0, step_ = static_cast<std::int64_t>(v[1]);  // the drive's speed is its own state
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
