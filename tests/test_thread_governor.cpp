// The thread governor's choices, fed timings by hand (engine/thread_governor.hpp); that a
// model's result does not depend on them is tests/test_core_lattice.cpp's.
#include "crackle/engine/thread_governor.hpp"
#include "crackle/engine/thread_tuning.hpp"

#include <doctest/doctest.h>

#include <functional>
#include <cstdlib>
#include <limits>

using namespace crackle;

namespace {

// Runs `steps` steps, each taking seconds_per_step(threads) of pretend wall time; returns the
// count the governor uses at the end.
int drive(ThreadGovernor& g, int max_threads, int steps, const std::function<double(int)>& seconds_per_step) {
    int t = 0;
    for (int s = 0; s < steps; ++s) {
        t = g.threads_for_next_step(max_threads);
        g.step_took(seconds_per_step(t));
    }
    return g.threads_for_next_step(max_threads);
}

// Steps for `seconds` of pretend wall time.
void drive_for(ThreadGovernor& g, int max_threads, double seconds, const std::function<double(int)>& seconds_per_step) {
    for (double t = 0.0; t < seconds;) {
        const double dt = seconds_per_step(g.threads_for_next_step(max_threads));
        g.step_took(dt);
        t += dt;
    }
}

const ThreadGovernorSettings quick{
    .window_s = 0.01, .window_steps = 4, .first_hold_s = 1.0, .hold_s = 1.0, .slowdown = 1.3, .prefer_fewer = 1.05};

}  // namespace

TEST_CASE("thread governor: keeps two threads where they are faster, one where it is") {
    ThreadGovernor fast_pair(quick);
    CHECK(drive(fast_pair, 2, 200, [](int t) { return t == 2 ? 0.6e-3 : 1.0e-3; }) == 2);
    CHECK(fast_pair.decisions() == 1);
    REQUIRE(fast_pair.candidates().size() == 2);
    CHECK(fast_pair.last_timing()[0] == doctest::Approx(0.6e-3));
    CHECK(fast_pair.last_timing()[1] == doctest::Approx(1.0e-3));

    ThreadGovernor collapsed_pair(quick);  // the spinning collapse on a busy machine
    CHECK(drive(collapsed_pair, 2, 200, [](int t) { return t == 2 ? 4.0e-3 : 1.0e-3; }) == 1);
}

TEST_CASE("thread governor: more threads must be clearly faster to be chosen") {
    ThreadGovernor g(quick);
    CHECK(drive(g, 2, 200, [](int t) { return t == 2 ? 0.97e-3 : 1.0e-3; }) == 1);  // 3 % faster only
    ThreadGovernor h(quick);
    CHECK(drive(h, 2, 200, [](int t) { return t == 2 ? 0.9e-3 : 1.0e-3; }) == 2);
}

TEST_CASE("thread governor: candidates are the count halved down to one; the fastest wins") {
    ThreadGovernor g(quick);
    CHECK(drive(g, 8, 400, [](int t) { return t == 8 ? 3e-3 : t == 4 ? 0.5e-3 : t == 2 ? 0.7e-3 : 1e-3; }) == 4);
    CHECK(g.candidates() == std::vector<int>{8, 4, 2, 1});
    ThreadGovernor one(quick);
    CHECK(drive(one, 1, 50, [](int) { return 1e-3; }) == 1);
    CHECK(one.decisions() == 0);
}

TEST_CASE("thread governor: re-times at once when the chosen count slows down, and every hold_s") {
    // Two threads are faster until step 300, when the machine fills up and they collapse.
    ThreadGovernor g(quick);
    int step = 0;
    const auto machine = [&](int t) {
        ++step;
        if (step < 300) return t == 2 ? 0.5e-3 : 1.0e-3;
        return t == 2 ? 5.0e-3 : 1.0e-3;
    };
    CHECK(drive(g, 2, 299, machine) == 2);
    const auto before = g.decisions();
    CHECK(drive(g, 2, 60, machine) == 1);  // within a few windows, not after hold_s
    CHECK(g.decisions() == before + 1);

    // Held on one thread, the machine frees up again: the next re-timing (hold_s = 1 s of steps)
    // goes back to two; one thread's steps did not slow down, so only the hold brings it.
    int later = 0;
    const auto freed = [&](int t) {
        ++later;
        return t == 2 ? 0.5e-3 : 1.0e-3;
    };
    CHECK(drive(g, 2, 500, freed) == 1);  // 0.5 s held: not yet
    CHECK(drive(g, 2, 700, freed) == 2);
}

TEST_CASE("thread governor: the hold doubles while the choice stays, from first_hold_s up to hold_s") {
    // A timing round takes about 22 ms here (an untimed step and a 10 ms window on two threads,
    // then on one); holds of 0.1, 0.2, 0.4, then 0.8 s: decisions at about 0.02, 0.14, 0.37,
    // 0.79, 1.61 and 2.43 s.
    ThreadGovernor g({.window_s = 0.01, .window_steps = 4, .first_hold_s = 0.1, .hold_s = 0.8});
    const auto machine = [](int t) { return t == 2 ? 0.5e-3 : 1.0e-3; };
    drive_for(g, 2, 0.05, machine);
    CHECK(g.decisions() == 1);
    drive_for(g, 2, 0.75, machine);  // at 0.8 s: decided after holds of 0.1, 0.2 and 0.4 s
    CHECK(g.decisions() == 4);
    drive_for(g, 2, 1.7, machine);  // at 2.5 s: two holds of 0.8 s
    CHECK(g.decisions() == 6);
    CHECK(g.chosen() == 2);
}

TEST_CASE("thread governor: bad settings are refused by name") {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH_AS(ThreadGovernor({.window_s = nan}), doctest::Contains("window_s"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.window_s = -1.0}), doctest::Contains("window_s"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.window_steps = 0}), doctest::Contains("window_steps"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.first_hold_s = inf}), doctest::Contains("first_hold_s"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.hold_s = nan}), doctest::Contains("hold_s"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.slowdown = 0.5}), doctest::Contains("slowdown"), InvalidArgument);
    CHECK_THROWS_WITH_AS(ThreadGovernor({.prefer_fewer = nan}), doctest::Contains("prefer_fewer"), InvalidArgument);
    CHECK_NOTHROW(ThreadGovernor({.window_s = 0.0, .window_steps = 1, .first_hold_s = 0.0, .hold_s = 0.0}));
}

// The opt-out of engine/thread_tuning.hpp: off leaves every model on its own count. (On is not
// started here: without OMP_WAIT_POLICY set it re-executes the program.)
TEST_CASE("thread tuning: CRACKLE_THREAD_TUNING=off is the one opt-out") {
    const auto before = default_thread_use();
    ::unsetenv("CRACKLE_THREAD_TUNING");
    CHECK(thread_tuning_from_environment() == ThreadTuning::on);
    for (const char* off : {"off", "0", "fixed"}) {
        ::setenv("CRACKLE_THREAD_TUNING", off, 1);
        CHECK(thread_tuning_from_environment() == ThreadTuning::off);
    }
    ::setenv("CRACKLE_THREAD_TUNING", "on", 1);
    CHECK(thread_tuning_from_environment() == ThreadTuning::on);
    ::unsetenv("CRACKLE_THREAD_TUNING");
    default_thread_use() = ThreadUse::fastest;
    start_thread_tuning(2, ThreadTuning::off);
    CHECK(default_thread_use() == ThreadUse::fixed);
    if (std::getenv("OMP_WAIT_POLICY") != nullptr) {  // as ctest runs it: no re-exec
        start_thread_tuning(2, ThreadTuning::on);
        CHECK(default_thread_use() == ThreadUse::fastest);
    }
    default_thread_use() = before;
}
