#pragma once
// A loading rate that follows the state (the quasi-static convergence checks, docs/rve_experiments.md). Rate dependence of an RVE's strength
// comes from how damage grows, not from the elastic part: so the boundary moves at the fast rate
// while the response is elastic - no pair broken yet (a crack, a debond, a fibre break; a
// softening interface's yield does not count: on a 25 um RVE the first yields come at 0.08 %
// strain, a tenth of the peak's, and switching on them saved 10 % of the steps) and, past arm_strain, kinetic energy below energy_ratio x strain energy - and at the
// slow (quasi-static) rate from the first sign of either, to the end (latched: the peak and the
// softening are always loaded slowly). The switch is a step in boundary speed of
// 0.5 (fast - slow) x strain rate x L, a stress wave of about E x 0.5 x (fast - slow) per transit
// (16 GPa x 4.5e-5 = 0.7 MPa for 1e-4 -> 1e-5), small against the strengths measured.
//
// Column: boundary_velocity_m_s (of each platen or edge).
#include "crackle/core/error.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/protocol/load_test.hpp"

#include <cstdint>
#include <functional>
#include <limits>

namespace crackle::experiment {

struct AdaptiveRate {
    double fast_per_transit = 0.0;  // strain per wave transit while elastic; 0 (or <= the slow rate): constant rate
    double energy_ratio = 1e-2;     // kinetic / strain energy above which the elastic part counts as dynamic
    std::int64_t check_every = 20;  // steps between checks of the state
    bool enabled(double slow_per_transit) const { return fast_per_transit > slow_per_transit; }
};

inline void validate(const AdaptiveRate& a) {
    require_non_negative("adaptive fast_per_transit", a.fast_per_transit);
    require_positive("adaptive energy_ratio", a.energy_ratio);
    if (a.check_every < 1) throw_invalid("adaptive check_every", static_cast<double>(a.check_every), "must be >= 1");
}

struct RateSwitch {
    bool switched = false;
    std::int64_t step = -1;  // model step of the switch to the slow rate
    double strain = std::numeric_limits<double>::quiet_NaN();
    bool by_damage = false;  // else by kinetic energy
};

template <class M>
class RateControl : public protocol::Loading<M> {
public:
    using SetSpeed = std::function<void(double)>;

    // Starts the boundary at `fast` (m/s) and switches it to `slow` once, through set_speed.
    RateControl(const M& model, const AdaptiveRate& a, double slow, double fast, SetSpeed set_speed,
                std::function<double()> strain, double arm_strain)
        : a_(a), slow_(slow), fast_(fast), set_(std::move(set_speed)), strain_(std::move(strain)), arm_(arm_strain),
          seen_(model.events().size()) {
        validate(a_);
        set_(fast_);
    }

    const RateSwitch& state() const { return sw_; }
    double speed() const { return sw_.switched ? slow_ : fast_; }

    void before_step(M& model) override {
        if (sw_.switched || ++n_ % a_.check_every != 0) return;
        const auto& ev = model.events().events();
        bool damage = false;
        for (; seen_ < ev.size() && !damage; ++seen_) damage = removes_pair(ev[seen_].outcome);
        bool dynamic = false;
        if (!damage && strain_() >= arm_) {
            const double se = measure::strain_energy(model);
            dynamic = se > 0.0 && measure::kinetic_energy(model) > a_.energy_ratio * se;
        }
        if (!damage && !dynamic) return;
        set_(slow_);
        sw_ = {true, model.step_count(), strain_(), damage};
    }
    void columns(const M&, protocol::RecordRow& row) const override { row.add("boundary_velocity_m_s", speed()); }
    // For checkpoints: the check phase, the events read and the switch (counts far below 2^53).
    struct SavedState {
        std::int64_t checks;  // steps counted toward the next check
        std::size_t seen;     // events read
        RateSwitch sw;
    };
    void save_state(io::ByteWriter& out) const override { out.put(SavedState{n_, seen_, sw_}); }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        n_ = s.checks, seen_ = s.seen, sw_ = s.sw;  // the drive's speed is its own state
    }

private:
    AdaptiveRate a_;
    double slow_, fast_;
    SetSpeed set_;
    std::function<double()> strain_;
    double arm_;
    std::size_t seen_;  // events before it are read (or from before the test)
    std::int64_t n_ = 0;
    RateSwitch sw_;
};

}  // namespace crackle::experiment
