#pragma once
// What a pair law must provide. A law is a plain struct: its parameters (shared by
// all pairs, e.g. a material table), a per-pair Params made when the pair is created,
// a per-pair State that evolves, and one const function turning geometry into force.
#include "crackle/law/pair_types.hpp"

#include <concepts>

namespace crackle {

template <class L, int D>
concept PairLaw = requires(const L& law, const PairGeometry<D>& g, const PairContext& ctx,
                           const typename L::Params& p, typename L::State& s) {
    typename L::Params;
    typename L::State;
    { L::source } -> std::convertible_to<PairSource>;
    { L::produces_torque } -> std::convertible_to<bool>;  // any tangential force or couple
    { L::can_break } -> std::convertible_to<bool>;        // can report an outcome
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
