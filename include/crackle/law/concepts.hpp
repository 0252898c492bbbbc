#pragma once
// What a pair law must provide. A law is a plain struct: its parameters (shared by
// all pairs, e.g. a material table), a per-pair Params made when the pair is created,
// a per-pair State that evolves, and one const function turning geometry into force.
// Three traits are optional, false when a law does not declare them: `produces_torque` (any
// tangential force or couple), `can_break` (can report an outcome) and `rests_when_apart`
// (compute() on a pair with gap >= 0 returns a zero result and sets State to State{}, as a
// contact law without cohesion does: the engine then skips such a pair after its gap alone);
// read them through law::produces_torque_v<L>, law::can_break_v<L>, law::rests_when_apart_v<L>.
// One optional function: `static bool is_inert(const Params&)`, true for Params with which
// compute() gives a zero force and no moments (+-0) whatever the geometry and State, and turns
// State{} into State{} (a contact with zero springs): the engine then skips such a pair and
// sets its State to State{}. Read it through law::is_inert<L>(params) (false if not declared).
#include "crackle/law/pair_types.hpp"

#include <concepts>

namespace crackle {

namespace law {
template <class L>
inline constexpr bool produces_torque_v = false;
template <class L>
    requires requires { { L::produces_torque } -> std::convertible_to<bool>; }
inline constexpr bool produces_torque_v<L> = L::produces_torque;
template <class L>
inline constexpr bool can_break_v = false;
template <class L>
    requires requires { { L::can_break } -> std::convertible_to<bool>; }
inline constexpr bool can_break_v<L> = L::can_break;
template <class L>
inline constexpr bool rests_when_apart_v = false;
template <class L>
    requires requires { { L::rests_when_apart } -> std::convertible_to<bool>; }
inline constexpr bool rests_when_apart_v<L> = L::rests_when_apart;
template <class L>
inline constexpr bool declares_inert_v = requires(const typename L::Params& p) {
    { L::is_inert(p) } -> std::convertible_to<bool>;
};
template <class L>
bool is_inert(const typename L::Params& p) {
    if constexpr (declares_inert_v<L>) return L::is_inert(p);
    else return false;
}
}  // namespace law

template <class L, int D>
concept PairLaw = requires(const L& law, const PairGeometry<D>& g, const PairContext& ctx,
                           const typename L::Params& p, typename L::State& s) {
    typename L::Params;
    typename L::State;
    { L::source } -> std::convertible_to<PairSource>;
    { L::name } -> std::convertible_to<const char*>;
    { law.make_params(ctx) } -> std::same_as<typename L::Params>;
    { law.template compute<D>(g, p, s) } -> std::same_as<PairResult<D>>;
    { law.stiffness(p, s) } -> std::same_as<PairStiffness>;
    { law.strain_energy(p, s) } -> std::convertible_to<double>;
} && std::default_initializable<typename L::State> && std::copyable<typename L::Params>;

template <class L, int D>
concept BondLaw = PairLaw<L, D> && (L::source == PairSource::bonds);

template <class L, int D>
concept ContactLaw = PairLaw<L, D> && (L::source == PairSource::contacts);

}  // namespace crackle
