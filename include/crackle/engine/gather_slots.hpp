#pragma once
// The threaded step's result slots and per-particle CSRs (pair_set.hpp), prepared before each
// step's region. A pair whose slot stays zero is left out of its CSR: removed pairs, and the
// contacts computed in their bond's pass (engine/pair_links.hpp; in an RVE most contacts:
// 6,652 of 7,939 at 30 um), which the gather would only add as zeros. A set's CSR is built
// again when its removed count changes; the contacts' also when a bond is removed (that hands
// its contact back to the contact pass) or the links are made again. docs/benchmarks.md has
// what this saves (the 63 um RVE on 2 threads: +12 %).
#include "crackle/engine/pair_links.hpp"
#include "crackle/law/concepts.hpp"

#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>

namespace crackle {

template <int D, class... L>
void prepare_gather(std::tuple<PairSet<L, D>...>& sets, const PairLinks<D, L...>& links, std::size_t particles) {
    using Links = PairLinks<D, L...>;
    std::uint64_t bonds_removed = 0;
    std::apply([&](const auto&... s) {
        ((bonds_removed += std::remove_cvref_t<decltype(s.law)>::source == PairSource::bonds ? s.removed_count() : 0), ...);
    }, sets);
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ([&] {
            auto& set = std::get<I>(sets);
            const std::uint64_t removed = set.removed_count();
            if constexpr (I == Links::contact_index && Links::enabled) {
                const auto skip = std::apply([&](auto&... s) { return links.template hook<I>(s...); }, sets);
                set.prepare_slots(particles, {removed, bonds_removed, links.generation()},
                                  [&](std::size_t k) { return set.removed[k] != 0 || skip.skips(k); });
            } else {
                set.prepare_slots(particles, {removed, 0, 0}, [&](std::size_t k) { return set.removed[k] != 0; });
            }
        }(), ...);
    }(std::index_sequence_for<L...>{});
}

}  // namespace crackle
