#pragma once
// The pairs of one law, as a structure of arrays: indices (i, j), the law's per-pair
// Params and State, and a removed flag. Pairs stay in creation order (bonds) or sorted
// by (i, j) (contacts); a removed pair is skipped and compacted away later, never in the
// middle of a step. For the threaded step each pair also has a result slot, and the CSR
// index lists, per particle, the pairs it belongs to in ascending order.
#include "crackle/law/concepts.hpp"

#include <cstdint>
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

    // Threaded step: per-pair force on j and the total torques on i and j.
    std::vector<Vec<D>> result_force;
    std::vector<Spin<D>> result_torque_i;
    std::vector<Spin<D>> result_torque_j;
    std::vector<PairOutcome> result_outcome;

    // CSR: pairs of particle p are csr_entry[csr_offset[p] .. csr_offset[p+1]),
    // each entry (pair << 1) | (p is the pair's second particle).
    std::vector<std::uint32_t> csr_offset;
    std::vector<std::uint32_t> csr_entry;
    bool csr_valid = false;

    std::size_t size() const { return first.size(); }
    std::size_t removed_count() const { return removed_count_; }
    std::size_t active_count() const { return size() - removed_count_; }

    void add(std::uint32_t i, std::uint32_t j, const Params& p, const State& s = State{}) {
        first.push_back(i);
        second.push_back(j);
        params.push_back(p);
        state.push_back(s);
        removed.push_back(0);
        csr_valid = false;
    }

    void mark_removed(std::size_t k) {
        if (!removed[k]) {
            removed[k] = 1;
            ++removed_count_;
        }
    }

    void clear() {
        first.clear();
        second.clear();
        params.clear();
        state.clear();
        removed.clear();
        removed_count_ = 0;
        csr_valid = false;
    }

    // Drop removed pairs, keeping the order of the rest.
    void compact() {
        if (removed_count_ == 0) return;
        std::size_t w = 0;
        for (std::size_t k = 0; k < size(); ++k) {
            if (removed[k]) continue;
            first[w] = first[k];
            second[w] = second[k];
            params[w] = params[k];
            state[w] = state[k];
            removed[w] = 0;
            ++w;
        }
        first.resize(w);
        second.resize(w);
        params.resize(w);
        state.resize(w);
        removed.resize(w);
        removed_count_ = 0;
        csr_valid = false;
    }

    void build_csr(std::size_t particles) {
        csr_offset.assign(particles + 1, 0);
        for (std::size_t k = 0; k < size(); ++k) {
            ++csr_offset[first[k] + 1];
            ++csr_offset[second[k] + 1];
        }
        for (std::size_t p = 0; p < particles; ++p) csr_offset[p + 1] += csr_offset[p];
        csr_entry.resize(2 * size());
        std::vector<std::uint32_t> fill(csr_offset.begin(), csr_offset.end() - 1);
        for (std::size_t k = 0; k < size(); ++k) {
            const auto e = static_cast<std::uint32_t>(k << 1);
            csr_entry[fill[first[k]]++] = e;
            csr_entry[fill[second[k]]++] = e | 1u;
        }
        csr_valid = true;
    }

    void ensure_result_slots() {
        result_force.resize(size());
        result_torque_i.resize(size());
        result_torque_j.resize(size());
        result_outcome.resize(size());
    }

    static constexpr std::size_t bytes_per_pair() {
        return 2 * sizeof(std::uint32_t) + sizeof(Params) + sizeof(State) + sizeof(std::uint8_t);
    }

private:
    std::size_t removed_count_ = 0;
};

}  // namespace crackle
