#pragma once
// A DEM simulation composed at compile time from policies:
//
//   using Matrix2D = crackle::Model<crackle::Dim<2>, crackle::storage::SoA,
//                                   crackle::neighbour::CellList,
//                                   crackle::Laws<crackle::law::LinearContact, crackle::law::ParallelBond>,
//                                   crackle::integrate::Leapfrog<crackle::damping::Local>>;
//
// The composition decides what exists: no law that makes torque, no rotational state;
// no breakable law, no event log; no contact law, no neighbour search.
//
// One step: rebuild neighbours if needed -> each law computes its pairs -> walls -> integrate.
// Model is the composition; each job is a component in engine/ (docs/architecture.md has the
// map); wall contact sits beside the wall (boundary/wall_contact.hpp). With several threads a
// step is one parallel region (engine/step_region.hpp), bit-identical for any thread count.
#include "crackle/boundary/wall.hpp"
#include "crackle/boundary/wall_contact.hpp"
#include "crackle/engine/contact_rebuild.hpp"
#include "crackle/engine/gather_slots.hpp"
#include "crackle/engine/instability.hpp"
#include "crackle/engine/kinematics.hpp"
#include "crackle/engine/model_state.hpp"
#include "crackle/engine/outcome_recording.hpp"
#include "crackle/engine/pair_forces.hpp"
#include "crackle/engine/pair_links.hpp"
#include "crackle/engine/rebuild_trigger.hpp"
#include "crackle/engine/scene_checks.hpp"
#include "crackle/engine/step_region.hpp"
#include "crackle/engine/step_threads.hpp"
#include "crackle/engine/threads.hpp"
#include "crackle/engine/time_step_control.hpp"
#include "crackle/events.hpp"
#include "crackle/integrate/leapfrog.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/model_parts.hpp"
#include "crackle/neighbour/cell_list.hpp"
#include "crackle/pair_set.hpp"
#include "crackle/storage/concepts.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle {

template <class DimT, class StorageP, class NeighbourP, class LawList, class IntegratorP>
class Model;

template <int D, class StorageP, class NeighbourP, class... L, class IntegratorP>
class Model<Dim<D>, StorageP, NeighbourP, Laws<L...>, IntegratorP> {
    static_assert(sizeof...(L) > 0, "a Model needs at least one law in Laws<...>");
    static_assert((PairLaw<L, D> && ...), "every law in Laws<...> must model crackle::PairLaw (law/concepts.hpp)");
    static_assert(StoragePolicy<StorageP, D>, "the storage policy must model crackle::StoragePolicy");
    static_assert(NeighbourSearch<NeighbourP, D>, "the neighbour policy must model crackle::NeighbourSearch");

public:
    using LawList = Laws<L...>;
    static constexpr int dim = D;
    static constexpr bool has_rotation = LawList::produces_torque;
    static constexpr bool has_events = LawList::can_break;
    static constexpr bool has_contacts = LawList::has_contact_law;
    static_assert(!has_contacts || NeighbourP::finds_pairs,
                  "a contact law needs a neighbour search that finds pairs (neighbour::CellList), not neighbour::None");
    using Particles = typename StorageP::template particles<D, has_rotation>;
    static_assert(Integrator<IntegratorP, Particles>, "the integrator policy must model crackle::Integrator");
    using Neighbour = std::conditional_t<has_contacts, NeighbourP, neighbour::None>;
    using Events = std::conditional_t<has_events, EventLog<D>, NoEventLog<D>>;
    using ContactLaw = typename first_contact_law<L...>::type;  // meaningful where has_contacts
    using Kinematics = crackle::Kinematics<D, has_rotation>;

    Model() = default;
    // The laws, with their materials, in the order of Laws<...>.
    explicit Model(L... laws) : pairs_(make_set(std::move(laws))...) {}

    IntegratorP& integrator() { return integrator_; }
    Neighbour& neighbour_search() { return neighbour_; }

    // ---- building a scene ------------------------------------------------------------
    std::uint32_t add_particle(const ParticleSpec<D>& s) {
        check_in_front_of_walls(s.position, walls_);
        dirty_ = true;
        const auto id = particles_.add(s);
        time_step_.particle_added(particles_);  // density scaling on: keep sizes equal
        return id;
    }
    Particles& particles() { return particles_; }
    const Particles& particles() const { return particles_; }
    std::size_t size() const { return particles_.size(); }

    template <class Law>
    Law& law() { return pair_set<Law>().law; }
    template <class Law>
    PairSet<Law, D>& pair_set() { return std::get<index_of<Law>()>(pairs_); }
    template <class Law>
    const PairSet<Law, D>& pair_set() const { return std::get<index_of<Law>()>(pairs_); }
    template <class F>
    void for_each_pair_set(F&& f) { std::apply([&](auto&... s) { (f(s), ...); }, pairs_); }
    template <class F>
    void for_each_pair_set(F&& f) const { std::apply([&](const auto&... s) { (f(s), ...); }, pairs_); }

    // Create a bond of `Law` between i and j, with its parameters from the law's material.
    // The index returned is valid until the next compaction (see pair_set.hpp): to find the
    // bond later, use pair_set<Law>().find(i, j).
    template <class Law>
    std::size_t bond(std::uint32_t i, std::uint32_t j) {
        const double d = checked_bond_distance(particles_, i, j);
        return add_bond<Law>(i, j, pair_set<Law>().law.make_params(context(i, j, d)), d);
    }
    template <class Law>
    std::size_t bond(std::uint32_t i, std::uint32_t j, const typename Law::Params& p) {
        return add_bond<Law>(i, j, p, checked_bond_distance(particles_, i, j));
    }

    // Make every pair's Params of `Law` again from the law's current material (after
    // set_material, say), each with the centre distance it was created at. Explicit Params
    // given to bond(i, j, p) are replaced too. The time step is re-checked before the next step.
    template <class Law>
    void refresh_params() {
        auto& set = pair_set<Law>();
        for (std::size_t k = 0; k < set.size(); ++k)
            set.params[k] = set.law.make_params(context(set.first[k], set.second[k], set.created_distance(k)));
        dirty_ = true;
    }

    std::size_t add_wall(Wall<D> w) {
        check_wall_in_front(w, particles_);
        walls_.push_back(std::move(w));
        dirty_ = true;
        return walls_.size() - 1;
    }
    // Take a wall out of the scene (e.g. the packing box before a test adds its platens).
    void remove_wall(std::size_t k) {
        if (k >= walls_.size()) throw_invalid("wall index", static_cast<double>(k), "no such wall");
        walls_.erase(walls_.begin() + static_cast<std::ptrdiff_t>(k));
        dirty_ = true;
    }
    Wall<D>& wall(std::size_t k) { return walls_.at(k); }
    const std::vector<Wall<D>>& walls() const { return walls_; }

    // One thread unless told; crackle::default_threads() gives the machine's count. With
    // ThreadUse::fastest (the default where crackle::default_thread_use() says so) steps use
    // as many of them as time fastest now (engine/thread_governor.hpp); results do not change.
    void set_threads(int n) { threads_.set_count(n); }
    void set_thread_use(ThreadUse use, ThreadGovernorSettings settings = {}) { threads_.set_use(use, settings); }
    int threads() const { return threads_.count(); }
    ThreadUse thread_use() const { return threads_.use(); }
    const ThreadGovernor& thread_governor() const { return threads_.governor(); }

    // ---- time step ----------------------------------------------------------------------
    // Eq 27 over every particle and every stiffness acting on it (bonds, contact
    // candidates, walls): dt_crit = min_i min(sqrt(m_i / k_tran,i), sqrt(I_i / k_rot,i)).
    CriticalStep critical_time_step() {
        prepare();
        crackle::check_masses(particles_);  // set by hand, maybe
        return time_step_.critical(particles_, stiffness());
    }
    // The stiffness acting on each particle (N/m, N m/rad) from its pairs (bonds, contact
    // candidates) and walls, as the critical step sees it; servos take their gains from it. O(pairs).
    ParticleStiffness stiffness_on_particles() {
        prepare();
        return stiffness();
    }
    // Use a fixed dt. It must not exceed safety x critical, unless density scaling is on,
    // in which case masses of the particles that limit the step are scaled up to fit.
    TimeStepReport set_time_step(double dt, TimeStepOptions opt = {}) {
        time_step_.set_fixed(dt, opt);
        prepare();
        return apply_time_step();
    }
    // Use dt = fraction x critical, recomputed whenever the pairs change.
    TimeStepReport use_critical_fraction(double fraction) {
        time_step_.set_fraction(fraction);
        prepare();
        return apply_time_step();
    }
    double dt() const { return time_step_.dt(); }
    const TimeStepReport& time_step_report() const { return time_step_.report(); }

    // ---- running -------------------------------------------------------------------------
    void step() {
        if (!(dt() > 0.0)) throw InvalidArgument("Model::step: no time step set (call set_time_step or use_critical_fraction)");
        prepare();  // particles, bonds or walls added since the time step was set: check it again
        threads_.run([&](int t) { step_on(t); });
        for (auto& w : walls_) w.point += w.velocity * dt();
        time_ += dt();
        ++step_;
    }
    void run(std::int64_t steps) { for (std::int64_t s = 0; s < steps; ++s) step(); }
    // Forces of the current configuration, for measuring: incremental laws advance by a
    // zero increment, so calling this never changes the pairs' history.
    void compute_forces() {
        prepare();
        zero_forces(particles_);
        scatter_all(0.0);
        apply_walls();
    }

    double time() const { return time_; }
    std::int64_t step_count() const { return step_; }
    const Events& events() const { return events_; }
    Events& events() { return events_; }

    // Force on j of pair k of Law, as it stands now (evaluated on a copy of the state).
    template <class Law>
    PairResult<D> pair_force(std::size_t k) const { return evaluate_pair(pair_set<Law>(), kinematics(), k); }
    PairGeometry<D> geometry(std::uint32_t i, std::uint32_t j) const { return kinematics().geometry(i, j, dt()); }
    Kinematics kinematics() const { return kinematics_of(particles_); }
    // Contact pairs computed in their bond's pass (engine/pair_links.hpp), for tests and benches.
    std::size_t linked_contacts() {
        prepare();
        return std::apply([&](auto&... s) {
            links_.refresh(s...);
            return links_.linked_count(s...);
        }, pairs_);
    }

    // Rebuild neighbour and wall lists now (after moving particles by hand, say).
    void rebuild() {
        crackle::check_masses(particles_);  // set by hand, maybe
        rebuild_trigger_.mark(particles_.position);
        if constexpr (has_contacts) rebuild_contacts(pair_set<ContactLaw>(), neighbour_, candidates_, particles_, pairs_);
        const double skin = neighbour_.skin(particles_.radius);
        for (auto& w : walls_) update_wall_candidates(w, particles_.position, particles_.radius, skin);
        for_each_pair_set([](auto& set) { set.compact_if_sparse(); });
        if (dirty_) for_each_pair_set([](const auto& set) { reject_duplicate_bonds(set); });
        dirty_ = false;
    }

    // ---- checkpoints (io/checkpoint.hpp; what is written and why: engine/model_state.hpp) ----
    template <class Out>
    void save_state(Out& out) const {
        write_model_header(out, composition(), size());
        save_parts(out, particles_, pairs_, walls_, events_, time_step_, rebuild_trigger_, time_, step_, dirty_);
    }
    template <class In>
    void restore_state(In& in) {
        const std::size_t n = size();
        read_model_header(in, composition(), n);
        restore_parts(in, particles_, pairs_, walls_, events_, time_step_, rebuild_trigger_, time_, step_, dirty_);
        if (particles_.size() != n) throw InvalidArgument(fmt::format("{}: particle fields do not match", in.source()));
    }
    static std::string composition() { return composition_name<D, has_rotation, L...>(); }

    // Memory held by particles and pairs, for the benchmark report.
    std::size_t bytes_per_particle() const { return Particles::bytes_per_particle(); }
    std::size_t bytes_per_pair_of_each_law() const {
        std::size_t b = 0;
        for_each_pair_set([&](const auto& s) { b = std::max(b, s.bytes_per_pair()); });
        return b;
    }

private:
    template <class Law>
    static constexpr std::size_t index_of() { return LawList::template index_of<Law>(); }
    template <class Law>
    static PairSet<Law, D> make_set(Law l) {
        PairSet<Law, D> s;
        s.law = std::move(l);
        return s;
    }
    PairContext context(std::uint32_t i, std::uint32_t j, double d) const {
        return {particles_.radius[i], particles_.radius[j], d, particles_.phase[i], particles_.phase[j]};
    }
    template <class Law>
    std::size_t add_bond(std::uint32_t i, std::uint32_t j, const typename Law::Params& p, double d) {
        static_assert(BondLaw<Law, D>, "bond<Law>: Law's pairs come from contacts, not from explicit bonds");
        auto& set = pair_set<Law>();
        set.add(std::min(i, j), std::max(i, j), p, {}, d);
        dirty_ = true;
        return set.size() - 1;
    }

    bool tracking() const { return has_contacts || !walls_.empty(); }

    void prepare() {
        if (!dirty_) return;
        rebuild();
        if (time_step_.is_set()) apply_time_step();
    }
    ParticleStiffness stiffness() const { return particle_stiffness(size(), particles_.radius, walls_, pairs_); }
    TimeStepReport apply_time_step() { return time_step_.apply(particles_, stiffness()); }

    double max_displacement2(std::size_t begin, std::size_t end) const {
        return rebuild_trigger_.max_displacement2(particles_.position, begin, end);
    }
    void rebuild_if_needed(double md2) {
        if (!RebuildTrigger<D>::needed(md2, neighbour_.skin(particles_.radius), has_contacts, walls_)) return;
        rebuild();
        apply_time_step();
    }

    void scatter_all(double dt) {
        const auto kin = kinematics();
        std::apply([&](auto&... s) { links_.refresh(s...); }, pairs_);
        [&]<std::size_t... I>(std::index_sequence<I...>) {
            (scatter_pair_forces(std::get<I>(pairs_), kin, dt, particles_.force.data(), torque_data(particles_),
                                 [&](std::size_t k, PairOutcome o) { on_outcome(std::get<I>(pairs_), k, o); },
                                 link_hook<I>()),
             ...);
        }(std::index_sequence_for<L...>{});
    }
    // Law I's pass hook: a bonded pair's contact computed in its bond's pass (engine/pair_links.hpp).
    template <std::size_t I>
    auto link_hook() {
        return std::apply([&](auto&... s) { return links_.template hook<I>(s...); }, pairs_);
    }
    template <class Set>
    void on_outcome(Set& set, std::size_t k, PairOutcome o) {
        using Law = std::remove_cvref_t<decltype(set.law)>;
        record_outcome(events_, set, k, o, particles_, dt(), step_, time_, static_cast<std::uint8_t>(index_of<Law>()));
        if constexpr (has_contacts && LeavesBondedContacts<ContactLaw>)
            if (removes_pair(o) && pair_set<ContactLaw>().law.leaves_any_bonded())
                dirty_ = true;  // the broken bond's contact takes over at the next step's rebuild
    }
    void apply_walls() {
        for (auto& w : walls_) apply_wall_contact(w, particles_.position, particles_.radius, particles_.force, step_);
    }
    void integrate_range(std::size_t begin, std::size_t end, std::int64_t& first_bad) {
        const auto r = integrator_.advance(particles_, dt(), begin, end);
        if (r >= 0) first_bad = std::min(first_bad, r);
    }

    void step_on(int threads) {
        if (threads > 1) step_threaded(threads);
        else step_serial();
    }
    void step_serial() {
        if (tracking()) rebuild_if_needed(max_displacement2(0, size()));
        zero_forces(particles_);
        scatter_all(dt());
        apply_walls();
        std::int64_t bad = std::numeric_limits<std::int64_t>::max();
        integrate_range(0, size(), bad);
        if (bad != std::numeric_limits<std::int64_t>::max()) throw_instability(particles_, step_, bad, dt());
    }

    // The whole step in one parallel region (engine/step_region.hpp).
    void step_threaded(int threads) {
        const std::size_t n = size();
        if (pending_.size() < static_cast<std::size_t>(threads)) pending_.resize(static_cast<std::size_t>(threads));
        const auto bad = run_step_region(
            threads, n, [&](std::size_t b, std::size_t e) { return tracking() ? max_displacement2(b, e) : 0.0; },
            [&](double md2) {
                if (tracking()) rebuild_if_needed(md2);
                std::apply([&](auto&... s) { links_.refresh(s...); }, pairs_);
                prepare_gather(pairs_, links_, n);
            },
            [&](int tid) {
                compute_all_pair_slots(pairs_, kinematics(), dt(), pending_[static_cast<std::size_t>(tid)],
                                       [&](auto I) { return link_hook<decltype(I)::value>(); });
            },
            [&] {
                std::apply([&](const auto&... s) {
                    gather_pair_forces<has_rotation>(n, particles_.force.data(), torque_data(particles_), s...);
                }, pairs_);
            },
            [&] {
                hand_over_pending(pending_, pairs_, [&](auto& set, std::size_t k, PairOutcome o) { on_outcome(set, k, o); });
                apply_walls();
            },
            [&](std::size_t b, std::size_t e) {
                std::int64_t first = std::numeric_limits<std::int64_t>::max();
                integrate_range(b, e, first);
                return first == std::numeric_limits<std::int64_t>::max() ? std::int64_t{-1} : first;
            });
        if (bad >= 0) throw_instability(particles_, step_, bad, dt());
    }
    Particles particles_;
    std::tuple<PairSet<L, D>...> pairs_;
    IntegratorP integrator_{};
    [[no_unique_address]] Neighbour neighbour_{};
    std::vector<Wall<D>> walls_;
    [[no_unique_address]] Events events_;
    RebuildTrigger<D> rebuild_trigger_;
    std::vector<IndexPair> candidates_;
    TimeStepControl<Particles> time_step_;
    std::vector<std::vector<PendingOutcome>> pending_;  // per thread, threaded step only
    PairLinks<D, L...> links_;
    double time_ = 0.0;
    std::int64_t step_ = 0;
    StepThreads threads_;
    bool dirty_ = true;
};

}  // namespace crackle
