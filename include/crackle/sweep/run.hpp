#pragma once
// sweep::run(sweep, options): executes every unfinished case and writes the combined outputs.
//
//   crackle::sweep::Sweep s{"out/rve_study"};
//   s.add({"c30_s1", "build/examples/transverse_compression", {"--size-um", "30", "--seed", "1", "--out", "{out}"}});
//   crackle::sweep::Options o;
//   o.on_progress = crackle::sweep::progress_printer();   // the library prints nothing itself
//   const auto report = crackle::sweep::run(s, o);
//   return report.exit_code();                             // non-zero if any case failed
//
// - A case whose folder holds a complete summary.json is skipped (resume after a kill loses
//   only the cases that were in flight); any other case has its folder cleared and reruns.
// - Locally: a pool of `workers` child processes (one per core by default).
// - Built with MPI and launched by `mpirun -n N`: cases spread over the ranks (see mpi.hpp);
//   every rank calls run() alike, rank 0 writes the outputs and calls on_progress, and every
//   rank gets the same Report back. on_progress must not throw.
// - A failed case (non-zero exit, signal, no complete summary, a null value not in
//   Options::may_be_empty, a case folder another live run holds) is reported in the Report,
//   failures.csv and sweep_status.json, and the others go on.
// - SIGINT/SIGTERM to this process (to any rank under MPI) are passed to its cases in flight,
//   no case more starts, and Report::interrupted says why (stop_signals.hpp); cases die with
//   their process however it dies (process.hpp).
// - Outputs (tables.hpp): table.csv (same bytes whichever way it ran), timings.csv,
//   failures.csv, sweep_status.json.
// Throws InvalidArgument for an empty sweep or a program path that is not an executable, and
// when launched as N > 1 ranks in a build or with options that cannot share the work.
#include "crackle/core/error.hpp"
#include "crackle/sweep/case.hpp"
#include "crackle/sweep/executor.hpp"
#include "crackle/sweep/mpi.hpp"
#include "crackle/sweep/report.hpp"
#include "crackle/sweep/stop_signals.hpp"
#include "crackle/sweep/summary.hpp"
#include "crackle/sweep/tables.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace crackle::sweep {

namespace detail {
inline void check_programs(const Sweep& s) {
    for (const auto& c : s.cases()) {
        const std::string p = c.program.string();
        if (p.find('/') != std::string::npos && access(p.c_str(), X_OK) != 0)
            throw InvalidArgument(fmt::format("sweep case '{}': program '{}' is not an executable file", c.id, p));
    }
}

inline void check_options(const Options& opt) {
    std::vector<std::string> seen{"case"};  // the first column is always the case id
    for (const auto& c : opt.columns) {
        if (c.empty()) throw InvalidArgument("sweep Options::columns: a column name is empty");
        if (std::find(seen.begin(), seen.end(), c) != seen.end())
            throw InvalidArgument(fmt::format("sweep Options::columns: column '{}' is named twice (or is 'case')", c));
        seen.push_back(c);
    }
}

// Counts results and feeds the progress callback; ETA from the throughput so far.
class Tally {
public:
    Tally(Report& rep, const Options& opt, std::size_t total, double start)
        : rep_(rep), opt_(opt), total_(total), start_(start) {}

    void record(std::size_t index, CaseResult r) {
        ++done_;
        ++rep_.ran;
        if (r.state == CaseState::failed) ++rep_.failed;
        rep_.cases[index] = std::move(r);
        if (!opt_.on_progress) return;
        const double elapsed = wall_now() - start_;
        const double eta = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
        opt_.on_progress(ProgressEvent{done_, total_, rep_.cases[index], elapsed, eta});
    }

private:
    Report& rep_;
    const Options& opt_;
    std::size_t total_;
    double start_;
    std::size_t done_ = 0;
};
}  // namespace detail

inline Report run(const Sweep& sweep, const Options& opt = {}) {
    if (sweep.size() == 0) throw InvalidArgument("sweep::run: the sweep has no cases");
    detail::check_programs(sweep);
    detail::check_options(opt);
    const double start = wall_now();
    const int launched_ranks = launcher_world_size();
#ifdef CRACKLE_WITH_MPI
    const MpiWorld world = opt.use_mpi ? mpi_world() : MpiWorld{};
    const bool over_ranks = world.size > 1;
#else
    const bool over_ranks = false;
#endif
    if (launched_ranks > 1 && !over_ranks)
        throw InvalidArgument(fmt::format(
            "sweep::run: launched as {} ranks, but {}: each rank would run every case", launched_ranks,
            opt.use_mpi ? "this program was built without MPI" : "Options::use_mpi is false"));

    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const unsigned slots = opt.workers > 0 ? opt.workers : over_ranks ? 1u : hw;

    Report rep;
    rep.workers = slots;
    rep.cases.resize(sweep.size());
    std::vector<std::size_t> todo;
    bool lead = true;
#ifdef CRACKLE_WITH_MPI
    lead = world.rank == 0;
    rep.ranks = static_cast<unsigned>(world.size);
#endif
    // Work that can fail on rank 0 alone is caught there and its error shared, so that
    // under MPI every rank throws instead of the others waiting for work forever.
    const auto on_lead = [&](auto&& work) {
        std::string error;
        try {
            if (lead) work();
        } catch (const std::exception& e) {
            error = e.what();
        }
#ifdef CRACKLE_WITH_MPI
        if (over_ranks) share_error(error, world);
#endif
        if (!error.empty()) throw std::runtime_error(error);
    };
    on_lead([&] {
        std::filesystem::create_directories(sweep.folder());
        for (std::size_t i = 0; i < sweep.size(); ++i) {
            Summary s = read_summary(sweep.case_dir(i), opt.may_be_empty);
            if (!s.complete) {
                todo.push_back(i);
                continue;
            }
            CaseResult& r = rep.cases[i];
            r.id = sweep.cases()[i].id;
            r.state = CaseState::skipped;
            r.summary = std::move(s.values);
            ++rep.skipped;
        }
    });
    detail::Tally tally(rep, opt, todo.size(), start);
    auto record = [&](std::size_t i, CaseResult r) { tally.record(i, std::move(r)); };

    if (over_ranks) {
#ifdef CRACKLE_WITH_MPI
        run_over_ranks(sweep, opt, slots, world, todo, record);
#endif
    } else {
        // SIGINT/SIGTERM: no case more is started, each one in flight is passed the signal (it
        // writes its last checkpoint and ends), and the report says the sweep was interrupted.
        install_stop_handlers();
        CaseExecutor exec(sweep, opt, slots, case_environment(opt.threads_per_case, slots), 0);
        std::size_t next = 0, passed_on = stop_signals_received();
        while (next < todo.size() || exec.running() > 0) {
            const std::size_t signals = stop_signals_received();
            if (signals > passed_on) exec.signal_all(SIGTERM), passed_on = signals;  // a second one kills at once
            if (signals > 0 && exec.running() == 0) break;
            while (signals == 0 && next < todo.size() && exec.has_free_slot()) exec.start(todo[next++]);
            auto finished = exec.poll();
            for (auto& f : finished) record(f.index, std::move(f.result));
            if (finished.empty()) idle_pause();
        }
    }
    // Cases never started because a signal came (locally or on any rank): failed, "not started".
    if (stop_signals_received() > 0 && lead) {
        rep.interrupted = stop_reason();
        for (const std::size_t i : todo) {
            CaseResult& r = rep.cases[i];
            if (!r.id.empty()) continue;  // recorded: it ran
            r.id = sweep.cases()[i].id;
            r.state = CaseState::failed;
            r.error = "not started: the sweep was " + rep.interrupted;
            ++rep.failed;
        }
    }

    rep.wall_s = wall_now() - start;
    on_lead([&] { write_outputs(rep, opt, sweep.folder()); });
#ifdef CRACKLE_WITH_MPI
    if (over_ranks) share_report(rep, world);
#endif
    return rep;
}

}  // namespace crackle::sweep
