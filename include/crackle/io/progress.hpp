#pragma once
// Progress lines for long runs, throttled by wall time so reporting costs nothing even when
// update() is called every step:
//   [compression]  45.0 %  step 450000/1000000  2.3 Ms/s  ETA 12 s  stress=41.2 MPa
// On a terminal the line is redrawn in place; into a file or pipe (batch jobs, logs) every
// report is a whole line, so logs contain no carriage returns.
#include "crackle/core/error.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>

namespace crackle::io {

struct ProgressOptions {
    double interval_s = 2.0;         // at most one report per interval (plus the final one)
    bool quiet = false;              // print nothing at all
    std::optional<bool> tty{};       // redraw in place; default: whether the output is a terminal
    std::function<double()> clock{}; // wall seconds; default steady_clock (tests pass a fake)
};

class Progress {
public:
    // total_steps = 0 means unknown: no percentage or ETA. Steps count from 0.
    Progress(std::string label, long total_steps, std::FILE* out = stderr, ProgressOptions opt = {})
        : Progress(std::move(label), total_steps, std::move(opt),
                   [out](std::string_view s) {
                       if (!out) return;  // a null stream is a quiet one
                       std::fwrite(s.data(), 1, s.size(), out);
                       std::fflush(out);
                   },
                   out && isatty(fileno(out)) != 0) {}

    Progress(std::string label, long total_steps, std::ostream& out, ProgressOptions opt = {})
        : Progress(std::move(label), total_steps, std::move(opt),
                   [&out](std::string_view s) { out.write(s.data(), static_cast<std::streamsize>(s.size())).flush(); },
                   (&out == &std::cerr || &out == &std::clog) ? isatty(2) != 0
                   : &out == &std::cout                       ? isatty(1) != 0
                                                              : false) {}

    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    ~Progress() {
        if (open_line_) sink_("\n");  // leave the terminal on a fresh line
    }

    // Call as often as you like; prints when interval_s has passed since the last report, and
    // once when step reaches total. `extra` is appended (e.g. "stress=41.2 MPa").
    void update(long step, std::string_view extra = {}) {
        last_step_ = step;
        if (quiet_ || finished_) return;
        const double t = now();
        const bool done = total_ > 0 && step >= total_;
        if (!done && t - last_print_ < interval_) return;
        emit(line(step, extra, t), done);
    }

    // Prints the final report now (once), whatever the interval.
    void finish(std::string_view extra = {}) {
        if (quiet_ || finished_) return;
        emit(line(last_step_, extra, now()), true);
    }

    void quiet(bool q) { quiet_ = q; }
    int reports() const { return reports_; }

    // The text of a report at `step` and wall time `t` (seconds on the options' clock).
    std::string line(long step, std::string_view extra, double t) const {
        const double elapsed = t - start_;
        const double rate = elapsed > 0 ? static_cast<double>(step) / elapsed : 0.0;
        std::string s = fmt::format("[{}]", label_);
        if (total_ > 0)
            s += fmt::format("  {:5.1f} %  step {}/{}", 100.0 * static_cast<double>(step) / static_cast<double>(total_),
                             step, total_);
        else
            s += fmt::format("  step {}", step);
        if (rate > 0) {
            s += "  " + format_rate(rate);
            if (total_ > 0 && step < total_) s += "  ETA " + format_duration(static_cast<double>(total_ - step) / rate);
        }
        if (total_ > 0 && step >= total_) s += "  in " + format_duration(elapsed);
        if (!extra.empty()) s += fmt::format("  {}", extra);
        return s;
    }

    static std::string format_rate(double steps_per_s) {
        const char* prefix[] = {"", "k", "M", "G", "T"};
        int k = 0;
        while (steps_per_s >= 1000.0 && k < 4) steps_per_s /= 1000.0, ++k;
        return fmt::format("{:.3g} {}s/s", steps_per_s, prefix[k]);
    }

    static std::string format_duration(double s) {
        if (!std::isfinite(s) || s < 0) return "?";
        if (s < 60) return fmt::format("{:.0f} s", s);
        const long total = std::lround(s);
        if (total < 3600) return fmt::format("{} min {:02} s", total / 60, total % 60);
        return fmt::format("{} h {:02} min", total / 3600, (total % 3600) / 60);
    }

private:
    Progress(std::string label, long total, ProgressOptions opt, std::function<void(std::string_view)> sink,
             bool detected_tty)
        : label_(std::move(label)), total_(total), interval_(opt.interval_s), quiet_(opt.quiet),
          tty_(opt.tty.value_or(detected_tty)), clock_(std::move(opt.clock)), sink_(std::move(sink)) {
        if (total_ < 0) throw_invalid("Progress total_steps", static_cast<double>(total_), "must be >= 0 (0: unknown)");
        require_non_negative("ProgressOptions::interval_s", interval_);
        start_ = last_print_ = now();
    }

    double now() const {
        if (clock_) return clock_();
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    }

    void emit(const std::string& text, bool final_report) {
        if (tty_) {
            // \r and erase-to-end-of-line: redraw in place; the final report keeps its line.
            sink_("\r" + text + "\x1b[K" + (final_report ? "\n" : ""));
            open_line_ = !final_report;
        } else {
            sink_(text + "\n");
        }
        last_print_ = now();
        finished_ = final_report;
        ++reports_;
    }

    std::string label_;
    long total_;
    double interval_;
    bool quiet_;
    bool tty_;
    std::function<double()> clock_;
    std::function<void(std::string_view)> sink_;
    double start_ = 0.0, last_print_ = 0.0;
    long last_step_ = 0;
    bool finished_ = false, open_line_ = false;
    int reports_ = 0;
};

}  // namespace crackle::io
