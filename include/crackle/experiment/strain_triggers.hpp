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
    // For checkpoints: how many fired, and every trigger as it stands.
    void save_state(io::ByteWriter& out) const override {
        out.put(static_cast<std::uint64_t>(next_));
        out.put(triggers_);
    }
    void restore_state(io::ByteReader& in) override {
        const auto fired = in.take<std::uint64_t>();
        const auto saved = in.take<std::vector<Trigger>>();
        if (saved.size() != triggers_.size() || fired > saved.size())
            throw InvalidArgument(fmt::format("{}: a checkpoint of {} triggers ({} fired) for {}: resume with the options "
                                              "the run started with", what_, saved.size(), fired, triggers_.size()));
        for (std::size_t k = 0; k < triggers_.size(); ++k)
            if (saved[k].strain != triggers_[k].strain)
                throw InvalidArgument(fmt::format("{}: the checkpoint's trigger {} is at strain {}, this run's at {}",
                                                  what_, k, saved[k].strain, triggers_[k].strain));
        next_ = static_cast<std::size_t>(fired);
        triggers_ = saved;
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
