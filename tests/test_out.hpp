#pragma once
// A test's own output folder under CRACKLE_TEST_OUT (set by ctest; "test_out" when a test
// program is run by hand): test_dir keeps what is there, fresh_test_dir empties it first.
#include <cstdlib>
#include <filesystem>
#include <string_view>

namespace crackle::test {

inline std::filesystem::path test_dir(std::string_view name) {
    const char* base = std::getenv("CRACKLE_TEST_OUT");
    const auto dir = std::filesystem::path(base && *base ? base : "test_out") / name;
    std::filesystem::create_directories(dir);
    return dir;
}

inline std::filesystem::path fresh_test_dir(std::string_view name) {
    const auto dir = test_dir(name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace crackle::test
