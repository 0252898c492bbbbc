#pragma once
// Rebuilding a contact law's pair set from fresh neighbour candidates, carrying each
// surviving contact's Params and State (its shear history) over; and leaving bonded pairs to
// their bond where the contact law asks for it (LinearContact's ContactMode::unbonded).
#include "crackle/law/concepts.hpp"
#include "crackle/neighbour/cell_list.hpp"
#include "crackle/pair_set.hpp"

#include <algorithm>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle {

// The first law of the composition whose pairs come from contacts (the last law if none).
template <class First, class... Rest>
struct first_contact_law {
    using type = std::conditional_t<First::source == PairSource::contacts, First,
                                    typename first_contact_law<Rest...>::type>;
};
template <class Last>
struct first_contact_law<Last> {
    using type = Last;
};

// `candidates` sorted by (i, j), as the neighbour search gives them; `set` is sorted too,
// so one walk over both lists finds every pair that is still a candidate.
template <class Law, int D, class Particles>
void merge_contacts(PairSet<Law, D>& set, const std::vector<IndexPair>& candidates, const Particles& p) {
    PairSet<Law, D> next;
    next.law = set.law;
    std::size_t k = 0;
    for (const auto& [i, j] : candidates) {
        while (k < set.size() && std::pair{set.first[k], set.second[k]} < std::pair{i, j}) ++k;
        const bool kept = k < set.size() && set.first[k] == i && set.second[k] == j;
        const double d = (p.position[j] - p.position[i]).norm();
        if (kept) next.add(i, j, set.params[k], set.state[k], d);
        else next.add(i, j, set.law.make_params(PairContext{p.radius[i], p.radius[j], d, p.phase[i], p.phase[j]}), {}, d);
    }
    set = std::move(next);
}

// A contact law that may leave a bonded pair to its bond: leaves_bonded(phase_i, phase_j).
template <class Law>
concept LeavesBondedContacts = requires(const Law& l, std::uint16_t a) {
    { l.leaves_bonded(a, a) } -> std::convertible_to<bool>;
    { l.leaves_any_bonded() } -> std::convertible_to<bool>;
};

// After merge_contacts: a contact whose phases leave it to a bond, between two particles that
// some bond law holds intact, gets Params{} and a fresh State (it carries nothing); the other
// contacts of those phases get their own Params again (the bond has gone since the last call).
template <class Contact, int D, class Particles, class... Sets>
void leave_bonded_contacts(PairSet<Contact, D>& contacts, const Particles& p, const Sets&... sets) {
    if constexpr (LeavesBondedContacts<Contact>) {
        if (!contacts.law.leaves_any_bonded()) return;
        auto key = [](std::uint32_t i, std::uint32_t j) { return std::uint64_t{i} << 32 | j; };  // i < j
        std::vector<std::uint64_t> held;
        auto collect = [&](const auto& set) {
            if constexpr (std::remove_cvref_t<decltype(set.law)>::source == PairSource::bonds)
                for (std::size_t k = 0; k < set.size(); ++k)
                    if (!set.removed[k] && contacts.law.leaves_bonded(p.phase[set.first[k]], p.phase[set.second[k]]))
                        held.push_back(key(set.first[k], set.second[k]));
        };
        (collect(sets), ...);
        std::sort(held.begin(), held.end());
        for (std::size_t k = 0; k < contacts.size(); ++k) {
            const auto i = contacts.first[k], j = contacts.second[k];
            if (!contacts.law.leaves_bonded(p.phase[i], p.phase[j])) continue;
            if (std::binary_search(held.begin(), held.end(), key(i, j))) {
                contacts.params[k] = {};
                contacts.state[k] = {};
            } else {
                const double d = (p.position[j] - p.position[i]).norm();
                contacts.params[k] = contacts.law.make_params(PairContext{p.radius[i], p.radius[j], d, p.phase[i], p.phase[j]});
            }
        }
    }
}

// The whole contact rebuild: fresh candidates from the neighbour search, merged into the
// contact set with their history, then bonded pairs left to their bonds where asked.
template <class Contact, int D, class Neighbour, class Particles, class... Sets>
void rebuild_contacts(PairSet<Contact, D>& contacts, Neighbour& search, std::vector<IndexPair>& candidates,
                      const Particles& p, const std::tuple<Sets...>& all_sets) {
    search.build(p.position, p.radius, candidates);
    merge_contacts(contacts, candidates, p);
    std::apply([&](const auto&... s) { leave_bonded_contacts(contacts, p, s...); }, all_sets);
}

}  // namespace crackle
