#pragma once
// Runs cases of a sweep as child processes, up to a number of slots at once, and judges each
// one when it ends: done only if it exited 0 AND left a complete summary.json. Used by the
// local pool and by every MPI rank alike.
#include "crackle/io/run_lock.hpp"
#include "crackle/sweep/case.hpp"
#include "crackle/sweep/process.hpp"
#include "crackle/sweep/report.hpp"
#include "crackle/sweep/summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace crackle::sweep {

inline double wall_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// How long a runner sleeps when nothing happened: short against any real case, and about
// 100 wake-ups a second cost nothing.
inline void idle_pause() { std::this_thread::sleep_for(std::chrono::milliseconds(10)); }

// OMP_NUM_THREADS for each case: kept when the user set it, else cores / concurrent cases.
inline std::vector<std::string> case_environment(unsigned threads_per_case, unsigned concurrent_here) {
    std::vector<std::string> extra;
    if (threads_per_case == 0 && std::getenv("OMP_NUM_THREADS") == nullptr) {
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        threads_per_case = std::max(1u, cores / std::max(1u, concurrent_here));
    }
    if (threads_per_case > 0) extra.push_back(fmt::format("OMP_NUM_THREADS={}", threads_per_case));
    return child_environment(extra);
}

class CaseExecutor {
public:
    struct Finished {
        std::size_t index;
        CaseResult result;
    };

    CaseExecutor(const Sweep& sweep, const Options& opt, unsigned slots, std::vector<std::string> env, int rank)
        : sweep_(sweep), opt_(opt), slots_(std::max(1u, slots)), env_(std::move(env)), rank_(rank) {}

    bool has_free_slot() const { return running_.size() < slots_; }
    std::size_t running() const { return running_.size(); }

    // Locks the case's folder (io/run_lock.hpp: the lock is shared with the case process, so it
    // holds while either lives, and a case still running from an earlier sweep is never cleared
    // under it), clears it (an unfinished case leaves nothing behind to be mistaken for output of
    // this run; but Options::keep_on_rerun) and starts it. A case that cannot start is a failed
    // result at once.
    void start(std::size_t index) {
        const Case& c = sweep_.cases().at(index);
        // Absolute, so a case that changes its working directory still finds its folder.
        const auto dir = std::filesystem::absolute(sweep_.case_dir(index));
        Running r{index, wall_now(), {}, nullptr};
        try {
            std::filesystem::create_directories(dir);
            r.lock = io::RunLock(dir, fmt::format("pid {}\nsweep case {}\n", getpid(), c.id));
            clear(dir);
            r.child = std::make_unique<ChildProcess>(c.program, expand_args(c, dir), dir / "log.txt", env_,
                                                     r.lock.descriptor());
            r.lock.write(fmt::format("pid {}\nsweep {} case {}\nprogram {}\n", r.child->pid(), getpid(), c.id,
                                     c.program.string()));
        } catch (const std::exception& e) {
            CaseResult res = base_result(index, r.started);
            res.error = e.what();
            early_.push_back({index, std::move(res)});
            return;
        }
        running_.push_back(std::move(r));
    }

    // Cases that ended since the last call.
    std::vector<Finished> poll() {
        std::vector<Finished> out = std::move(early_);
        early_.clear();
        for (auto it = running_.begin(); it != running_.end();) {
            if (auto st = it->child->poll()) {
                out.push_back({it->index, judge(it->index, *st, it->started)});
                try {
                    it->lock.remove_marker();
                } catch (const std::exception&) {  // a marker left says no more than an unfinished case
                }
                it = running_.erase(it);
            } else {
                ++it;
            }
        }
        return out;
    }

    // Passes a signal on to every case in flight (SIGTERM: each writes its last checkpoint).
    void signal_all(int sig) const {
        for (const auto& r : running_) r.child->signal(sig);
    }

private:
    void clear(const std::filesystem::path& dir) const {
        namespace fs = std::filesystem;
        if (fs::is_directory(dir))
            for (const auto& e : std::vector<fs::directory_entry>(fs::directory_iterator(dir), fs::directory_iterator()))
                if (e.path().filename() != io::run_marker_name &&
                    (!e.is_regular_file() || std::find(opt_.keep_on_rerun.begin(), opt_.keep_on_rerun.end(),
                                                      e.path().filename().string()) == opt_.keep_on_rerun.end()))
                    fs::remove_all(e.path());
        if (fs::exists(dir) && !fs::is_directory(dir)) fs::remove(dir);
        fs::create_directories(dir);
    }

    struct Running {
        std::size_t index;
        double started;
        io::RunLock lock;  // declared before child: a child killed on the way out is reaped first
        std::unique_ptr<ChildProcess> child;
    };

    CaseResult base_result(std::size_t index, double started) const {
        CaseResult r;
        r.id = sweep_.cases()[index].id;
        r.rank = rank_;
        r.wall_s = wall_now() - started;
        r.state = CaseState::failed;
        return r;
    }

    CaseResult judge(std::size_t index, const ExitStatus& st, double started) const {
        CaseResult r = base_result(index, started);
        r.exit_code = st.exit_code;
        r.signal = st.signal;
        const auto dir = sweep_.case_dir(index);
        Summary s = read_summary(dir, opt_.may_be_empty);
        if (st.ok() && s.complete) {
            r.state = CaseState::done;
            r.summary = std::move(s.values);
            return r;
        }
        r.error = !st.ok() ? st.describe() : fmt::format("exit code 0 but {}", s.problem);
        r.log_tail = tail_lines(dir / "log.txt", opt_.log_tail_lines);
        return r;
    }

    const Sweep& sweep_;
    const Options& opt_;
    unsigned slots_;
    std::vector<std::string> env_;
    int rank_;
    std::vector<Running> running_;
    std::vector<Finished> early_;
};

}  // namespace crackle::sweep
