#pragma once
// Checkpoint and resume for the examples that run long load tests:
//   prog ... --checkpoint-every 20000     a checkpoint in <out>/checkpoint.bin every N steps
//   prog --resume <out>                   continue that run with the options it started with
// The options a run started with are kept in <out>/arguments.txt; --resume replays them
// (run_main does, before parsing), so a resumed run cannot differ from the one it continues.
// SIGINT and SIGTERM ask the run to write a last checkpoint and stop: the summary then says
// "complete": false and how to continue, and the program exits 2. A second signal kills.
//
//   examples::CheckpointCli ck;  examples::add_checkpoint_options(app, ck);
//   auto run = examples::open_run_folder(c.out, app.get_name(), ck);
//   opt.checkpoint = examples::checkpoint_options(ck, run);
#include "crackle/experiment/start_state.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/run_folder.hpp"
#include "crackle/protocol/load_test.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace examples {

inline constexpr const char* arguments_file = "arguments.txt";
inline constexpr const char* checkpoint_file = "checkpoint.bin";

struct CheckpointCli {
    std::int64_t every = 0;
    std::string resume;  // the run folder to continue; empty: a fresh run
};

inline void add_checkpoint_options(CLI::App& app, CheckpointCli& c) {
    app.add_option("--checkpoint-every", c.every, "write the run's whole state every N steps (0: only on SIGINT/SIGTERM)")
        ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 62))
        ->capture_default_str();
    app.add_option("--resume", c.resume, "continue the run in this folder from its last checkpoint, with the options "
                                         "it started with (give no other option)");
}

namespace detail {
inline volatile std::sig_atomic_t stop_requested = 0;
extern "C" inline void request_stop(int) { stop_requested = 1; }
inline std::vector<std::string>& original_arguments() {
    static std::vector<std::string> a;
    return a;
}
}  // namespace detail

// The command line to parse: argv itself, or for `prog --resume DIR` the arguments the run in
// DIR started with (its --out replaced by DIR) followed by --resume DIR. Throws
// InvalidArgument when --resume comes with other options or DIR holds no arguments file.
inline std::vector<std::string> arguments_to_parse(int argc, char** argv, const CLI::App& app) {
    std::vector<std::string> a(argv, argv + argc);
    std::size_t at = a.size();
    for (std::size_t i = 1; i < a.size(); ++i)
        if (a[i] == "--resume" || a[i].rfind("--resume=", 0) == 0) at = i;
    if (at == a.size() || app.get_option_no_throw("--resume") == nullptr) {
        detail::original_arguments() = a;
        return a;
    }
    const std::string dir = a[at] == "--resume" ? (at + 1 < a.size() ? a[at + 1] : "") : a[at].substr(9);
    const std::size_t used = a[at] == "--resume" ? 2 : 1;
    if (a.size() != 1 + used)
        throw crackle::InvalidArgument(fmt::format("--resume {}: give no other option; the run continues with the "
                                                   "options it started with ({}/{})", dir, dir, arguments_file));
    const auto file = std::filesystem::path(dir) / arguments_file;
    if (!std::filesystem::exists(file))
        throw crackle::InvalidArgument(fmt::format("--resume {}: no {} there: not a run started with checkpoints",
                                                   dir, file.string()));
    std::vector<std::string> kept;
    const std::string text = crackle::io::read_text_file(file);
    for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
        kept.push_back(text.substr(begin, end - begin));
    std::vector<std::string> r{a[0]};
    for (std::size_t i = 0; i < kept.size(); ++i) {
        if (kept[i] == "--out") ++i;  // the folder is DIR now, wherever the run was started from
        else if (kept[i].rfind("--out=", 0) != 0) r.push_back(kept[i]);
    }
    for (const char* extra : {"--out", dir.c_str(), "--resume", dir.c_str()}) r.emplace_back(extra);
    detail::original_arguments() = r;
    return r;
}

// Adds the values that options left at their defaults resolved to (as `flag value`, exactly)
// to the arguments kept for --resume. Call it before checkpoint_options: a later build whose
// defaults moved then continues the run as it started, where the checkpoint's own record of
// the settings would refuse it.
inline void keep_resolved_defaults(const CLI::App& app, std::initializer_list<std::pair<const char*, double>> values) {
    auto& kept = detail::original_arguments();
    for (const auto& [flag, value] : values)
        if (app.count(flag) == 0) kept.push_back(flag), kept.push_back(fmt::format("{}", value));
}

// A fresh run folder, or with --resume the folder being continued (its files stay); refused when
// a live run holds it or it overlaps one of the run's `inputs` (io/run_inputs.hpp).
inline crackle::io::RunFolder open_run_folder(const std::string& out, std::string_view program, const CheckpointCli& c,
                                              const crackle::io::RunInputs& inputs = {}) {
    if (c.resume.empty()) return crackle::io::RunFolder(out, program, inputs);
    return crackle::io::RunFolder(out, program, crackle::io::RunFolder::Continue{}, inputs);
}

// SIGINT and SIGTERM set the flag returned (a run then writes a last checkpoint and stops);
// a second signal ends the program at once.
inline const volatile std::sig_atomic_t* install_stop_handler() {
    struct sigaction sa {};
    sa.sa_handler = detail::request_stop;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    return &detail::stop_requested;
}

// The load test's checkpoint options for this run; installs the SIGINT/SIGTERM handler and,
// for a fresh run, keeps its arguments for --resume.
inline crackle::protocol::CheckpointOptions checkpoint_options(const CheckpointCli& c, const crackle::io::RunFolder& run) {
    crackle::protocol::CheckpointOptions o;
    o.every = c.every;
    o.file = run.file(checkpoint_file);
    o.stop_flag = install_stop_handler();
    if (!c.resume.empty()) {
        o.resume_from = o.file;
    } else {
        std::string text;
        for (std::size_t i = 1; i < detail::original_arguments().size(); ++i) {
            const auto& arg = detail::original_arguments()[i];
            if (arg.find('\n') != std::string::npos)
                throw crackle::InvalidArgument("an argument holds a line break: it cannot be kept for --resume");
            text += arg + '\n';
        }
        crackle::io::write_file_atomically(run.file(arguments_file), text);
    }
    return o;
}

// For a run that someone else starts again in the same folder (a sweep's case): checkpoints in
// `dir` every `every` steps, continued when the ones there read whole (start state, and the load
// test's when there is one), else a fresh run: damaged ones are removed, with a note on stderr.
inline crackle::protocol::CheckpointOptions case_checkpoint(const std::filesystem::path& dir, std::int64_t every) {
    namespace fs = std::filesystem;
    crackle::protocol::CheckpointOptions o;
    o.every = every;
    o.file = dir / checkpoint_file;
    o.stop_flag = install_stop_handler();
    const auto start = crackle::experiment::start_checkpoint(o.file);
    if (!fs::exists(start)) return o;
    try {
        crackle::io::read_checkpoint(start);
        if (fs::exists(o.file)) crackle::io::read_checkpoint(o.file);
        o.resume_from = o.file;
    } catch (const crackle::io::CheckpointError& e) {
        fmt::print(stderr, "{}: the run starts again\n", e.what());
        fs::remove(start), fs::remove(o.file);
    }
    return o;
}

// The problem an interrupted run reports.
inline std::string interrupted_problem(std::int64_t step, const crackle::io::RunFolder& run) {
    return fmt::format("interrupted by a signal at step {}; its state is in {}: continue with --resume {}", step,
                       run.file(checkpoint_file).string(), run.dir().string());
}

}  // namespace examples
