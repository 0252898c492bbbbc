#pragma once
// One pass for a bonded pair's bond and contact. A contact pair (i, j) of the composition's
// first contact law that a bond law also holds is linked to that bond pair: the bond's pass
// computes the contact from the bond's geometry (the same bits the contact's own pass would
// compute) and adds it to the bond's result before one scatter; the contact's pass skips it.
// The contact's own pass runs over a list of the contacts no live bond computes, made again at
// the step's start whenever a bond was removed since (a break, or by hand), so a broken bond's
// contact is back in its own pass from the next step on, whichever law comes first.
//
// Links are a function of the pair lists alone (removed bonds are linked too: their removed
// flag hands the contact back), made again whenever a set's PairSet::layout_version changes:
// after each contact rebuild, a compaction, bonds added, a checkpoint restored. A restored run
// therefore links as the uninterrupted one did. A pair held by two bond laws is linked to the
// first in composition order. Contact laws that can break are not linked (their outcome would
// be reported in another law's pass, out of the event log's law order).
#include "crackle/engine/pair_forces.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/pair_set.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace crackle {

inline constexpr std::uint32_t no_link = std::numeric_limits<std::uint32_t>::max();

// The contact pass's hook: the pass runs over `list`, the contacts that no live bond computes,
// as they stood when the step began (PairLinks::refresh); skips(c) is the test on the flags as
// they are now, which refresh makes that list with (and linked_count counts with).
template <std::size_t N>
struct SkipLinkedContacts {
    static constexpr bool skips_pairs = false;
    static constexpr bool adds_partners = false;
    static constexpr bool lists_pairs = true;
    const std::uint8_t* __restrict owner_law;    // per contact: the bond law's index, or N
    const std::uint32_t* __restrict owner_pair;  // per contact: the bond pair
    std::array<const std::uint8_t*, N> removed;  // per law: its removed flags (bond laws)
    const std::uint32_t* __restrict list;        // the contacts the pass computes, ascending
    std::size_t count;
    [[gnu::always_inline]] bool skips(std::size_t c) const {
        const auto l = owner_law[c];
        return l != N && !removed[l][owner_pair[c]];
    }
    template <int D>
    void add_partner(std::size_t, const PairGeometry<D>&, PairResult<D>&) const {}
};

// A bond pass's hook: adds its linked contact's result, from the bond's geometry.
template <class Contact, int D>
struct AddLinkedContact {
    static constexpr bool skips_pairs = false;
    static constexpr bool adds_partners = true;
    static constexpr bool lists_pairs = false;
    const std::uint32_t* __restrict contact_of;  // per bond pair: its contact, or no_link
    const Contact* law;
    const typename Contact::Params* __restrict params;
    typename Contact::State* __restrict state;
    bool skips(std::size_t) const { return false; }
    [[gnu::always_inline]] void add_partner(std::size_t k, const PairGeometry<D>& g, PairResult<D>& r) const {
        const auto c = contact_of[k];
        if (c != no_link) add_law_result(*law, params[c], state[c], g, r);
    }
};

template <int D, class... L>
class PairLinks {
    static constexpr std::size_t N = sizeof...(L);
    static constexpr std::array<PairSource, N> sources{L::source...};
    static constexpr std::array<bool, N> breaks{law::can_break_v<L>...};
    static constexpr std::size_t find_contact() {
        for (std::size_t i = 0; i < N; ++i)
            if (sources[i] == PairSource::contacts) return i;
        return N;
    }
    static constexpr bool any_bond() {
        for (auto s : sources)
            if (s == PairSource::bonds) return true;
        return false;
    }

public:
    static constexpr std::size_t contact_index = find_contact();  // N: no contact law
    static constexpr bool enabled = contact_index < N && any_bond() && !breaks[contact_index < N ? contact_index : 0];

    // Link again if any set's pair list changed since the last call, and list the contacts the
    // contact pass computes if any bond was removed since. Serial; call as a step begins. A bond
    // that breaks during the step hands its contact back at the next refresh, whatever the laws'
    // order: in the step it breaks its contact acts once, in the bond's pass (the threaded step
    // removes broken pairs only after its passes, so it behaves the same).
    void refresh(const PairSet<L, D>&... sets) {
        if constexpr (enabled) {
            std::array<std::uint64_t, N> now{sets.layout_version()...};
            std::array<std::size_t, N> sizes{sets.size()...};
            if (now != versions_ || sizes != sizes_) {
                link(sets...);
                ++generation_;
                versions_ = now;
                sizes_ = sizes;
            }
            const auto key = pass_key(sets...);
            if (pass_listed_ && key == pass_key_) return;
            const auto& contacts = std::get<contact_index>(std::forward_as_tuple(sets...));
            const SkipLinkedContacts<N> skip{owner_law_.data(), owner_pair_.data(), {removed_of(sets)...}, nullptr, 0};
            contact_pass_.clear();
            for (std::size_t c = 0; c < contacts.size(); ++c)
                if (!contacts.removed[c] && !skip.skips(c)) contact_pass_.push_back(static_cast<std::uint32_t>(c));
            pass_key_ = key;
            pass_listed_ = true;
        }
    }

    // The contacts the contact pass computes, ascending, as of the last refresh.
    std::span<const std::uint32_t> contact_pass() const { return contact_pass_; }

    // What decides which contacts the contact pass computes (and the gather's CSR leaves out):
    // the contacts' removed count, the bonds' removed count, the links' generation.
    std::array<std::uint64_t, 3> pass_key(const PairSet<L, D>&... sets) const {
        std::uint64_t contacts_removed = 0, bonds_removed = 0;
        std::size_t law = 0;
        ([&](const auto& s) {
            if (law == contact_index) contacts_removed = s.removed_count();
            else if (std::remove_cvref_t<decltype(s.law)>::source == PairSource::bonds) bonds_removed += s.removed_count();
            ++law;
        }(sets), ...);
        return {contacts_removed, bonds_removed, generation_};
    }

    // The hook for law I's pass; valid until the sets change (refresh first).
    template <std::size_t I>
    auto hook(PairSet<L, D>&... sets) const {
        if constexpr (!enabled) {
            return NoLinks{};
        } else if constexpr (I == contact_index) {
            return SkipLinkedContacts<N>{owner_law_.data(), owner_pair_.data(), {removed_of(sets)...},
                                         contact_pass_.data(), contact_pass_.size()};
        } else if constexpr (sources[I] == PairSource::bonds) {
            auto& c = std::get<contact_index>(std::forward_as_tuple(sets...));
            return AddLinkedContact<std::remove_cvref_t<decltype(c.law)>, D>{contact_of_[I].data(), &c.law,
                                                                            c.params.data(), c.state.data()};
        } else {
            return NoLinks{};
        }
    }

    // Counts the times the links were made: a change means another set of skipped contacts.
    std::uint64_t generation() const { return generation_; }

    // Contacts computed in a bond's pass now (linked, their bond not removed).
    std::size_t linked_count(PairSet<L, D>&... sets) const {
        if constexpr (!enabled) {
            return 0;
        } else {
            const auto skip = hook<contact_index>(sets...);
            std::size_t n = 0;
            for (std::size_t c = 0; c < owner_law_.size(); ++c) n += skip.skips(c);
            return n;
        }
    }

private:
    using Key = std::pair<std::uint64_t, std::uint32_t>;  // (i << 32 | j, pair index)
    std::array<std::uint64_t, N> versions_{};
    std::array<std::size_t, N> sizes_{};
    std::vector<std::uint8_t> owner_law_;
    std::vector<std::uint32_t> owner_pair_;
    std::array<std::vector<std::uint32_t>, N> contact_of_;
    std::array<std::vector<Key>, N> sorted_;  // each bond law's pairs by (i, j), kept while its list is
    std::array<std::uint64_t, N> sorted_version_{};
    std::uint64_t generation_ = 0;
    std::vector<std::uint32_t> contact_pass_;  // the contacts the contact pass computes, ascending
    std::array<std::uint64_t, 3> pass_key_{};
    bool pass_listed_ = false;

    template <class Set>
    static const std::uint8_t* removed_of(const Set& s) {
        if constexpr (std::remove_cvref_t<decltype(s.law)>::source == PairSource::bonds) return s.removed.data();
        else return nullptr;
    }
    static std::uint64_t key(std::uint32_t i, std::uint32_t j) { return std::uint64_t{i} << 32 | j; }

    void link(const PairSet<L, D>&... sets) {
        const auto& contacts = std::get<contact_index>(std::forward_as_tuple(sets...));
        owner_law_.assign(contacts.size(), static_cast<std::uint8_t>(N));
        owner_pair_.assign(contacts.size(), no_link);
        std::size_t law = 0;
        (link_law(law++, sets, contacts), ...);
    }

    // Bond law `b` (composition index): each contact's (i, j) searched among its sorted pairs.
    template <class Set, class Contacts>
    void link_law(std::size_t b, const Set& bonds, const Contacts& contacts) {
        if constexpr (std::remove_cvref_t<decltype(bonds.law)>::source == PairSource::bonds) {
            auto& sorted = sorted_[b];
            if (sorted_version_[b] != bonds.layout_version() || sorted.size() != bonds.size()) {
                sorted.resize(bonds.size());
                for (std::size_t k = 0; k < bonds.size(); ++k)
                    sorted[k] = {key(bonds.first[k], bonds.second[k]), static_cast<std::uint32_t>(k)};
                std::sort(sorted.begin(), sorted.end());  // pairs of equal (i, j): the lower index first
                sorted_version_[b] = bonds.layout_version();
            }
            auto& of = contact_of_[b];
            of.assign(bonds.size(), no_link);
            for (std::size_t c = 0; c < contacts.size(); ++c) {
                if (owner_law_[c] != N) continue;
                const Key want{key(contacts.first[c], contacts.second[c]), 0};
                const auto at = std::lower_bound(sorted.begin(), sorted.end(), want);
                if (at == sorted.end() || at->first != want.first) continue;
                owner_law_[c] = static_cast<std::uint8_t>(b);
                owner_pair_[c] = at->second;
                of[at->second] = static_cast<std::uint32_t>(c);
            }
        }
    }
};

}  // namespace crackle
