#pragma once
// Platens that hold a target normal stress (reference §10, after PFC's servo-mechanism):
// before each step each wall's speed toward the specimen is set from the stress error,
//   v = G (sigma_target - sigma_measured),  G = alpha A / (k_wall N_c dt),
// capped at max_speed; A is the loaded cross-section, k_wall the wall's contact stiffness and
// N_c the mean number of particles touching the two walls (at least 1). The wall then moves
// alpha of the displacement that would remove the error through its own contact springs in
// one step; the specimen is softer than those springs, so the servo under-corrects and
// converges over several steps instead of overshooting (alpha < 1 keeps it stable). The cap
// keeps a sudden loss of contact from flinging the wall. Stress compression positive.
//
// Columns: those of Platens, then servo_target_Pa and servo_speed_m_s.
#include "crackle/core/error.hpp"
#include "crackle/protocol/loading/platens.hpp"

#include <algorithm>
#include <string>

namespace crackle::protocol {

struct ServoOptions {
    double target_stress = 0.0;  // Pa, compression positive
    double alpha = 0.5;          // relaxation factor, (0, 1]
    double max_speed = 0.05;     // m/s, cap on each wall's speed
};

template <class M>
class ServoPlatens : public Platens<M> {
public:
    ServoPlatens(M& model, PlatenOptions platens, ServoOptions servo)
        : Platens<M>(model, at_rest(std::move(platens))), model_(model), servo_(servo) {
        require_finite("servo target_stress (Pa)", servo_.target_stress);
        require_in_range("servo alpha", servo_.alpha, 1e-6, 1.0);
        require_positive("servo max_speed (m/s)", servo_.max_speed);
    }

    void set_target(double sigma) { servo_.target_stress = require_finite("servo target_stress (Pa)", sigma); }
    double target() const { return servo_.target_stress; }
    double speed() const { return speed_; }

    void before_step(M&) override {
        const auto& lw = model_.walls()[this->lower_wall()];
        const auto& uw = model_.walls()[this->upper_wall()];
        const double contacts = std::max(1.0, 0.5 * static_cast<double>(lw.contacts + uw.contacts));
        const double gain = servo_.alpha * this->cross_section() / (this->wall_stiffness() * contacts * model_.dt());
        speed_ = std::clamp(gain * (servo_.target_stress - this->stress()), -servo_.max_speed, servo_.max_speed);
        this->set_wall_speed(speed_);
    }

    struct SavedState {
        double target_stress, speed;
    };
    void save_state(io::ByteWriter& out) const override { out.put(SavedState{servo_.target_stress, speed_}); }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        servo_.target_stress = s.target_stress, speed_ = s.speed;
    }

    void columns(const M& model, RecordRow& row) const override {
        Platens<M>::columns(model, row);
        row.add("servo_target_Pa", servo_.target_stress);
        row.add("servo_speed_m_s", speed_);
    }

    Monitor monitor() const {
        Monitor m = Platens<M>::monitor();
        m.steps_to = {};  // the walls' speed is the servo's, so there is no estimate to a strain
        return m;
    }

private:
    static PlatenOptions at_rest(PlatenOptions o) {
        o.wall_velocity = 0.0;
        return o;
    }
    M& model_;
    ServoOptions servo_;
    double speed_ = 0.0;
};

}  // namespace crackle::protocol
