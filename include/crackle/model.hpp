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
// Pair forces reach particles in a fixed order (pair order within each law, laws in
// composition order), so results are bit-identical for any thread count: one thread
// scatters as it goes; several threads compute into per-pair slots and each particle
// gathers its own pairs in that same order.
#include "crackle/boundary/wall.hpp"
#include "crackle/events.hpp"
#include "crackle/integrate/leapfrog.hpp"
#include "crackle/law/concepts.hpp"
#include "crackle/model_parts.hpp"
#include "crackle/neighbour/cell_list.hpp"
#include "crackle/pair_set.hpp"
#include "crackle/storage/concepts.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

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

    Model() = default;
    // The laws, with their materials, in the order of Laws<...>.
    explicit Model(L... laws) : pairs_(make_set(std::move(laws))...) {}

    IntegratorP& integrator() { return integrator_; }
    Neighbour& neighbour_search() { return neighbour_; }

    // ---- building a scene ------------------------------------------------------------
    std::uint32_t add_particle(const ParticleSpec<D>& s) {
        for (const auto& w : walls_)
            if (w.signed_distance(s.position) < 0.0)
                throw InvalidArgument(fmt::format("add_particle: position ({}) lies behind wall '{}' (signed distance {} m)",
                                                  fmt::join(s.position.data(), s.position.data() + D, ", "), w.name,
                                                  w.signed_distance(s.position)));
        dirty_ = true;
        const auto id = particles_.add(s);
        if (!nominal_mass_.empty()) nominal_mass_.push_back(particles_.mass[id]);  // density scaling on: keep sizes equal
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
    template <class Law>
    std::size_t bond(std::uint32_t i, std::uint32_t j) {
        auto& set = pair_set<Law>();
        const double d = checked_distance(i, j);
        return bond<Law>(i, j, set.law.make_params(PairContext{particles_.radius[i], particles_.radius[j], d,
                                                               particles_.phase[i], particles_.phase[j]}));
    }
    template <class Law>
    std::size_t bond(std::uint32_t i, std::uint32_t j, const typename Law::Params& p) {
        static_assert(BondLaw<Law, D>, "bond<Law>: Law's pairs come from contacts, not from explicit bonds");
        checked_distance(i, j);
        auto& set = pair_set<Law>();
        set.add(std::min(i, j), std::max(i, j), p);
        dirty_ = true;
        return set.size() - 1;
    }

    std::size_t add_wall(Wall<D> w) {
        for (std::size_t i = 0; i < size(); ++i)
            if (w.signed_distance(particles_.position[i]) < 0.0)
                throw InvalidArgument(fmt::format("wall '{}': particle {} lies behind it (signed distance {} m)",
                                                  w.name, i, w.signed_distance(particles_.position[i])));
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

    void set_threads(int n) {
        if (n < 1) throw_invalid("threads", n, "must be >= 1");
        threads_ = n;
    }
    int threads() const { return threads_; }

    // ---- time step ----------------------------------------------------------------------
    // Eq 27 over every particle and every stiffness acting on it (bonds, contact
    // candidates, walls): dt_crit = min_i min(sqrt(m_i / k_tran,i), sqrt(I_i / k_rot,i)).
    CriticalStep critical_time_step() {
        prepare();
        return critical_step_from(nominal_masses_or_current());
    }

    // Use a fixed dt. It must not exceed safety x critical, unless density scaling is on,
    // in which case masses of the particles that limit the step are scaled up to fit.
    TimeStepReport set_time_step(double dt, TimeStepOptions opt = {}) {
        require_positive("time step dt", dt);
        require_in_range("time step safety factor", opt.safety, 1e-6, 1.0);
        dt_ = dt;
        step_options_ = opt;
        fraction_of_critical_ = 0.0;
        prepare();
        return apply_time_step();
    }
    // Use dt = fraction x critical, recomputed whenever the pairs change.
    TimeStepReport use_critical_fraction(double fraction) {
        require_in_range("fraction of the critical time step", fraction, 1e-6, 1.0);
        fraction_of_critical_ = fraction;
        step_options_ = {1.0, false};
        prepare();
        return apply_time_step();
    }
    double dt() const { return dt_; }
    const TimeStepReport& time_step_report() const { return report_; }

    // ---- running -------------------------------------------------------------------------
    void step() {
        if (!(dt_ > 0.0)) throw InvalidArgument("Model::step: no time step set (call set_time_step or use_critical_fraction)");
        prepare();  // particles, bonds or walls added since the time step was set: check it again
        if (tracking() && needs_rebuild()) {
            rebuild();
            apply_time_step();
        }
        compute_forces_over(dt_);
        integrate();
        for (auto& w : walls_) w.point += w.velocity * dt_;
        time_ += dt_;
        ++step_;
    }
    void run(std::int64_t steps) {
        for (std::int64_t s = 0; s < steps; ++s) step();
    }
    // Forces of the current configuration, for measuring: incremental laws advance by a
    // zero increment, so calling this never changes the pairs' history.
    void compute_forces() {
        prepare();
        compute_forces_over(0.0);
    }

    double time() const { return time_; }
    std::int64_t step_count() const { return step_; }
    const Events& events() const { return events_; }
    Events& events() { return events_; }

    // Force on j of pair k of Law, as it stands now (evaluated on a copy of the state).
    template <class Law>
    PairResult<D> pair_force(std::size_t k) const {
        const auto& set = pair_set<Law>();
        auto s = set.state[k];
        auto g = geometry(set.first[k], set.second[k]);
        g.dt = 0.0;
        auto r = set.law.template compute<D>(g, set.params[k], s);
        if (set.removed[k] || removes_pair(r.outcome)) return {};
        return r;
    }
    PairGeometry<D> geometry(std::uint32_t i, std::uint32_t j) const { return kinematics().geometry(i, j, dt_); }

    // Raw views of the fields pair geometry reads. The hot loops take one before they
    // start: through Eigen's packet stores (which may alias anything) the compiler would
    // otherwise reload every vector's data pointer for every pair.
    struct Kinematics {
        const Vec<D>* __restrict x;
        const Vec<D>* __restrict v;
        const double* __restrict r;
        const Spin<D>* __restrict w;

        PairGeometry<D> geometry(std::uint32_t i, std::uint32_t j, double dt) const {
            PairGeometry<D> g;
            const Vec<D> dx = x[j] - x[i];
            const double d2 = dx.squaredNorm();
            if (d2 > 0.0) {
                const double inv = 1.0 / std::sqrt(d2);
                g.distance = d2 * inv;
                g.normal = dx * inv;
            } else {
                g.distance = 0.0;
                g.normal = Vec<D>::UnitX();
            }
            g.radius_i = r[i];
            g.radius_j = r[j];
            g.gap = g.distance - g.radius_i - g.radius_j;
            g.relative_velocity = v[j] - v[i];
            if constexpr (has_rotation) {
                const double li = g.radius_i + 0.5 * g.gap, lj = g.radius_j + 0.5 * g.gap;
                g.relative_velocity += spin_velocity(w[j], (-lj * g.normal).eval()) -
                                       spin_velocity(w[i], (li * g.normal).eval());
                g.relative_spin = w[j] - w[i];
            } else {
                g.relative_spin = zero_spin<D>();
            }
            g.dt = dt;
            return g;
        }
    };
    Kinematics kinematics() const {
        const Spin<D>* w = nullptr;
        if constexpr (has_rotation) w = particles_.spin.data();
        return {particles_.position.data(), particles_.velocity.data(), particles_.radius.data(), w};
    }

    // Rebuild neighbour and wall lists now (after moving particles by hand, say).
    void rebuild() {
        const auto& x = particles_.position;
        reference_position_ = x;
        if constexpr (has_contacts) rebuild_contacts();
        const double skin = neighbour_.skin(particles_.radius);
        for (auto& w : walls_) {
            w.candidates.clear();
            for (std::uint32_t i = 0; i < size(); ++i)
                if (w.signed_distance(x[i]) - particles_.radius[i] < skin) w.candidates.push_back(i);
            w.point_at_rebuild = w.point;
        }
        for_each_pair_set([&](auto& set) {
            if (set.removed_count() * 8 > set.size()) set.compact();
        });
        if (dirty_) reject_duplicate_bonds();
        dirty_ = false;
    }

    // Memory held by particles and pairs, for the benchmark report.
    std::size_t bytes_per_particle() const { return Particles::bytes_per_particle(); }
    std::size_t bytes_per_pair_of_each_law() const {
        std::size_t b = 0;
        for_each_pair_set([&](const auto& s) { b = std::max(b, s.bytes_per_pair()); });
        return b;
    }

private:
    template <class Law>
    static constexpr std::size_t index_of() {
        static_assert((std::is_same_v<Law, L> || ...), "this law is not part of the composition's Laws<...>");
        std::size_t i = 0, found = 0;
        ((std::is_same_v<Law, L> ? (found = i, ++i) : ++i), ...);
        return found;
    }
    template <class Law>
    static PairSet<Law, D> make_set(Law l) {
        PairSet<Law, D> s;
        s.law = std::move(l);
        return s;
    }

    double checked_distance(std::uint32_t i, std::uint32_t j) const {
        if (i >= size() || j >= size() || i == j)
            throw InvalidArgument(fmt::format("bond: invalid particle pair ({}, {}) of {} particles", i, j, size()));
        const double d = (particles_.position[j] - particles_.position[i]).norm();
        if (!(d > 0.0)) throw InvalidArgument(fmt::format("bond: particles {} and {} coincide", i, j));
        return d;
    }

    bool tracking() const { return has_contacts || !walls_.empty(); }

    // Two bonds of one law on the same pair would silently double its stiffness.
    void reject_duplicate_bonds() const {
        for_each_pair_set([&](const auto& set) {
            using Law = std::remove_cvref_t<decltype(set.law)>;
            if constexpr (Law::source == PairSource::bonds) {
                std::vector<std::uint64_t> keys;
                keys.reserve(set.size());
                for (std::size_t k = 0; k < set.size(); ++k)
                    if (!set.removed[k]) keys.push_back((std::uint64_t{set.first[k]} << 32) | set.second[k]);
                std::sort(keys.begin(), keys.end());
                const auto dup = std::adjacent_find(keys.begin(), keys.end());
                if (dup != keys.end())
                    throw InvalidArgument(fmt::format("bond<{}>: particles {} and {} are bonded twice", Law::name,
                                                      *dup >> 32, *dup & 0xffffffffu));
            }
        });
    }

    void prepare() {
        if (!dirty_) return;
        rebuild();
        if (dt_ > 0.0 || fraction_of_critical_ > 0.0) apply_time_step();
    }

    void compute_forces_over(double dt) {
        zero_forces();
        if (threads_ > 1) compute_threaded(dt, std::index_sequence_for<L...>{});
        else (compute_serial<L>(dt), ...);
        apply_walls();
    }

    bool needs_rebuild() const {
        const double skin = neighbour_.skin(particles_.radius);
        double md2 = 0.0;
        const auto& x = particles_.position;
        for (std::size_t i = 0; i < x.size(); ++i) md2 = std::max(md2, (x[i] - reference_position_[i]).squaredNorm());
        const double md = std::sqrt(md2);
        double mw = 0.0;
        for (const auto& w : walls_) mw = std::max(mw, std::abs((w.point - w.point_at_rebuild).dot(w.normal)));
        return (has_contacts && 2.0 * md > skin) || (!walls_.empty() && md + mw > skin);
    }

    void rebuild_contacts();
    void zero_forces();
    template <class Law>
    void compute_serial(double dt);
    template <std::size_t... I>
    void compute_threaded(double dt, std::index_sequence<I...>);
    template <class Law>
    void compute_slots(PairSet<Law, D>& set, double dt);
    void gather_threaded();
    template <class Law>
    void record_event(const PairSet<Law, D>& set, std::size_t k, PairOutcome o);
    template <class Law>
    void on_outcome(PairSet<Law, D>& set, std::size_t k, PairOutcome o);
    void apply_walls();
    void integrate();
    std::vector<double> nominal_masses_or_current() const;
    std::vector<double> particle_critical_steps(const std::vector<double>& masses) const;
    CriticalStep critical_step_from(const std::vector<double>& masses) const;
    TimeStepReport apply_time_step();

    Particles particles_;
    std::tuple<PairSet<L, D>...> pairs_;
    IntegratorP integrator_{};
    [[no_unique_address]] Neighbour neighbour_{};
    std::vector<Wall<D>> walls_;
    [[no_unique_address]] Events events_;
    std::vector<Vec<D>> reference_position_;
    std::vector<IndexPair> candidates_;
    std::vector<double> nominal_mass_;  // before density scaling; empty when unscaled
    double dt_ = 0.0;
    double fraction_of_critical_ = 0.0;
    TimeStepOptions step_options_{};
    TimeStepReport report_{};
    double time_ = 0.0;
    std::int64_t step_ = 0;
    int threads_ = 1;
    bool dirty_ = true;
};

}  // namespace crackle

#include "crackle/model_step.hpp"
#include "crackle/model_rebuild.hpp"
