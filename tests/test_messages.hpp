#pragma once
// What a call throws, as text: the error tests check that a message names the bad parameter
// and its value. Catching only `Expected` lets a test insist on the exception's type (an
// InvalidArgument, say): anything else propagates and fails the test case.
#include <exception>
#include <string>

namespace crackle::test {

template <class Expected = std::exception, class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const Expected& e) {
        return e.what();
    }
    return "(nothing thrown)";
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace crackle::test
