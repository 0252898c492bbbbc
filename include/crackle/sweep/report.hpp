#pragma once
// What a sweep run returns and how it is told to run: per-case results, the options
// (workers, columns, volatile keys, progress callback), and a default progress printer for
// programs (the runner itself never prints).
#include "crackle/io/progress.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace crackle::sweep {

enum class CaseState { skipped, done, failed };

inline const char* to_string(CaseState s) {
    switch (s) {
        case CaseState::skipped: return "skipped";
        case CaseState::done: return "done";
        case CaseState::failed: return "failed";
    }
    return "?";
}

struct CaseResult {
    std::string id;
    CaseState state = CaseState::failed;
    int exit_code = 0;                   // of the case program (when it ran)
    int signal = 0;                      // the signal that ended it, 0 if none
    std::string error;                   // why it failed: exit code/signal, or what the summary lacks
    std::vector<std::string> log_tail;   // last lines of its log.txt, for a failed case
    double wall_s = 0.0;                 // as measured by the runner, this run (0 when skipped)
    int rank = 0;                        // MPI rank that ran it (0 locally)
    std::vector<std::pair<std::string, std::string>> summary;  // its summary.json values, as written
};

struct ProgressEvent {
    std::size_t done = 0;   // cases finished (or failed) in this run so far
    std::size_t total = 0;  // cases this run has to execute (finished ones are skipped, not counted)
    const CaseResult& result;
    double elapsed_s = 0.0;
    double eta_s = 0.0;     // from the throughput so far; 0 when done == total
};

struct Options {
    // Concurrent cases per process (per MPI rank under mpirun). 0: one per core locally,
    // one per rank under MPI (mpirun already places one rank per core).
    unsigned workers = 0;
    // OpenMP threads each case gets (OMP_NUM_THREADS), so N cases do not each start one
    // thread per core. 0: cores / concurrent cases on this machine, at least 1; an
    // OMP_NUM_THREADS already set in the environment is kept.
    unsigned threads_per_case = 0;
    // table.csv columns after "case". Empty: the union of the summaries' keys, in the order
    // first met, without "complete" and the volatile keys. Named columns are written even
    // when they are also volatile (the caller asked for them).
    std::vector<std::string> columns;
    // Keys whose values differ from run to run; written to timings.csv instead of table.csv.
    std::vector<std::string> volatile_keys{"wall_s"};
    // Files of an unfinished case's folder kept when it runs again (its checkpoints, so that it
    // resumes: the case itself must judge them); everything else there is cleared.
    std::vector<std::string> keep_on_rerun{};
    // Summary keys that may be null in a finished case; null anywhere else fails the case (no
    // table of NaN from cases that said they were complete).
    std::vector<std::string> may_be_empty{};
    std::size_t log_tail_lines = 15;       // lines of a failed case's log kept in the report
    bool use_mpi = true;                   // under mpirun with >1 rank (and built with MPI)
    std::function<void(const ProgressEvent&)> on_progress;  // called once per finished case
};

struct Report {
    std::vector<CaseResult> cases;  // in the sweep's order
    std::size_t ran = 0, skipped = 0, failed = 0;
    unsigned ranks = 1;             // MPI ranks that ran cases (1 locally)
    unsigned workers = 1;           // concurrent cases per rank
    double wall_s = 0.0;
    // Why the sweep stopped early: "interrupted by signal 15 (Terminated)"; empty when it ran
    // every case it had to. The cases it did not start are failed, "not started".
    std::string interrupted;

    bool ok() const { return failed == 0 && interrupted.empty(); }
    int exit_code() const { return ok() ? 0 : 1; }
};

// The lines of a failed case's log that say why (its last non-empty ones, at most n): what the
// case printed as its error, not only its exit code.
inline std::vector<std::string> failure_reason(const CaseResult& r, std::size_t n) {
    std::vector<std::string> lines;
    for (auto it = r.log_tail.rbegin(); it != r.log_tail.rend() && lines.size() < n; ++it)
        if (it->find_first_not_of(" \t") != std::string::npos) lines.insert(lines.begin(), *it);
    return lines;
}

// One line per finished case, e.g.
//   [sweep] 3/10  c63_s2  done  12.3 s  ETA 1 min 05 s
//   [sweep] 4/10  c63_s3  FAILED (killed by signal 6 (Aborted))  0.4 s  ETA 58 s
// and under a failed case the last lines of its log, indented.
inline std::string progress_line(const ProgressEvent& e, std::size_t reason_lines = 3) {
    const auto& r = e.result;
    std::string state = r.state == CaseState::failed ? fmt::format("FAILED ({})", r.error) : "done";
    const std::string took = r.wall_s < 10 ? fmt::format("{:.1f} s", r.wall_s) : io::Progress::format_duration(r.wall_s);
    std::string s = fmt::format("[sweep] {}/{}  {}  {}  {}", e.done, e.total, r.id, state, took);
    if (e.done < e.total) s += "  ETA " + io::Progress::format_duration(e.eta_s);
    if (r.state == CaseState::failed)
        for (const auto& line : failure_reason(r, reason_lines)) s += "\n    " + line;
    return s;
}

// A progress callback that prints progress_line() to `out` (a program's choice, not the library's).
inline std::function<void(const ProgressEvent&)> progress_printer(std::FILE* out = stderr) {
    return [out](const ProgressEvent& e) {
        const std::string line = progress_line(e) + "\n";
        std::fwrite(line.data(), 1, line.size(), out);
        std::fflush(out);
    };
}

}  // namespace crackle::sweep
