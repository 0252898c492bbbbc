#pragma once
// Calls back once when a control strain first passes each of a list of strains (damage maps
// "at 0.7 % strain", VTK frames at even strain intervals). Checked before every step, so the
// model handed over is the state at the first step at or past the strain.
// Checkpoints keep which triggers fired (and when), so a resumed run never calls back twice for
// one strain; on_restored is then called for each that had fired, for a caller that lists
// the files it wrote (a .pvd collection) and must list them again.
#include "crackle/core/error.hpp"
#include "crackle/protocol/load_test.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

namespace crackle::experiment {

struct Trigger {
    double strain = 0.0;       // asked for
    double at_strain = 0.0;    // the monitor's strain when it fired
    std::int64_t step = -1;    // model step when it fired; -1 not reached
    double time = 0.0;         // model time (s) when it fired
};

template <class M>
class StrainTriggers : public protocol::Loading<M> {
public:
    using Callback = std::function<void(const Trigger&, const M&)>;
    using Restored = std::function<void(const Trigger&)>;

    StrainTriggers(std::vector<double> strains, std::function<double()> strain, Callback on_pass, const char* what,
                   Restored on_restored = {})
        : strain_(std::move(strain)), on_pass_(std::move(on_pass)), on_restored_(std::move(on_restored)), what_(what) {
        for (const double s : strains) require_positive(what, s);
        std::sort(strains.begin(), strains.end());
        for (const double s : strains) triggers_.push_back({s, 0.0, -1, 0.0});
    }

    const std::vector<Trigger>& triggers() const { return triggers_; }

    void before_step(M& model) override {
        if (next_ >= triggers_.size()) return;
        const double e = strain_();
        while (next_ < triggers_.size() && e >= triggers_[next_].strain) {
            auto& t = triggers_[next_++];
            t.at_strain = e;
            t.step = model.step_count();
            t.time = model.time();
            if (on_pass_) on_pass_(t, model);
        }
    }
    void columns(const M&, protocol::RecordRow&) const override {}
    // How many fired, then each trigger's (strain, at_strain, step, time); steps are far below 2^53.
    std::vector<double> saved_state() const override {
        std::vector<double> v{static_cast<double>(next_)};
        for (const auto& t : triggers_) v.insert(v.end(), {t.strain, t.at_strain, static_cast<double>(t.step), t.time});
        return v;
    }
    void restore_saved_state(const std::vector<double>& v) override {
        if (v.size() != 1 + 4 * triggers_.size() || !(v[0] >= 0.0 && v[0] <= static_cast<double>(triggers_.size())))
            throw InvalidArgument(fmt::format("{}: a checkpoint of {} values for {} triggers: resume with the options "
                                              "the run started with", what_, v.size(), triggers_.size()));
        for (std::size_t k = 0; k < triggers_.size(); ++k)
            if (v[1 + 4 * k] != triggers_[k].strain)
                throw InvalidArgument(fmt::format("{}: the checkpoint's trigger {} is at strain {}, this run's at {}",
                                                  what_, k, v[1 + 4 * k], triggers_[k].strain));
        next_ = static_cast<std::size_t>(v[0]);
        for (std::size_t k = 0; k < triggers_.size(); ++k) {
            auto& t = triggers_[k];
            t.at_strain = v[2 + 4 * k], t.step = static_cast<std::int64_t>(v[3 + 4 * k]), t.time = v[4 + 4 * k];
        }
        if (on_restored_)
            for (std::size_t k = 0; k < next_; ++k) on_restored_(triggers_[k]);
    }

private:
    std::function<double()> strain_;
    Callback on_pass_;
    Restored on_restored_;
    const char* what_;
    std::vector<Trigger> triggers_;
    std::size_t next_ = 0;
};

}  // namespace crackle::experiment
