#pragma once
// SIGINT and SIGTERM to a sweep process: counted, not fatal, so that the sweep can pass them on
// to its cases (each writes its last checkpoint), wait for them and say it was interrupted.
// Installed once for the process's life (a sweep driver runs several sweeps, one per stage, and
// a signal between two must not kill it); a driver checks stop_signals_received() between them.
#include <fmt/format.h>

#include <signal.h>

#include <csignal>
#include <cstddef>
#include <cstring>
#include <string>

namespace crackle::sweep {

namespace detail {
inline volatile std::sig_atomic_t stop_count = 0;
inline volatile std::sig_atomic_t stop_signal = 0;
extern "C" inline void count_stop_signal(int sig) {
    stop_signal = sig;
    stop_count = stop_count + 1;
}
}  // namespace detail

inline void install_stop_handlers() {
    struct sigaction sa {};
    sa.sa_handler = detail::count_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

inline std::size_t stop_signals_received() { return static_cast<std::size_t>(detail::stop_count); }

// "interrupted by signal 15 (Terminated)"; empty before any signal.
inline std::string stop_reason() {
    if (detail::stop_count == 0) return {};
    const char* name = strsignal(detail::stop_signal);
    return fmt::format("interrupted by signal {} ({})", static_cast<int>(detail::stop_signal), name ? name : "unknown");
}

}  // namespace crackle::sweep
