#pragma once
// Independent jobs run side by side: calibration tests, homogeneous-strain probes. Each job
// owns its model, so nothing is shared but the inputs it reads; results come back in job
// order whatever order the jobs finish in, so a caller's output does not depend on the
// number of workers. On 2 cores, two one-thread jobs beat one two-thread job (a calibration of
// a 30 um sample: 23 s against 30 s; docs/benchmarks.md), which is why this exists beside OpenMP.
#include "crackle/core/error.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <optional>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle {

// How a batch of `jobs` shares `threads`: at most `workers` jobs at a time, each given an equal
// share of the threads (at least one), so a model's own step loop uses what the batch leaves.
struct TaskShare {
    int workers = 1;
    int threads_per_job = 1;
};
inline TaskShare share_threads(std::size_t jobs, int max_workers, int threads) {
    if (max_workers < 1) throw_invalid("concurrent jobs", max_workers, "must be >= 1");
    if (threads < 1) throw_invalid("threads", threads, "must be >= 1");
    const int w = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(jobs, static_cast<std::size_t>(max_workers))));
    return {w, std::max(1, threads / w)};
}

// job(k) for k = 0..n-1 on up to `workers` threads (1: in the calling thread, in order).
// Returns the results in job order. A job that throws does not stop the others already
// started; once all are done the exception of the lowest-numbered failed job is rethrown.
template <class Job>
auto run_jobs(std::size_t n, int workers, Job&& job) -> std::vector<std::invoke_result_t<Job&, std::size_t>> {
    using R = std::invoke_result_t<Job&, std::size_t>;
    static_assert(!std::is_void_v<R>, "run_jobs: a job returns its result");
    if (workers < 1) throw_invalid("concurrent jobs", workers, "must be >= 1");
    std::vector<std::optional<R>> out(n);
    std::vector<std::exception_ptr> failed(n);
    std::atomic<std::size_t> next{0};
    const auto work = [&] {
        for (std::size_t k; (k = next.fetch_add(1)) < n;) {
            try {
                out[k].emplace(job(k));
            } catch (...) {
                failed[k] = std::current_exception();
            }
        }
    };
    const std::size_t w = std::min<std::size_t>(n, static_cast<std::size_t>(workers));
    if (w <= 1) {
        work();
    } else {
        std::vector<std::jthread> pool;
        pool.reserve(w - 1);
        for (std::size_t t = 1; t < w; ++t) pool.emplace_back(work);
        work();
    }  // the jthreads join here
    for (auto& e : failed)
        if (e) std::rethrow_exception(e);
    std::vector<R> results;
    results.reserve(n);
    for (auto& r : out) results.push_back(std::move(*r));
    return results;
}

}  // namespace crackle
