// Throughput of the three-law RVE composition (contact + parallel bond + softening interface):
// RVE #seed of the paper's 63 um from the shipped materials, compressed slowly by its top wall,
// at dt = dt_factor x critical (density scaling above 0.8 x critical, as experiment::TransverseTest).
//
//   rve_throughput [--size-um 63] [--seed 1] [--steps 1000] [--repeat 5] [--threads 1,N (N: all cores)] [--dt-factor 2]
//                  [--strain 1e-4]
//
// Prints, as medians of the repeats (threads interleaved within each repeat, so ratios come from
// the same minutes): M particle-steps/s and steps/s per thread count; per-phase critical steps
// (Eq 27 per particle: who sets dt, and the mass factors dt_factor asks of each phase); and the
// time per phase of one thread's step (Verlet check, rebuild, each law's pair loop, walls,
// integrate), from timers around a copy of Model::step_serial written out here with the engine's
// own free functions (the library has no timers).
//
// The packing (radius expansion, the slow part) is cached next to this executable as
// rve_packing_<size>um_seed<k>.csv (packing_io, exact round trip); bonding is redone each run.
#include "crackle/engine/threads.hpp"
#ifndef CRACKLE_BENCH_BASELINE
#include "crackle/engine/pair_links.hpp"
#include "crackle/engine/wait_policy_start.hpp"
#endif
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/rve.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace crackle;
using Clock = std::chrono::steady_clock;
using M = specimen::RveModel;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

specimen::Packing cached_packing(const specimen::RveSpec& spec, const std::filesystem::path& file) {
    if (std::filesystem::exists(file)) return specimen::read_packing_csv(file);
    specimen::PackingSpec ps = spec.packing;
    ps.width = ps.height = spec.box;
    ps.seed = spec.seed;
    auto p = specimen::pack_radius_expansion(ps);
    specimen::write_packing_csv(file, p, {{"made_by", "bench/rve_throughput (cache)"}});
    return p;
}

// The top wall (normal -y) moves down so that `strain` accumulates over `steps` steps.
void load_top_wall(M& m, double strain, std::int64_t steps, double box) {
    for (std::size_t k = 0; k < m.walls().size(); ++k)
        if (m.walls()[k].normal.y() < -0.5) m.wall(k).velocity = Vec<2>(0.0, -strain * box / (m.dt() * steps));
}

// ---- per-phase critical steps ---------------------------------------------------------------
struct GroupStep {
    double min = INFINITY, median = INFINITY;
};
struct PhaseStep {
    GroupStep matrix, fibre, interface, wall;  // particles of each group (a particle may be in two)
};

// dt_c per particle (unscaled masses), grouped: matrix, fibre, particles with an interface pair,
// particles touching a wall (candidates).
PhaseStep phase_steps(M& m) {
    const auto& p = m.particles();
    ParticleStiffness k(p.size());
    m.for_each_pair_set([&](const auto& set) { add_pair_stiffness(set, p.radius, k); });
    std::vector<std::uint8_t> at_wall(p.size(), 0), at_interface(p.size(), 0);
    for (const auto& w : m.walls())
        for (const auto i : w.candidates) k.translational[i] += w.stiffness, at_wall[i] = 1;
    const auto t = TimeStepControl<M::Particles>::particle_steps(p, p.mass, k);
    const auto& ifs = m.pair_set<law::SofteningInterface>();
    for (std::size_t q = 0; q < ifs.size(); ++q) at_interface[ifs.first[q]] = at_interface[ifs.second[q]] = 1;
    std::vector<double> matrix, fibre, interface, wall;
    for (std::size_t i = 0; i < p.size(); ++i) {
        (p.phase[i] == specimen::fibre_phase ? fibre : matrix).push_back(t[i]);
        if (at_interface[i]) interface.push_back(t[i]);
        if (at_wall[i]) wall.push_back(t[i]);
    }
    auto group = [](const std::vector<double>& v) {
        return v.empty() ? GroupStep{} : GroupStep{*std::min_element(v.begin(), v.end()), median(v)};
    };
    return {group(matrix), group(fibre), group(interface), group(wall)};
}

// ---- the timed step, written out ----------------------------------------------------------
enum Phase { verlet, rebuild, contact, bond, interface, walls, integrate, phase_count };
constexpr std::array<const char*, phase_count> phase_names{"Verlet check", "rebuild + dt re-check", "contact pairs",
                                                           "parallel bonds", "interface pairs", "walls", "integrate"};

struct Timed {
    std::array<double, phase_count> seconds{};
    std::int64_t rebuilds = 0, outcomes = 0;
};

// Model::step_serial with a timer per phase; the same calls in the same order (same results).
// fused (as Model::step): a bonded pair's contact is computed in its bond's pass (engine/
// pair_links.hpp), so its time counts in the bonds' and the interface's rows; fused = false:
// each law in its own pass, the order of force accumulation before pair links, to compare with.
// Not inlined, so a profiler can collect it alone (callgrind --toggle-collect=*timed_run*).
[[gnu::noinline]] Timed timed_run(M& m, std::int64_t steps, TimeStepOptions opt, bool fused = true) {
    Timed r;
    auto& p = m.particles();
    std::vector<Vec<2>> reference = p.position;
    const double dt = m.dt();
    auto lap = [&](Phase ph, Clock::time_point& t0) {
        const auto t1 = Clock::now();
        r.seconds[ph] += std::chrono::duration<double>(t1 - t0).count();
        t0 = t1;
    };
#ifndef CRACKLE_BENCH_BASELINE
    PairLinks<2, law::LinearContact, law::ParallelBond, law::SofteningInterface> links;
#else
    (void)fused;
#endif
    for (std::int64_t s = 0; s < steps; ++s) {
        auto t0 = Clock::now();
        double md2 = 0.0;
        for (std::size_t i = 0; i < p.size(); ++i) md2 = std::max(md2, (p.position[i] - reference[i]).squaredNorm());
        const bool needed = RebuildTrigger<2>::needed(md2, m.neighbour_search().skin(p.radius), true, m.walls());
        lap(verlet, t0);
        if (needed) {
            m.rebuild();
            m.set_time_step(dt, opt);
            reference = p.position;
            ++r.rebuilds;
        }
        lap(rebuild, t0);
        zero_forces(p);
        const auto kin = m.kinematics();
        auto& c = m.pair_set<law::LinearContact>();
        auto& b = m.pair_set<law::ParallelBond>();
        auto& f = m.pair_set<law::SofteningInterface>();
        auto pass = [&](auto& set, std::uint8_t law_index, const auto&... hook) {
            scatter_pair_forces(set, kin, dt, p.force.data(), p.torque.data(), [&](std::size_t k, PairOutcome o) {
                record_outcome(m.events(), set, k, o, p, dt, m.step_count(), m.time(), law_index);
                ++r.outcomes;
            }, hook...);
            lap(static_cast<Phase>(contact + law_index), t0);
        };
#ifndef CRACKLE_BENCH_BASELINE
        if (fused) {
            links.refresh(c, b, f);
            pass(c, 0, links.hook<0>(c, b, f));
            pass(b, 1, links.hook<1>(c, b, f));
            pass(f, 2, links.hook<2>(c, b, f));
        } else
#endif
        {
            pass(c, 0);
            pass(b, 1);
            pass(f, 2);
        }
        for (std::size_t k = 0; k < m.walls().size(); ++k)
            apply_wall_contact(m.wall(k), p.position, p.radius, p.force, m.step_count());
        lap(walls, t0);
        if (m.integrator().advance(p, dt, 0, p.size()) >= 0) throw InvalidArgument("rve_throughput: unstable");
        for (std::size_t k = 0; k < m.walls().size(); ++k) m.wall(k).point += m.wall(k).velocity * dt;
        lap(integrate, t0);
    }
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"crackle rve_throughput: steps/s of the three-law RVE composition"};
    double size_um = 63.0, dt_factor = 2.0, strain = 1e-4;
    std::uint64_t seed = 1;
    std::int64_t steps = 1000;
    int repeat = 5;
    std::vector<int> threads{1, std::max(2, crackle::default_threads())};
    bool compare = true, spatial_order = false;
    app.add_option("--size-um", size_um, "RVE side (um)")->check(CLI::Range(15.0, 200.0))->capture_default_str();
    app.add_option("--seed", seed, "RVE number")->capture_default_str();
    app.add_option("--steps", steps, "timed steps per run")->check(CLI::PositiveNumber)->capture_default_str();
    app.add_option("--repeat", repeat, "repeats (medians are printed)")->check(CLI::PositiveNumber)->capture_default_str();
    app.add_option("--threads", threads, "thread counts, interleaved")->delimiter(',')->check(CLI::Range(1, 64));
    app.add_option("--dt-factor", dt_factor, "dt / critical step (density scaling above 0.8)")
        ->check(CLI::Range(1e-3, 10.0))->capture_default_str();
    app.add_flag("!--no-compare", compare, "skip Model::step against separate passes (for a profiler: one timed_run)");
    app.add_flag("--spatial-order", spatial_order, "renumber the packing along a space-filling curve (RveSpec::spatial_order)");
    app.add_option("--strain", strain, "compression of the top wall over each run's steps")
        ->check(CLI::Range(0.0, 0.05))->capture_default_str();
    CLI11_PARSE(app, argc, argv);
#ifndef CRACKLE_BENCH_BASELINE
    crackle::ensure_wait_policy(*std::max_element(threads.begin(), threads.end()));
#endif
    try {
        specimen::RveSpec spec;
        spec.box = size_um * 1e-6;
        spec.seed = seed;
        specimen::with_materials(spec, specimen::shipped_rve_materials());
        spec.spatial_order = spatial_order;
        const auto cache = std::filesystem::absolute(argv[0]).parent_path() /
                           fmt::format("rve_packing_{:g}um_seed{}.csv", size_um, seed);
        auto t0 = Clock::now();
        const bool cached = std::filesystem::exists(cache);
        auto packing = cached_packing(spec, cache);
        const double pack_s = seconds_since(t0);
        t0 = Clock::now();
        specimen::Rve rve = specimen::make_rve(spec, std::move(packing));
        const double bond_s = seconds_since(t0);
        M& base = rve.model;
        const PhaseStep before = phase_steps(base);
        const double crit = base.critical_time_step().dt;
        const TimeStepOptions opt{0.8, true};
        const auto ts = base.set_time_step(dt_factor * crit, opt);
        load_top_wall(base, strain, steps, spec.box);
        // Largest mass factor each group needs at this dt (what scale_masses gives its limiting particle).
        const double target = base.dt() / opt.safety;
        auto factor = [&](double t) { return t < target ? (target / t) * (target / t) : 1.0; };
        const auto& n = rve.counts;
        fmt::print("crackle rve_throughput: RVE #{} of {:g} um: {} particles ({} fibre), {} matrix + {} fibre bonds, "
                   "{} interface pairs; particles in {} order\n", seed, size_um, n.particles, n.fibre_particles,
                   n.matrix_bonds, n.fibre_bonds, n.interface_pairs, spatial_order ? "space-filling-curve" : "placement");
        const auto& contacts = base.pair_set<law::LinearContact>();
        std::size_t touching = 0;
        for (std::size_t k = 0; k < contacts.size(); ++k)
            touching += base.geometry(contacts.first[k], contacts.second[k]).gap < 0.0;
        fmt::print("  {} contact pairs, {} of them touching\n", contacts.active_count(), touching);
#ifndef CRACKLE_BENCH_BASELINE
        fmt::print("  {} contacts computed in their bond's pass (engine/pair_links.hpp)\n", base.linked_contacts());
        fmt::print("  wait policy {} (chosen from the load at start unless OMP_WAIT_POLICY or GOMP_SPINCOUNT is "
                   "set; engine/wait_policy_start.hpp)\n", crackle::wait_policy_in_effect());
#endif
        fmt::print("  built in {:.1f} s (packing {} {:.1f} s, bonding {:.1f} s)\n", pack_s + bond_s,
                   cached ? "read from cache" : "made and cached", pack_s, bond_s);
        fmt::print("  critical step {:.4g} s; dt = {:g} x critical = {:.4g} s, density scaling: {} particles, "
                   "mass factor mean {:.3f}, max {:.3f}\n", crit, dt_factor, ts.dt, ts.scaled_particles,
                   ts.mean_mass_factor, ts.max_mass_factor);
        fmt::print("  dt_c per group (Eq 27, true masses; smallest / median) and the largest mass factor dt asks:\n");
        for (const auto& [name, g] : {std::pair{"matrix", before.matrix}, std::pair{"fibre", before.fibre},
                                      std::pair{"interface particles", before.interface},
                                      std::pair{"wall particles", before.wall}})
            fmt::print("    {:20s} {:.4g} s / {:.4g} s, mass factor {:.3f}\n", name, g.min, g.median, factor(g.min));

        // Whole steps through Model::step, thread counts interleaved within each repeat.
        std::vector<std::vector<double>> sec(threads.size());
        std::vector<double> check(threads.size());
        for (int rep = 0; rep < repeat; ++rep)
            for (std::size_t t = 0; t < threads.size(); ++t) {
                M m = base;
                m.set_threads(threads[t]);
                m.step();  // untimed: slots, CSR
                const auto t1 = Clock::now();
                m.run(steps);
                sec[t].push_back(seconds_since(t1));
                double y = 0.0;
                for (const auto& x : m.particles().position) y += x.y();
                check[t] = y;
            }
        const double ps = static_cast<double>(n.particles) * static_cast<double>(steps);
        fmt::print("  Model::step, {} steps x {} repeats, medians:\n", steps, repeat);
        for (std::size_t t = 0; t < threads.size(); ++t) {
            const double med = median(sec[t]);
            fmt::print("    {} thread(s): {:7.1f} steps/s, {:6.2f} M particle-steps/s ({:.3f} x 1st){}\n", threads[t],
                       steps / med, ps / med * 1e-6, median(sec[0]) / med,
                       check[t] == check[0] ? "" : "  RESULTS DIFFER from the first thread count");
        }

        // Sum of the particles' y at the end: equal bits before and after an engine change.
        fmt::print("  check: sum of y at the end {:.17g} m\n", check[0]);
        if (compare) {
            // Model::step against the timed copy with each law in its own pass (the order of
            // force accumulation before pair links): the same to rounding.
            M a = base, u = base;
            a.run(steps + 1);
            u.step();
            timed_run(u, steps, opt, false);
            double dx = 0.0, x = 0.0, df = 0.0, f = 0.0;
            for (std::size_t i = 0; i < a.size(); ++i) {
                dx = std::max(dx, (a.particles().position[i] - u.particles().position[i]).norm());
                x = std::max(x, u.particles().position[i].norm());
                df = std::max(df, (a.particles().force[i] - u.particles().force[i]).norm());
                f = std::max(f, u.particles().force[i].norm());
            }
            fmt::print("  Model::step against separate passes after {} steps: max |dx| / max |x| = {:.3g}, "
                       "max |df| / max |f| = {:.3g}, events {} and {}\n", steps + 1, dx / x, df / f,
                       a.events().size(), u.events().size());
        }

        // Breakdown: one thread, phases timed.
        std::vector<std::array<double, phase_count>> phase_s;
        std::vector<double> total_s;
        Timed last;
        for (int rep = 0; rep < repeat; ++rep) {
            M m = base;
            m.step();
            last = timed_run(m, steps, opt);
            phase_s.push_back(last.seconds);
            double tot = 0.0;
            for (double s : last.seconds) tot += s;
            total_s.push_back(tot);
        }
        const double tot = median(total_s);
        fmt::print("  phases, 1 thread (timed copy of the serial step; {:.1f} steps/s; {} rebuilds, {} pair outcomes "
                   "per run):\n", steps / tot, last.rebuilds, last.outcomes);
        for (int ph = 0; ph < phase_count; ++ph) {
            std::vector<double> v;
            for (const auto& a : phase_s) v.push_back(a[static_cast<std::size_t>(ph)]);
            const double med = median(v);
            fmt::print("    {:22s} {:8.2f} us/step  {:5.1f} %\n", phase_names[static_cast<std::size_t>(ph)],
                       med / steps * 1e6, 100.0 * med / tot);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rve_throughput: %s\n", e.what());
        return 1;
    }
    return 0;
}
