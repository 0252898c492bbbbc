// Jobs side by side (core/task_pool.hpp): results in job order whatever the workers, the
// lowest-numbered failure rethrown once every job is done, the threads shared out, bad counts
// named, and two workers really running at once.
#include "crackle/core/task_pool.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

using namespace crackle;

TEST_CASE("task pool: results come back in job order for any number of workers") {
    for (const int workers : {1, 2, 3, 8}) {
        CAPTURE(workers);
        const auto r = run_jobs(10, workers, [](std::size_t k) { return std::to_string(k * k); });
        REQUIRE(r.size() == 10);
        for (std::size_t k = 0; k < r.size(); ++k) CHECK(r[k] == std::to_string(k * k));
    }
    CHECK(run_jobs(0, 2, [](std::size_t k) { return k; }).empty());
}

TEST_CASE("task pool: every job runs, then the lowest-numbered failure is rethrown") {
    std::atomic<int> ran{0};
    const auto job = [&](std::size_t k) {
        ++ran;
        if (k == 3 || k == 5) throw std::runtime_error("job " + std::to_string(k));
        return k;
    };
    CHECK_THROWS_WITH_AS(run_jobs(8, 2, job), "job 3", std::runtime_error);
    CHECK(ran == 8);
    ran = 0;
    CHECK_THROWS_WITH_AS(run_jobs(8, 1, job), "job 3", std::runtime_error);
    CHECK(ran == 8);
}

TEST_CASE("task pool: two workers run two jobs at the same time") {
    // Each job waits (up to 20 s) for the other to have started: in one thread the first
    // would wait in vain and report false.
    std::atomic<int> started{0};
    const auto r = run_jobs(2, 2, [&](std::size_t) {
        ++started;
        const auto t0 = std::chrono::steady_clock::now();
        while (started < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) std::this_thread::yield();
        return started >= 2;
    });
    CHECK(r[0]);
    CHECK(r[1]);
}

TEST_CASE("task pool: threads are shared out among the jobs at a time") {
    CHECK(share_threads(7, 2, 2).workers == 2);
    CHECK(share_threads(7, 2, 2).threads_per_job == 1);
    CHECK(share_threads(1, 2, 2).workers == 1);
    CHECK(share_threads(1, 2, 2).threads_per_job == 2);  // one job: all the threads
    CHECK(share_threads(3, 8, 2).threads_per_job == 1);  // more jobs than threads: one each
    CHECK(share_threads(0, 4, 4).workers == 1);
    CHECK(share_threads(2, 1, 6).threads_per_job == 6);  // one after another
    CHECK_THROWS_WITH_AS(share_threads(2, 0, 2), doctest::Contains("concurrent jobs"), InvalidArgument);
    CHECK_THROWS_WITH_AS(share_threads(2, 2, 0), doctest::Contains("threads"), InvalidArgument);
    CHECK_THROWS_WITH_AS(run_jobs(2, -1, [](std::size_t k) { return k; }), doctest::Contains("-1"), InvalidArgument);
}
