#pragma once
// The pairs of one law, as a structure of arrays: indices (i, j), the law's per-pair
// Params and State, and a removed flag. Pairs stay in creation order (bonds) or sorted
// by (i, j) (contacts); a removed pair is skipped and compacted away later, never in the
// middle of a step.
//
// Pair indices: k stays valid until the next compaction, which only Model::rebuild() does
// (when more than 1/8 of a set is removed, and for contacts at every neighbour rebuild).
// Hold (i, j) across steps and look the pair up again with find(i, j).
//
// For the threaded step each pair also has a private result slot, and a private CSR
// index lists, per particle, the pairs it belongs to in ascending order.
//
// layout_version() names the current list of pairs (which pair has which index): it changes
// whenever pairs are added, compacted, cleared or restored, never when one is marked removed,
// so anything that holds pair indices (engine/pair_links.hpp) knows when they are stale.
#include "crackle/core/error.hpp"
#include "crackle/law/concepts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace crackle {

template <class Law, int D>
class PairSet {
public:
    using Params = typename Law::Params;
    using State = typename Law::State;

    Law law;
    std::vector<std::uint32_t> first;
    std::vector<std::uint32_t> second;
    std::vector<Params> params;
    std::vector<State> state;
    std::vector<std::uint8_t> removed;

    std::size_t size() const { return first.size(); }
    std::size_t removed_count() const { return removed_count_; }
    std::size_t active_count() const { return size() - removed_count_; }

    // `distance` is the centre distance at creation, kept so Params can be made again
    // from the law's material (refresh_params) with the same rest length.
    void add(std::uint32_t i, std::uint32_t j, const Params& p, const State& s = State{}, double distance = 0.0) {
        first.push_back(i);
        second.push_back(j);
        params.push_back(p);
        state.push_back(s);
        removed.push_back(0);
        created_distance_.push_back(distance);
        layout_changed();
    }

    void mark_removed(std::size_t k) {
        if (!removed[k]) {
            removed[k] = 1;
            ++removed_count_;
        }
    }

    // Index of the live pair (min(i,j), max(i,j)), if there is one; O(pairs).
    std::optional<std::size_t> find(std::uint32_t i, std::uint32_t j) const {
        const auto a = std::min(i, j), b = std::max(i, j);
        for (std::size_t k = 0; k < size(); ++k)
            if (!removed[k] && first[k] == a && second[k] == b) return k;
        return std::nullopt;
    }
    double created_distance(std::size_t k) const { return created_distance_[k]; }

    void clear() {
        first.clear();
        second.clear();
        params.clear();
        state.clear();
        removed.clear();
        created_distance_.clear();
        removed_count_ = 0;
        layout_changed();
    }

    // Drop removed pairs, keeping the order of the rest.
    // The engine's rule: compact once more than 1/8 of the pairs are removed.
    void compact_if_sparse() {
        if (removed_count_ * 8 > size()) compact();
    }
    void compact() {
        if (removed_count_ == 0) return;
        std::size_t w = 0;
        for (std::size_t k = 0; k < size(); ++k) {
            if (removed[k]) continue;
            first[w] = first[k];
            second[w] = second[k];
            params[w] = params[k];
            state[w] = state[k];
            created_distance_[w] = created_distance_[k];
            removed[w] = 0;
            ++w;
        }
        first.resize(w);
        second.resize(w);
        params.resize(w);
        state.resize(w);
        removed.resize(w);
        created_distance_.resize(w);
        removed_count_ = 0;
        layout_changed();
    }

    // Pairs, params, state and removed flags, for checkpoints; the law's material is not
    // saved (it comes from the options the run started with).
    template <class Out>
    void save_state(Out& out) const {
        out.put(first), out.put(second), out.put(params), out.put(state), out.put(removed), out.put(created_distance_);
        out.put(static_cast<std::uint64_t>(removed_count_));
    }
    template <class In>
    void restore_state(In& in) {
        in.get(first), in.get(second), in.get(params), in.get(state), in.get(removed), in.get(created_distance_);
        removed_count_ = static_cast<std::size_t>(in.template take<std::uint64_t>());
        const std::size_t n = first.size();
        if (second.size() != n || params.size() != n || state.size() != n || removed.size() != n ||
            created_distance_.size() != n || removed_count_ > n)
            throw InvalidArgument(fmt::format("pair set of {}: fields of different lengths in the checkpoint", Law::name));
        layout_changed();
    }

    // Unique among all pair sets of the process (a fresh number after each layout change).
    std::uint64_t layout_version() const {
        if (version_ == 0) version_ = next_version_.fetch_add(1, std::memory_order_relaxed) + 1;
        return version_;
    }

    // ---- threaded step: result slots and the per-particle gather ------------------------
    // Size the slots and (re)build the CSR if pairs changed. Serial; call before a region.
    void prepare_slots(std::size_t particles) {
        prepare_slots(particles, {}, [](std::size_t) { return false; });
    }
    // The same, with the pairs `left_out(k)` names kept out of the CSR: pairs whose slot stays
    // zero (removed ones, contacts computed in their bond's pass), which the gather would only
    // add as zeros (bit-identical: a sum that starts at +0 never holds -0). The CSR is built
    // again whenever `key` (what decides left_out) differs from the last build's.
    using GatherKey = std::array<std::uint64_t, 3>;
    template <class LeftOut>
    void prepare_slots(std::size_t particles, const GatherKey& key, LeftOut&& left_out) {
        result_force_.resize(size());
        result_torque_i_.resize(size());
        result_torque_j_.resize(size());
        if (!csr_valid_ || csr_offset_.size() != particles + 1 || key != csr_key_) {
            build_csr(particles, left_out);
            csr_key_ = key;
        }
    }
    // CSR entries now (both ends of every pair gathered), for tests and benches.
    std::size_t gathered_entries() const { return csr_entry_.size(); }
    void store(std::size_t k, const Vec<D>& force_on_j, const Spin<D>& ti, const Spin<D>& tj) {
        result_force_[k] = force_on_j;
        result_torque_i_[k] = ti;
        result_torque_j_[k] = tj;
    }
    // Add particle p's pair forces (and torques, with Rotation) in ascending pair order.
    template <bool Rotation>
    void gather(std::size_t p, Vec<D>& f, Spin<D>& t) const {
        for (std::uint32_t e = csr_offset_[p]; e < csr_offset_[p + 1]; ++e) {
            const std::uint32_t entry = csr_entry_[e];
            const std::size_t k = entry >> 1;
            if (entry & 1u) {
                f += result_force_[k];
                if constexpr (Rotation) t += result_torque_j_[k];
            } else {
                f += -result_force_[k];
                if constexpr (Rotation) t += result_torque_i_[k];
            }
        }
    }

    static constexpr std::size_t bytes_per_pair() {
        return 2 * sizeof(std::uint32_t) + sizeof(Params) + sizeof(State) + sizeof(std::uint8_t) + sizeof(double);
    }
    // Extra per pair held by the threaded path: result slots and two CSR entries.
    static constexpr std::size_t threaded_bytes_per_pair() {
        return sizeof(Vec<D>) + 2 * sizeof(Spin<D>) + 2 * sizeof(std::uint32_t);
    }

private:
    // CSR: pairs of particle p are csr_entry_[csr_offset_[p] .. csr_offset_[p+1]),
    // each entry (pair << 1) | (p is the pair's second particle).
    template <class LeftOut>
    void build_csr(std::size_t particles, LeftOut&& left_out) {
        csr_offset_.assign(particles + 1, 0);
        for (std::size_t k = 0; k < size(); ++k) {
            if (left_out(k)) continue;
            ++csr_offset_[first[k] + 1];
            ++csr_offset_[second[k] + 1];
        }
        for (std::size_t p = 0; p < particles; ++p) csr_offset_[p + 1] += csr_offset_[p];
        csr_entry_.resize(csr_offset_[particles]);
        std::vector<std::uint32_t> fill(csr_offset_.begin(), csr_offset_.end() - 1);
        for (std::size_t k = 0; k < size(); ++k) {
            if (left_out(k)) continue;
            const auto e = static_cast<std::uint32_t>(k << 1);
            csr_entry_[fill[first[k]]++] = e;
            csr_entry_[fill[second[k]]++] = e | 1u;
        }
        csr_valid_ = true;
    }

    std::vector<double> created_distance_;
    std::size_t removed_count_ = 0;
    std::vector<Vec<D>> result_force_;
    std::vector<Spin<D>> result_torque_i_;
    std::vector<Spin<D>> result_torque_j_;
    std::vector<std::uint32_t> csr_offset_;
    std::vector<std::uint32_t> csr_entry_;
    bool csr_valid_ = false;
    GatherKey csr_key_{};
    mutable std::uint64_t version_ = 0;  // 0: changed since last asked
    static inline std::atomic<std::uint64_t> next_version_{0};

    void layout_changed() {
        csr_valid_ = false;
        version_ = 0;
    }
};

}  // namespace crackle
