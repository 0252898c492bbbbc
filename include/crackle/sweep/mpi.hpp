#pragma once
// Sweeps over MPI ranks (compiled only with CRACKLE_WITH_MPI, i.e. when CMake found MPI).
//
// Dynamic scheduling: rank 0 holds the queue of unfinished cases and hands out one index
// whenever a rank has a free slot; it runs cases in its own slots too. Dynamic rather than
// static round-robin because case costs differ by an order of magnitude (a 100 um RVE against
// a 30 um one), so a fixed split would leave ranks idle while one works through big cases.
// Each finished case goes back to rank 0 as a message carrying its result and summary values,
// so rank 0 builds the tables without re-reading files another machine wrote (no reliance on
// NFS attribute caches). The sweep folder must still be one every rank can write.
//
// MPI is started only when the program was launched by mpirun/srun (their environment
// variables say so), and finalised at exit if this code started it.
#include "crackle/core/error.hpp"
#include "crackle/sweep/executor.hpp"
#include "crackle/sweep/stop_signals.hpp"
#include "crackle/sweep/report.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef CRACKLE_WITH_MPI
#include <mpi.h>
#endif

namespace crackle::sweep {

// Ranks in the job this process was launched into, from the launcher's environment (1 when
// not launched by one). Read without MPI, so a build without MPI can refuse to run N copies.
// (Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE, MPICH's Hydra PMI_SIZE. Slurm's SLURM_NTASKS
// is not read: it is set in a whole batch allocation, not only in tasks srun started.)
inline int launcher_world_size() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* v = std::getenv(name)) {
            const int n = std::atoi(v);
            if (n > 0) return n;
        }
    return 1;
}

// Ranks of this job on this machine (cores are shared among them).
inline int launcher_local_size() {
    if (const char* v = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) return std::max(1, std::atoi(v));
    return 1;
}

// Results travel between ranks as JSON text.
inline nlohmann::json to_json(const CaseResult& r) {
    return {{"id", r.id},           {"state", static_cast<int>(r.state)}, {"exit_code", r.exit_code},
            {"signal", r.signal},   {"error", r.error},                   {"log_tail", r.log_tail},
            {"wall_s", r.wall_s},   {"rank", r.rank},                     {"summary", r.summary}};
}

inline CaseResult result_from_json(const nlohmann::json& j) {
    CaseResult r;
    r.id = j.at("id").get<std::string>();
    r.state = static_cast<CaseState>(j.at("state").get<int>());
    r.exit_code = j.at("exit_code").get<int>();
    r.signal = j.at("signal").get<int>();
    r.error = j.at("error").get<std::string>();
    r.log_tail = j.at("log_tail").get<std::vector<std::string>>();
    r.wall_s = j.at("wall_s").get<double>();
    r.rank = j.at("rank").get<int>();
    r.summary = j.at("summary").get<std::vector<std::pair<std::string, std::string>>>();
    return r;
}

#ifdef CRACKLE_WITH_MPI
namespace detail {
enum Tag : int { request = 1, assign = 2, result = 3 };

struct MpiFinalizer {
    ~MpiFinalizer() {
        int done = 0;
        MPI_Finalized(&done);
        if (!done) MPI_Finalize();
    }
};

inline std::string recv_text(int source, int tag, int* from = nullptr) {
    MPI_Status st;
    MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::string text(static_cast<std::size_t>(n), '\0');
    MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (from) *from = st.MPI_SOURCE;
    return text;
}

inline void send_text(const std::string& text, int dest, int tag) {
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}
}  // namespace detail

// Rank and size of MPI_COMM_WORLD, initialising MPI when launched by mpirun and nobody has.
struct MpiWorld {
    int rank = 0;
    int size = 1;
};

inline MpiWorld mpi_world() {
    int inited = 0;
    MPI_Initialized(&inited);
    if (!inited) {
        // PMIX_RANK: started by a PMIx launcher (srun --mpi=pmix) that sets no size variable.
        if (launcher_world_size() <= 1 && std::getenv("PMIX_RANK") == nullptr) return {};
        MPI_Init(nullptr, nullptr);
        static detail::MpiFinalizer finalizer;  // runs at exit, after main's objects are gone
    }
    MpiWorld w;
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    return w;
}

// Runs `todo` (indices of unfinished cases, in order) over all ranks. `record` is called on
// rank 0 for every finished case; on other ranks this returns when the work is handed out
// and their cases are reported.
template <class Record>
void run_over_ranks(const Sweep& sweep, const Options& opt, unsigned slots, const MpiWorld& w,
                    const std::vector<std::size_t>& todo, Record record) {
    const auto env = case_environment(opt.threads_per_case, slots * static_cast<unsigned>(launcher_local_size()));
    CaseExecutor exec(sweep, opt, slots, env, w.rank);
    // A signal to a rank (mpirun passes SIGINT/SIGTERM to them all) is passed to its cases in
    // flight; rank 0 hands out no more work, so every rank ends once its cases have.
    install_stop_handlers();
    std::size_t passed_on = stop_signals_received();
    const auto pass_signals_on = [&] {
        if (stop_signals_received() > passed_on) exec.signal_all(SIGTERM), passed_on = stop_signals_received();
    };
    if (w.rank != 0) {
        bool more = true;
        while (more || exec.running() > 0) {
            pass_signals_on();
            bool busy = false;
            while (more && exec.has_free_slot()) {
                long long index = -1;
                MPI_Send(nullptr, 0, MPI_CHAR, 0, detail::request, MPI_COMM_WORLD);
                MPI_Recv(&index, 1, MPI_LONG_LONG, 0, detail::assign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
                if (index < 0) more = false;
                else exec.start(static_cast<std::size_t>(index));
                busy = true;
            }
            for (auto& f : exec.poll()) {
                nlohmann::json j = to_json(f.result);
                j["index"] = f.index;
                detail::send_text(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), 0,
                                  detail::result);
                busy = true;
            }
            if (!busy) idle_pause();
        }
        return;
    }

    std::deque<std::size_t> queue(todo.begin(), todo.end());
    std::size_t outstanding = 0;  // handed to other ranks, result not yet back
    int stopped = 0;              // ranks told there is no more work
    while (!(queue.empty() && outstanding == 0 && exec.running() == 0 && stopped == w.size - 1)) {
        pass_signals_on();
        if (stop_signals_received() > 0) queue.clear();  // not started: run() reports them so
        bool busy = false;
        while (!queue.empty() && exec.has_free_slot()) {
            exec.start(queue.front());
            queue.pop_front();
            busy = true;
        }
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (flag && st.MPI_TAG == detail::request) {
            MPI_Recv(nullptr, 0, MPI_CHAR, st.MPI_SOURCE, detail::request, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            long long index = -1;
            if (!queue.empty()) {
                index = static_cast<long long>(queue.front());
                queue.pop_front();
                ++outstanding;
            } else {
                ++stopped;
            }
            MPI_Send(&index, 1, MPI_LONG_LONG, st.MPI_SOURCE, detail::assign, MPI_COMM_WORLD);
            busy = true;
        } else if (flag && st.MPI_TAG == detail::result) {
            const auto j = nlohmann::json::parse(detail::recv_text(st.MPI_SOURCE, detail::result));
            --outstanding;
            record(j.at("index").get<std::size_t>(), result_from_json(j));
            busy = true;
        }
        for (auto& f : exec.poll()) {
            record(f.index, std::move(f.result));
            busy = true;
        }
        if (!busy) idle_pause();
    }
}

// Rank 0's error (empty: none) made every rank's, so that no rank waits on a rank 0 that
// gave up: all of them throw the same message.
inline void share_error(const std::string& error, const MpiWorld& w) {
    std::string text = w.rank == 0 ? error : std::string();
    long long n = static_cast<long long>(text.size());
    MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    text.resize(static_cast<std::size_t>(n));
    MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (!text.empty()) throw std::runtime_error(text);
}

// Rank 0's final report to every rank, so all of them return the same thing.
inline void share_report(Report& rep, const MpiWorld& w) {
    std::string text;
    if (w.rank == 0) {
        nlohmann::json j;
        j["ran"] = rep.ran, j["skipped"] = rep.skipped, j["failed"] = rep.failed;
        j["ranks"] = rep.ranks, j["workers"] = rep.workers, j["wall_s"] = rep.wall_s;
        for (const auto& r : rep.cases) j["cases"].push_back(to_json(r));
        text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    long long n = static_cast<long long>(text.size());
    MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    text.resize(static_cast<std::size_t>(n));
    MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (w.rank == 0) return;
    const auto j = nlohmann::json::parse(text);
    rep = Report{};
    rep.ran = j.at("ran"), rep.skipped = j.at("skipped"), rep.failed = j.at("failed");
    rep.ranks = j.at("ranks"), rep.workers = j.at("workers"), rep.wall_s = j.at("wall_s");
    for (const auto& c : j.at("cases")) rep.cases.push_back(result_from_json(c));
}
#endif  // CRACKLE_WITH_MPI

}  // namespace crackle::sweep
