#pragma once
// The pair-force loops, as free functions over one PairSet, so a benchmark can run them on
// their own. Pair forces reach particles in a fixed order (pair order within a law, laws in
// composition order), which keeps results bit-identical for any thread count:
//   - scatter_pair_forces: one thread computes each pair and adds it to both particles;
//   - compute_pair_slots + gather_pair_forces: threads compute into per-pair slots, then each
//     particle sums its own pairs in that same order.
// A law that rests when apart (law::rests_when_apart_v) is not called for a pair with gap >= 0,
// nor an inert one (law::is_inert: a contact with zero springs): its state is reset here, as
// the law would, and its zero force is not added (adding +-0 to a sum that starts at +0 never
// changes it), so results are the same bits as calling it.
// With links (engine/pair_links.hpp) a pair of one law is computed in another law's pass, its
// result added to that pair's before the scatter: the accumulation order changes, not the laws'
// results; both loops do it alike, so results stay bit-identical for any thread count.
// The threaded pair contain orphaned `omp for` loops: inside a parallel region they share the
// work; called outside one they run serially.
#include "crackle/core/error.hpp"
#include "crackle/engine/kinematics.hpp"
#include "crackle/pair_set.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

namespace crackle {

// An outcome found in the threaded loop, handled after it (in pair order).
struct PendingOutcome {
    std::uint32_t pair;
    PairOutcome outcome;
    std::uint8_t law;  // index of the law in the composition
};

// Kept out of line: the rare event path must not crowd the registers of the pair loop.
template <class OnOutcome>
[[gnu::noinline]] void handle_outcome(OnOutcome& on_outcome, std::size_t k, PairOutcome o) {
    on_outcome(k, o);
}

// What a pair loop does beside its own law: nothing by default; engine/pair_links.hpp's hooks
// skip pairs that another law's pass computes (skips(k)) and add a linked partner's result,
// from the same geometry, to a pair's own (add_partner(k, g, r)).
// A hook with lists_pairs runs its pass over list[0, count) (ascending pair indices) in place of
// every pair: engine/pair_links.hpp's contact pass, where most contacts are computed elsewhere.
struct NoLinks {
    static constexpr bool skips_pairs = false;
    static constexpr bool adds_partners = false;
    static constexpr bool lists_pairs = false;
    bool skips(std::size_t) const { return false; }
    template <int D>
    void add_partner(std::size_t, const PairGeometry<D>&, PairResult<D>&) const {}
};

// Whether a pair of Law with these Params and this gap is left out: a law that rests when
// apart, apart, or one that is inert (law/concepts.hpp). Its State is reset, as compute() would.
template <class Law>
[[gnu::always_inline]] inline bool rests(const typename Law::Params& p, typename Law::State& s, double gap) {
    bool idle = law::is_inert<Law>(p);
    if constexpr (law::rests_when_apart_v<Law>) idle = idle || gap >= 0.0;
    if (idle) s = typename Law::State{};
    return idle;
}

// Adds the result of a law that cannot break to r (a linked partner's, in its partner's pass).
template <class Law, int D>
[[gnu::always_inline]] inline void add_law_result(const Law& law, const typename Law::Params& p,
                                                  typename Law::State& s, const PairGeometry<D>& g, PairResult<D>& r) {
    static_assert(!law::can_break_v<Law>, "a partner's outcome would have no pass of its own to report it");
    if (rests<Law>(p, s, g.gap)) return;
    const auto q = law.template compute<D>(g, p, s);
    r.force_on_j += q.force_on_j;
    r.moment_on_i += q.moment_on_i;
    r.moment_on_j += q.moment_on_j;
}

// Live pair k (i, j) of a loop: false where nothing acts (skipped, or resting); otherwise its
// geometry and result, the partner's added. One body for the serial and the threaded loop, so
// both compute the same bits.
template <class Law, int D, bool R, class Links>
[[gnu::always_inline]] inline bool pair_result(const Law& law, const typename Law::Params& p, typename Law::State& s,
                                               std::uint32_t i, std::uint32_t j, std::size_t k,
                                               const Kinematics<D, R>& kin, double dt, const Links& links,
                                               PairGeometry<D>& g, PairResult<D>& r) {
    if constexpr (Links::skips_pairs)
        if (links.skips(k)) return false;
    const auto sep = kin.separation(i, j);
    const bool idle = rests<Law>(p, s, sep.gap);
    if constexpr (!Links::adds_partners)
        if (idle) return false;
    g = kin.geometry(i, j, dt, sep);
    if (idle) r = PairResult<D>{};
    else r = law.template compute<D>(g, p, s);
    if constexpr (Links::adds_partners) links.add_partner(k, g, r);
    return true;
}

// Compute every live pair and add its forces (and torques) to f and t as it goes.
// on_outcome(k, outcome) is called for each pair whose outcome is not `none`, before
// its force is added (a breaking pair still acts in the step it breaks).
template <class Law, int D, bool R, class OnOutcome, class Links = NoLinks>
void scatter_pair_forces(PairSet<Law, D>& set, const Kinematics<D, R>& kin, double dt, Vec<D>* __restrict f,
                         Spin<D>* __restrict torque, OnOutcome&& on_outcome, const Links& links = {}) {
    const Law& law = set.law;
    const std::uint32_t* __restrict first = set.first.data();
    const std::uint32_t* __restrict second = set.second.data();
    const typename Law::Params* __restrict params = set.params.data();
    typename Law::State* __restrict state = set.state.data();
    const std::uint8_t* __restrict removed = set.removed.data();
    std::size_t n = set.size();
    if constexpr (Links::lists_pairs) n = links.count;
    for (std::size_t e = 0; e < n; ++e) {
        std::size_t k = e;
        if constexpr (Links::lists_pairs) k = links.list[e];
        if (removed[k]) continue;
        const auto i = first[k], j = second[k];
        PairGeometry<D> g;
        PairResult<D> r;
        if (!pair_result(law, params[k], state[k], i, j, k, kin, dt, links, g, r)) continue;
        if constexpr (law::can_break_v<Law>) {
            if (r.outcome != PairOutcome::none) [[unlikely]]
                handle_outcome(on_outcome, k, r.outcome);
        }
        f[i] += -r.force_on_j;
        f[j] += r.force_on_j;
        if constexpr (R) {
            Spin<D> ti, tj;
            pair_torques(g, r, ti, tj);
            torque[i] += ti;
            torque[j] += tj;
        }
    }
}

// Compute every pair into its result slot (a removed or skipped pair's slot is zero). Outcomes
// are appended to `outcomes` (this thread's list) in pair order. Call set.prepare_slots()
// before, outside the parallel region. No barrier at the end (nowait): the caller's
// barrier comes before the gather. With a listing hook only the listed pairs' slots are written:
// the CSR must leave the others out (engine/gather_slots.hpp does).
template <class Law, int D, bool R, class Links = NoLinks>
void compute_pair_slots(PairSet<Law, D>& set, const Kinematics<D, R>& kin, double dt,
                        std::vector<PendingOutcome>& outcomes, std::uint8_t law_index, const Links& links = {}) {
    std::int64_t n = static_cast<std::int64_t>(set.size());
    if constexpr (Links::lists_pairs) n = static_cast<std::int64_t>(links.count);
#ifdef _OPENMP
#pragma omp for schedule(static) nowait
#endif
    for (std::int64_t kk = 0; kk < n; ++kk) {
        std::size_t k = static_cast<std::size_t>(kk);
        if constexpr (Links::lists_pairs) k = links.list[k];
        PairGeometry<D> g;
        PairResult<D> r;
        if (set.removed[k] ||
            !pair_result(set.law, set.params[k], set.state[k], set.first[k], set.second[k], k, kin, dt, links, g, r)) {
            set.store(k, Vec<D>::Zero(), zero_spin<D>(), zero_spin<D>());
            continue;
        }
        Spin<D> ti = zero_spin<D>(), tj = zero_spin<D>();
        if constexpr (R) pair_torques(g, r, ti, tj);
        set.store(k, r.force_on_j, ti, tj);
        if constexpr (law::can_break_v<Law>)
            if (r.outcome != PairOutcome::none) [[unlikely]]
                outcomes.push_back({static_cast<std::uint32_t>(k), r.outcome, law_index});
    }
}

// Force on j of pair k as it stands now: a zero increment on a copy of the state, so the
// pair's history is untouched; nothing for a removed pair or one this would break.
template <class Law, int D, bool R>
PairResult<D> evaluate_pair(const PairSet<Law, D>& set, const Kinematics<D, R>& kin, std::size_t k) {
    if (k >= set.size())
        throw InvalidArgument(fmt::format("pair_force<{}>: pair index {} out of range ({} pairs)", Law::name, k,
                                          set.size()));
    auto s = set.state[k];
    const auto r = set.law.template compute<D>(kin.geometry(set.first[k], set.second[k], 0.0), set.params[k], s);
    if (set.removed[k] || removes_pair(r.outcome)) return {};
    return r;
}

// compute_pair_slots for every law of the composition, in its order (law index = position);
// links(index constant) gives each law's hook (NoLinks{} where none).
template <class... Sets, class Kin, class LinksOf>
void compute_all_pair_slots(std::tuple<Sets...>& sets, const Kin& kin, double dt, std::vector<PendingOutcome>& out,
                            LinksOf&& links) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        (compute_pair_slots(std::get<I>(sets), kin, dt, out, static_cast<std::uint8_t>(I),
                            links(std::integral_constant<std::size_t, I>{})),
         ...);
    }(std::index_sequence_for<Sets...>{});
}
template <class... Sets, class Kin>
void compute_all_pair_slots(std::tuple<Sets...>& sets, const Kin& kin, double dt, std::vector<PendingOutcome>& out) {
    compute_all_pair_slots(sets, kin, dt, out, [](auto) { return NoLinks{}; });
}

// Each particle's force (and torque) = the sum of its pairs' slots, sets in the order given.
// Overwrites f and t for particles [0, n); `omp for` with its closing barrier.
template <bool R, int D, class... Sets>
void gather_pair_forces(std::size_t n, Vec<D>* __restrict f, Spin<D>* __restrict t, const Sets&... sets) {
    const auto count = static_cast<std::int64_t>(n);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (std::int64_t pp = 0; pp < count; ++pp) {
        const auto p = static_cast<std::size_t>(pp);
        Vec<D> fp = Vec<D>::Zero();
        Spin<D> tp = zero_spin<D>();
        (sets.template gather<R>(p, fp, tp), ...);
        f[p] = fp;
        if constexpr (R) t[p] = tp;
    }
}

}  // namespace crackle
