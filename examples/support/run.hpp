#pragma once
// main() of every example: parse, run, and an exit code that tells the truth.
//   0  the run reached its target (its summary.json says "complete": true)
//   1  refused or stopped by an error (bad input, unreadable file, ...), with the message
//   2  the run ended without reaching its target, with the reason
//   a command line CLI11 refuses is bad input too: 1 (--help exits 0).
#include "checkpoint.hpp"
#include "cli.hpp"
#include "png.hpp"

#include "crackle/engine/thread_tuning.hpp"
#include "crackle/io/run_folder.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <string>
#include <vector>

#include <unistd.h>

namespace examples {

// Thrown when a run finished its loop but not its job (no elastic window, target missed, ...).
class RunFailed : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A file system failure in words, with the paths it concerns ("cannot use 'out/x' (and
// 'out/x.previous'): Permission denied; check the folder given"), instead of the library's raw
// "filesystem error: cannot rename: ..." text.
inline std::string describe(const std::filesystem::filesystem_error& e) {
    std::string paths = fmt::format("'{}'", e.path1().string());
    if (!e.path2().empty()) paths += fmt::format(" (and '{}')", e.path2().string());
    return fmt::format("cannot use {}: {}; check the folder or file given (--out, --parameters, --packing, --resume)",
                       paths, e.code().message());
}

// Parses the command line into `app`'s options, then calls run(). Prints errors as
// "<program>: error: ..." or "<program>: failed: ..." on stderr.
template <class Fn>
int run_main(int argc, char** argv, CLI::App& app, Fn&& run) {
    // The wait policy and the governor (engine/thread_tuning.hpp); CRACKLE_THREAD_TUNING=off
    // turns both off, --thread-use fixed the governor alone.
    crackle::start_thread_tuning(crackle::default_threads());
    const std::string name = app.get_name().empty() ? "example" : app.get_name();
    try {
        const auto args = arguments_to_parse(argc, argv, app);  // --resume DIR: the run's own options
        std::vector<const char*> v;
        for (const auto& a : args) v.push_back(a.c_str());
        check_numbers_strictly(app);
        app.parse(static_cast<int>(v.size()), v.data());
    } catch (const CLI::ParseError& e) {
        return command_line_exit(app, e);
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", name, e.what());
        return 1;
    }
    try {
        install_rsvg_converter();  // PNG copies where rsvg-convert exists
        run();
        return 0;
    } catch (const RunFailed& e) {
        fmt::print(stderr, "{}: failed: {}\n", name, e.what());
        return 2;
    } catch (const std::filesystem::filesystem_error& e) {
        fmt::print(stderr, "{}: error: {}\n", name, describe(e));
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", name, e.what());
        return 1;
    }
}

// Ends a run: with no problems, summary.json "complete": true; otherwise "complete": false
// with the problems, and RunFailed so that main exits 2 with them.
inline void conclude(crackle::io::RunFolder& run, crackle::io::JsonSummary summary,
                     const std::vector<std::string>& problems) {
    if (problems.empty()) return run.finish(std::move(summary));
    std::string why;
    for (const auto& p : problems) why += (why.empty() ? "" : "; ") + p;
    run.fail(why, std::move(summary));
    throw RunFailed(why);
}

}  // namespace examples
