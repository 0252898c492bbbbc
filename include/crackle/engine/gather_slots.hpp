#pragma once
// The threaded step's result slots and per-particle CSRs (pair_set.hpp), prepared before each
// step's region. A pair whose slot stays zero is left out of its CSR: removed pairs, and the
// contacts computed in their bond's pass (engine/pair_links.hpp; in an RVE most contacts:
// 6,652 of 7,939 at 30 um), which the gather would only add as zeros, and whose slots the
// contact pass no longer writes (it runs over PairLinks' list of the others). A set's CSR is
// built again when its removed count changes; the contacts' with the same key as that list
// (PairLinks::pass_key: also when a bond is removed or the links are made again).
// docs/benchmarks.md has what this saves (the 63 um RVE on 2 threads: +12 %).
#include "crackle/engine/pair_links.hpp"
#include "crackle/law/concepts.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>

namespace crackle {

template <int D, class... L>
void prepare_gather(std::tuple<PairSet<L, D>...>& sets, const PairLinks<D, L...>& links, std::size_t particles) {
    using Links = PairLinks<D, L...>;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ([&] {
            auto& set = std::get<I>(sets);
            const std::uint64_t removed = set.removed_count();
            if constexpr (I == Links::contact_index && Links::enabled) {
                // Left out: every contact the contact pass does not list (PairLinks::refresh), under
                // the same key, so the CSR holds exactly the slots that pass writes.
                const auto listed = links.contact_pass();
                set.prepare_slots(particles, std::apply([&](auto&... s) { return links.pass_key(s...); }, sets),
                                  [&](std::size_t k) {
                                      return !std::binary_search(listed.begin(), listed.end(),
                                                                 static_cast<std::uint32_t>(k));
                                  });
            } else {
                set.prepare_slots(particles, {removed, 0, 0}, [&](std::size_t k) { return set.removed[k] != 0; });
            }
        }(), ...);
    }(std::index_sequence_for<L...>{});
}

}  // namespace crackle
