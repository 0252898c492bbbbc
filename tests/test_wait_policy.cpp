// The wait policy an example picks before it starts its threads (engine/wait_policy.hpp):
// short spins when the run's cores are idle, passive waiting when they are taken.
#include "crackle/engine/wait_policy.hpp"

#include <doctest/doctest.h>

#include <string>
#include <thread>

using namespace crackle;

TEST_CASE("wait policy: spin on idle cores, passive on busy ones") {
    const auto name = [](WaitPolicy p) { return std::string(p.variable) + "=" + p.value; };
    CHECK(name(wait_policy_for(0.0, 2, 2)) == "GOMP_SPINCOUNT=10000");
    CHECK(name(wait_policy_for(0.4, 2, 2)) == "GOMP_SPINCOUNT=10000");  // a shell, a monitor
    CHECK(name(wait_policy_for(1.0, 2, 2)) == "OMP_WAIT_POLICY=passive");
    CHECK(name(wait_policy_for(2.0, 2, 2)) == "OMP_WAIT_POLICY=passive");
    CHECK(name(wait_policy_for(6.0, 16, 8)) == "GOMP_SPINCOUNT=10000");  // 8 of 16 cores free enough
    CHECK(name(wait_policy_for(12.0, 16, 8)) == "OMP_WAIT_POLICY=passive");
    CHECK(name(wait_policy_for(5.0, 2, 1)) == "GOMP_SPINCOUNT=10000");  // one thread never waits
}

TEST_CASE("wait policy: the busy cores are read from /proc/stat") {
    const double busy = busy_cores(std::chrono::milliseconds(50));
    const unsigned hw = std::thread::hardware_concurrency();
    MESSAGE("busy cores " << busy << " of " << hw);
    CHECK(busy >= 0.0);
    CHECK(busy <= hw + 0.5);
}
