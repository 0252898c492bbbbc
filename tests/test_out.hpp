#pragma once
// A test's own empty output folder under CRACKLE_TEST_OUT (set by ctest; "test_out" when a
// test program is run by hand).
#include <cstdlib>
#include <filesystem>
#include <string_view>

namespace crackle::test {

inline std::filesystem::path fresh_test_dir(std::string_view name) {
    const char* base = std::getenv("CRACKLE_TEST_OUT");
    const auto dir = std::filesystem::path(base ? base : "test_out") / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace crackle::test
