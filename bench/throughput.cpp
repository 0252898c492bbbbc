// Throughput of the standard scene: particle-steps and bond-steps per second.
//
//   throughput [--threads N] [--steps S] [--composition all|full|reduced] [--repeat K] [--json]
//              [--thread-use fixed|fastest]
//
// `all` (the default) runs the bare kernel (bare_kernel.hpp), the reduced and the full
// composition on one thread, then both on --threads (default: all cores), in turn within each
// repeat, so their ratios and speed-ups come from the same minutes.
//
// Scene (bench/standard_scene.hpp): 128 x 128 bonded hexagonal lattice, discs of 0.25 um,
// parallel bonds for E = 4 GPa, ks = kn/5, bottom row fixed, top row driven at 5 mm/s,
// local damping, dt = 0.5 x the computed critical step. Each repeat builds the scene
// afresh, takes one untimed step (first-step set-up: CSR, result slots) and times `steps`.
#include "bare_kernel.hpp"
#include "crackle/engine/thread_governor.hpp"
#include "crackle/engine/threads.hpp"
#include "crackle/engine/wait_policy_start.hpp"
#include "standard_scene.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace crackle;

struct Options {
    int threads = crackle::default_threads();
    std::int64_t steps = 10000;
    int nx = 128, ny = 128;
    std::string composition = "all";
    int repeat = 1;
    bool json = false;
};

struct Result {
    std::vector<double> seconds;
    std::size_t particles = 0, bonds = 0, contacts = 0, active_contacts = 0;
    double dt = 0.0, critical = 0.0;
    std::size_t bytes_per_particle = 0, bytes_per_bond = 0, bytes_per_contact = 0;
    double check = 0.0;  // mean y of the particles at the end, to show runs agree
    std::int64_t governor_decisions = 0;  // --thread-use fastest: decisions in the last repeat
    int governor_chosen = 0;
    std::vector<double> governor_timing;  // seconds per step of each candidate, last timing
};

template <class M>
Result run(const Options& o) {
    Result res;
    for (int rep = 0; rep < o.repeat; ++rep) {
        M m = bench::make_model<M>();
        bench::build_scene(m, o.nx, o.ny);
        m.set_threads(o.threads);
        const auto ts = m.use_critical_fraction(0.5);
        m.step();  // untimed: first-step set-up
        const auto t0 = std::chrono::steady_clock::now();
        m.run(o.steps);
        const auto t1 = std::chrono::steady_clock::now();
        res.seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
        res.particles = m.size();
        res.bonds = m.template pair_set<law::ParallelBond>().active_count();
        res.dt = ts.dt;
        res.critical = ts.critical;
        res.bytes_per_particle = m.bytes_per_particle();
        res.bytes_per_bond = PairSet<law::ParallelBond, 2>::bytes_per_pair();
        if constexpr (M::has_contacts) {
            const auto& c = m.template pair_set<law::LinearContact>();
            res.contacts = c.active_count();
            res.active_contacts = 0;
            for (std::size_t k = 0; k < c.size(); ++k) res.active_contacts += c.state[k].normal_force > 0.0;
            res.bytes_per_contact = PairSet<law::LinearContact, 2>::bytes_per_pair();
        }
        double y = 0.0;
        for (const auto& x : m.particles().position) y += x.y();
        res.check = y / static_cast<double>(m.size());
        if constexpr (requires { m.thread_governor(); }) {  // a baseline build's headers may predate it
            res.governor_decisions = m.thread_governor().decisions();
            res.governor_chosen = m.thread_governor().chosen();
            for (double t : m.thread_governor().last_timing()) res.governor_timing.push_back(t * 1e6);
        }
    }
    return res;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Bare kernel, reduced and full on one thread and (if --threads > 1) on --threads, one repeat of
// each in turn; medians, ratios to bare and each composition's speed-up on the threads.
int run_all(const Options& o) {
    const bool threaded = o.threads > 1;
    Options one = o, many = o;
    one.repeat = many.repeat = 1;
    one.threads = 1;
    std::vector<double> bare_s, reduced_s, full_s, reduced_n_s, full_n_s;
    double check_bare = 0.0, check_reduced = 0.0;
    std::size_t n = 0;
    for (int rep = 0; rep < o.repeat; ++rep) {
        const auto b = bare::timed_run(o.nx, o.ny, static_cast<long>(o.steps));
        bare_s.push_back(b.seconds);
        check_bare = b.check;
        const auto red = run<bench::Reduced>(one);
        reduced_s.push_back(red.seconds.front());
        check_reduced = red.check;
        full_s.push_back(run<bench::Full>(one).seconds.front());
        if (threaded) {
            reduced_n_s.push_back(run<bench::Reduced>(many).seconds.front());
            full_n_s.push_back(run<bench::Full>(many).seconds.front());
        }
        n = red.particles;
    }
    const double ps = static_cast<double>(n) * static_cast<double>(o.steps);
    const double b = ps / median(bare_s), red = ps / median(reduced_s), full = ps / median(full_s);
    const double red_n = threaded ? ps / median(reduced_n_s) : red, full_n = threaded ? ps / median(full_n_s) : full;
    if (o.json) {
        fmt::print("{{\"composition\": \"all\", \"threads\": {}, \"particles\": {}, \"steps\": {}, \"repeat\": {}, "
                   "\"bare_particle_steps_per_s\": {:.6g}, \"reduced_particle_steps_per_s\": {:.6g}, "
                   "\"full_particle_steps_per_s\": {:.6g}, \"reduced_over_bare\": {:.4f}, \"full_over_bare\": {:.4f}, "
                   "\"reduced_threaded_particle_steps_per_s\": {:.6g}, \"full_threaded_particle_steps_per_s\": {:.6g}, "
                   "\"reduced_speedup\": {:.4f}, \"full_speedup\": {:.4f}, "
                   "\"check_mean_y_bare\": {:.17g}, \"check_mean_y_reduced\": {:.17g}}}\n",
                   o.threads, n, o.steps, o.repeat, b, red, full, red / b, full / b, red_n, full_n, red_n / red,
                   full_n / full, check_bare, check_reduced);
        return 0;
    }
    fmt::print("crackle throughput: bare kernel, reduced and full on 1 thread{}, {} particles, {} steps x {} "
               "repeat(s), interleaved (medians); wait policy {}\n",
               threaded ? fmt::format(" and on {}", o.threads) : std::string{}, n, o.steps, o.repeat,
               crackle::wait_policy_in_effect());
    fmt::print("  bare kernel   {:6.2f} M particle-steps/s\n", b * 1e-6);
    fmt::print("  reduced       {:6.2f} M particle-steps/s  ({:.3f} x bare)\n", red * 1e-6, red / b);
    fmt::print("  full          {:6.2f} M particle-steps/s  ({:.3f} x bare, {:.3f} x reduced)\n", full * 1e-6, full / b,
               full / red);
    if (threaded) {
        fmt::print("  reduced, {} threads {:6.2f} M particle-steps/s  ({:.3f} x 1 thread)\n", o.threads, red_n * 1e-6,
                   red_n / red);
        fmt::print("  full, {} threads    {:6.2f} M particle-steps/s  ({:.3f} x 1 thread)\n", o.threads, full_n * 1e-6,
                   full_n / full);
    }
    fmt::print("  check         mean y at end: bare {:.12g} m, reduced {:.12g} m\n", check_bare, check_reduced);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"crackle throughput: particle-steps/s of the standard bonded-lattice scene"};
    app.add_option("--threads", o.threads,
                   "threads (OpenMP; default OMP_NUM_THREADS, else all cores); all also runs everything on 1 thread")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--steps", o.steps, "timed steps per repeat")->check(CLI::PositiveNumber);
    app.add_option("--composition", o.composition,
                   "full = Laws<LinearContact, ParallelBond> + CellList; reduced = Laws<ParallelBond> + None; "
                   "all = bare kernel, reduced and full interleaved, with ratios")
        ->check(CLI::IsMember({"all", "full", "reduced"}));
    app.add_option("--repeat", o.repeat, "repeats; reports median and min")->check(CLI::PositiveNumber);
    app.add_option("--nx", o.nx, "discs per row")->check(CLI::Range(2, 100000));
    app.add_option("--ny", o.ny, "rows")->check(CLI::Range(2, 100000));
    app.add_flag("--json", o.json, "print one JSON object");
    std::string thread_use = "fixed";
    app.add_option("--thread-use", thread_use,
                   "fixed = every step on --threads; fastest = the thread governor's choice among --threads, its "
                   "halves and one (engine/thread_governor.hpp; the examples' default)")
        ->check(CLI::IsMember({"fixed", "fastest"}))
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);
#ifndef CRACKLE_BENCH_BASELINE
    crackle::ensure_wait_policy(o.threads);  // unless OMP_WAIT_POLICY or GOMP_SPINCOUNT is set
#endif
    if (thread_use == "fastest") crackle::default_thread_use() = crackle::ThreadUse::fastest;
    if (o.composition == "all") return run_all(o);

    const Result r = o.composition == "full" ? run<bench::Full>(o) : run<bench::Reduced>(o);
    const double med = median(r.seconds);
    const double mn = *std::min_element(r.seconds.begin(), r.seconds.end());
    const double ps = static_cast<double>(r.particles) * static_cast<double>(o.steps);
    const double bs = static_cast<double>(r.bonds) * static_cast<double>(o.steps);
    const std::size_t rss = bench::peak_rss_bytes();
    // Extra per pair held by the threaded path (result slots + two CSR entries), not in bytes_per_pair().
    const std::size_t threaded_extra = PairSet<law::ParallelBond, 2>::threaded_bytes_per_pair();

    if (o.json) {
        std::string times;
        for (std::size_t k = 0; k < r.seconds.size(); ++k) times += fmt::format("{}{:.6f}", k ? ", " : "", r.seconds[k]);
        fmt::print(
            "{{\"composition\": \"{}\", \"threads\": {}, \"thread_use\": \"{}\", \"particles\": {}, \"bonds\": {}, \"contacts\": {}, "
            "\"steps\": {}, \"repeat\": {}, \"dt_s\": {:.6g}, \"critical_dt_s\": {:.6g}, "
            "\"median_s\": {:.6f}, \"min_s\": {:.6f}, \"seconds\": [{}], "
            "\"particle_steps_per_s\": {:.6g}, \"particle_steps_per_s_best\": {:.6g}, "
            "\"bond_steps_per_s\": {:.6g}, \"bytes_per_particle\": {}, \"bytes_per_bond\": {}, "
            "\"bytes_per_contact\": {}, \"threaded_bytes_per_pair\": {}, \"peak_rss_bytes\": {}, "
            "\"check_mean_y\": {:.17g}}}\n",
            o.composition, o.threads, thread_use, r.particles, r.bonds, r.contacts, o.steps, o.repeat, r.dt, r.critical, med, mn,
            times, ps / med, ps / mn, bs / med, r.bytes_per_particle, r.bytes_per_bond, r.bytes_per_contact,
            threaded_extra, rss, r.check);
        return 0;
    }
    fmt::print("crackle throughput: {} composition, {} thread(s), thread use {}, wait policy {}\n", o.composition,
               o.threads, thread_use, crackle::wait_policy_in_effect());
    fmt::print("  scene      {} x {} lattice: {} particles, {} bonds", o.nx, o.ny, r.particles, r.bonds);
    if (o.composition == "full") fmt::print(", {} contact pairs ({} in compression)", r.contacts, r.active_contacts);
    fmt::print("\n  time step  dt = {:.4g} s = 0.5 x critical {:.4g} s; {} steps x {} repeat(s)\n", r.dt, r.critical,
               o.steps, o.repeat);
    fmt::print("  time       median {:.4f} s, min {:.4f} s\n", med, mn);
    fmt::print("  rate       {:.2f} M particle-steps/s (best {:.2f} M), {:.2f} M bond-steps/s\n", ps / med * 1e-6,
               ps / mn * 1e-6, bs / med * 1e-6);
    fmt::print("  memory     {} B/particle, {} B/bond", r.bytes_per_particle, r.bytes_per_bond);
    if (o.composition == "full") fmt::print(", {} B/contact", r.bytes_per_contact);
    fmt::print(" (+{} B/pair for the threaded path's result slots and CSR); peak RSS {:.1f} MiB\n", threaded_extra,
               static_cast<double>(rss) / (1024.0 * 1024.0));
    fmt::print("  check      mean y at end {:.12g} m\n", r.check);
    if (thread_use == "fastest")
        fmt::print("  governor   {} decisions in the last repeat, on {} thread(s) at its end; last timing {} us a step\n",
                   r.governor_decisions, r.governor_chosen, fmt::join(r.governor_timing, " / "));
    return 0;
}
