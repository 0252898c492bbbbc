#pragma once
// What a particle storage must provide: named per-particle fields the step loops index.
#include "crackle/storage/soa_particles.hpp"

#include <concepts>

namespace crackle {

template <class P>
concept ParticleStorage = requires(P& p, const P& cp, const ParticleSpec<P::dim>& spec, std::size_t i) {
    { P::dim } -> std::convertible_to<int>;
    { P::has_rotation } -> std::convertible_to<bool>;
    { cp.size() } -> std::convertible_to<std::size_t>;
    { p.add(spec) } -> std::convertible_to<std::uint32_t>;
    { p.position[i] } -> std::convertible_to<Vec<P::dim>>;
    { p.velocity[i] } -> std::convertible_to<Vec<P::dim>>;
    { p.force[i] } -> std::convertible_to<Vec<P::dim>>;
    { p.external_force[i] } -> std::convertible_to<Vec<P::dim>>;
    { p.radius[i] } -> std::convertible_to<double>;
    { p.mass[i] } -> std::convertible_to<double>;
    { p.inv_mass[i] } -> std::convertible_to<double>;
    { p.phase[i] } -> std::convertible_to<std::uint16_t>;
    { p.fixity[i] } -> std::convertible_to<std::uint8_t>;
    p.scale_inertia(i, 1.0);
} && (!P::has_rotation || requires(P& p, std::size_t i) {
    { p.spin[i] } -> std::convertible_to<Spin<P::dim>>;
    { p.torque[i] } -> std::convertible_to<Spin<P::dim>>;
    { p.inv_inertia[i] } -> std::convertible_to<double>;
});

// A storage policy is a family: `typename S::template particles<D, Rotation>`.
template <class S, int D>
concept StoragePolicy = ParticleStorage<typename S::template particles<D, true>> &&
                        ParticleStorage<typename S::template particles<D, false>>;

static_assert(StoragePolicy<storage::SoA, 2>);

}  // namespace crackle
