#pragma once
// Quasi-static loading by holding the boundary while damage runs (the convergence and run-time-against-error checks).
//
// A constant boundary speed never converges near the peak: there each break triggers the next
// and the cascade takes longer the closer the load is to the RVE's limit, so any finite rate
// overshoots (30 um RVE: 1e-5 per transit reads 10 % above 3.3e-6). Here the boundary stops at
// every pair that breaks (crack, debond, fibre break; a softening interface's yield is not a
// break) and moves again only when the RVE is calm: no break for `calm_transits` wave transits
// and kinetic energy below `energy_ratio` x strain energy. A cascade so runs its course at
// fixed strain, and the peak is the largest load the RVE carried in equilibrium: the strength
// follows the calm criterion, not the loading rate, and the elastic stretches between breaks
// can be loaded fast. Stopping and starting are steps in boundary speed of v, a stress wave of
// about E x 0.5 x rate per transit (16 GPa x 5e-5 = 0.8 MPa at 1e-4), small against strengths.
//
// A hold longer than `max_hold_transits` resumes the load anyway (a crack creeping at fixed strain
// would otherwise hold it for ever); such forced resumes are counted and reported.
//
// Columns: boundary_velocity_m_s (of each platen or edge), holding (0/1).
#include "crackle/core/error.hpp"
#include "crackle/measure/energy.hpp"
#include "crackle/protocol/load_test.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace crackle::experiment {

struct DamageHoldOptions {
    bool enabled = false;
    double calm_transits = 1.0;        // no break for this long (wave transits) before moving again
    double energy_ratio = 1e-4;        // and kinetic / strain energy below this
    double max_hold_transits = 200.0;  // resume anyway after this long (counted as forced)
    std::int64_t check_every = 10;     // steps between checks of the event log
};

inline void validate(const DamageHoldOptions& h) {
    require_positive("hold calm_transits", h.calm_transits);
    require_positive("hold energy_ratio", h.energy_ratio);
    require_positive("hold max_hold_transits", h.max_hold_transits);
    if (!(h.max_hold_transits > h.calm_transits))
        throw_invalid("hold max_hold_transits", h.max_hold_transits, "must exceed calm_transits");
    if (h.check_every < 1) throw_invalid("hold check_every", static_cast<double>(h.check_every), "must be >= 1");
}

struct DamageHoldState {
    std::int64_t holds = 0;          // times the boundary stopped
    std::int64_t forced_resumes = 0;  // holds ended by max_hold_transits, not by calm
    std::int64_t held_steps = 0;     // steps spent holding
};

template <class M>
class DamageHold : public protocol::Loading<M> {
public:
    using SetSpeed = std::function<void(double)>;

    // `speed` (m/s) while moving; `transit_steps`: steps of one wave transit at the model's dt.
    DamageHold(const M& model, const DamageHoldOptions& h, double speed, double transit_steps, SetSpeed set_speed)
        : h_(h), speed_(speed), set_(std::move(set_speed)), seen_(model.events().size()) {
        validate(h_);
        require_positive("hold transit_steps", transit_steps);
        calm_steps_ = static_cast<std::int64_t>(h_.calm_transits * transit_steps) + 1;
        max_steps_ = static_cast<std::int64_t>(h_.max_hold_transits * transit_steps) + 1;
        set_(speed_);
    }

    const DamageHoldState& state() const { return st_; }
    bool holding() const { return holding_; }
    double speed() const { return holding_ ? 0.0 : speed_; }

    void before_step(M& model) override {
        if (holding_) ++st_.held_steps;
        if (++n_ % h_.check_every != 0) return;
        const std::int64_t now = model.step_count();
        const auto& ev = model.events().events();
        bool broke = false;
        for (; seen_ < ev.size(); ++seen_) broke = broke || removes_pair(ev[seen_].outcome);
        if (broke) {
            last_break_ = now;
            if (!holding_) holding_ = true, hold_start_ = now, ++st_.holds, set_(0.0);
            return;
        }
        if (!holding_) return;
        const bool forced = now - hold_start_ >= max_steps_;
        if (!forced) {
            if (now - last_break_ < calm_steps_) return;
            const double se = measure::strain_energy(model);
            if (!(se > 0.0) || measure::kinetic_energy(model) > h_.energy_ratio * se) return;
        }
        if (forced) ++st_.forced_resumes;
        holding_ = false;
        set_(speed_);
    }
    void columns(const M&, protocol::RecordRow& row) const override {
        row.add("boundary_velocity_m_s", speed());
        row.add("holding", holding_ ? 1.0 : 0.0);
    }
    struct SavedState {
        bool holding;
        std::int64_t last_break, hold_start, checks;  // checks: steps counted toward the next check
        std::size_t seen;                              // events read
        DamageHoldState st;
    };
    void save_state(io::ByteWriter& out) const override {
        out.put(SavedState{holding_, last_break_, hold_start_, n_, seen_, st_});
    }
    void restore_state(io::ByteReader& in) override {
        const auto s = in.take<SavedState>();
        holding_ = s.holding, last_break_ = s.last_break, hold_start_ = s.hold_start, n_ = s.checks, seen_ = s.seen;
        st_ = s.st;
        set_(speed());
    }

private:
    DamageHoldOptions h_;
    double speed_;
    SetSpeed set_;
    std::size_t seen_;  // events before it are read (or from before the test)
    std::int64_t calm_steps_ = 0, max_steps_ = 0, n_ = 0, last_break_ = 0, hold_start_ = 0;
    bool holding_ = false;
    DamageHoldState st_;
};

}  // namespace crackle::experiment
