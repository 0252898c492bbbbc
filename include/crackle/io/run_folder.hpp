#pragma once
// A run's output folder that cannot be mistaken for something it is not:
//   - a RUNNING marker (pid, start time, program) is written before anything else and removed
//     last, so a folder left by a killed run says so; the run holds an exclusive lock on it
//     (run_lock.hpp), so a second run or a resume into a folder in use is refused with its pid;
//   - a folder that overlaps one of the run's inputs is refused (run_inputs.hpp);
//   - an earlier run's files are moved aside to "<dir>.previous" first, so a rerun never leaves
//     an old summary beside a new partial CSV;
//   - summary.json (written atomically) carries "complete": true only from finish(); a run that
//     failed says "complete": false and why.
// Readers of another run's output call require_complete_run(dir) before trusting it.
// CONTRACT: a finished run folder holds summary.json whose flat object has "complete": true,
// and no RUNNING marker.
#include "crackle/io/file.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/run_inputs.hpp"
#include "crackle/io/run_lock.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>

namespace crackle::io {

inline constexpr const char* run_summary_name = "summary.json";

namespace detail {
inline bool is_empty_dir(const std::filesystem::path& d) {
    return std::filesystem::is_directory(d) && std::filesystem::directory_iterator(d) == std::filesystem::directory_iterator();
}
// Only folders a run wrote are ever moved or removed: never a user's folder given as --out.
inline bool looks_like_run_folder(const std::filesystem::path& d) {
    return std::filesystem::exists(d / run_marker_name) || std::filesystem::exists(d / run_summary_name);
}
inline std::string utc_now() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}
}  // namespace detail

class RunFolder {
public:
    // Creates `dir` (an existing earlier run folder is first renamed to "<dir>.previous",
    // replacing an older one) and writes the RUNNING marker, locked. Throws RunFolderError for a
    // non-empty folder that no run wrote, a folder a live run holds, a folder that overlaps one
    // of `inputs`, and for an empty path.
    explicit RunFolder(std::filesystem::path dir, std::string_view program = "crackle", const RunInputs& inputs = {})
        : dir_(std::move(dir)) {
        namespace fs = std::filesystem;
        if (dir_.empty()) throw RunFolderError("run folder: the output folder path is empty");
        refuse_output_over_inputs(dir_, inputs);
        if (fs::exists(dir_) && !fs::is_directory(dir_))
            throw RunFolderError(fmt::format("run folder '{}': exists and is not a folder", dir_.string()));
        if (fs::exists(dir_) && !detail::is_empty_dir(dir_)) {
            if (!detail::looks_like_run_folder(dir_))
                throw RunFolderError(fmt::format(
                    "run folder '{}': not empty and not an earlier run's folder (no {} or {}); "
                    "give an empty or new folder",
                    dir_.string(), run_summary_name, run_marker_name));
            // Held while the folder moves aside, so that no live run's folder is ever moved and
            // two runs starting together cannot both move it. A killed run's marker goes along.
            const bool killed_run = fs::exists(dir_ / run_marker_name);
            RunLock earlier(dir_, killed_run ? std::nullopt
                                             : std::optional<std::string_view>(fmt::format(
                                                   "pid {}\nmoving to .previous\nprogram {}\n", getpid(), program)));
            previous_ = previous_path();
            try {
                move_aside();
            } catch (...) {  // the finished folder stays as it was: without a marker
                std::error_code ignored;
                if (!killed_run) fs::remove(dir_ / run_marker_name, ignored);
                throw;
            }
            if (!killed_run) fs::remove(previous_ / run_marker_name);
        }
        fs::create_directories(dir_);
        lock_ = RunLock(dir_, fmt::format("pid {}\nstarted {}\nprogram {}\n", getpid(), detail::utc_now(), program));
    }
    // Continues the unfinished run in `dir` (a resume from its checkpoint): its files stay and
    // the RUNNING marker is written again, locked. Refuses a folder no run wrote, a finished
    // run, a run still going on (its lock held), and a folder that overlaps one of `inputs`.
    struct Continue {};
    RunFolder(std::filesystem::path dir, std::string_view program, Continue, const RunInputs& inputs = {})
        : dir_(std::move(dir)) {
        if (!std::filesystem::is_directory(dir_) || !detail::looks_like_run_folder(dir_))
            throw RunFolderError(fmt::format("run folder '{}': no earlier run there to continue", dir_.string()));
        refuse_output_over_inputs(dir_, inputs);
        if (!std::filesystem::exists(dir_ / run_marker_name) && std::filesystem::exists(dir_ / run_summary_name)) {
            const auto n = parse_flat_json(read_text_file(dir_ / run_summary_name), (dir_ / run_summary_name).string());
            if (const auto it = n.find("complete"); it != n.end() && it->second == 1.0)
                throw RunFolderError(fmt::format("run folder '{}': the run there is complete; nothing to continue",
                                                 dir_.string()));
        }
        lock_ = RunLock(dir_, fmt::format("pid {}\nresumed {}\nprogram {}\n", getpid(), detail::utc_now(), program));
    }
    RunFolder(const RunFolder&) = delete;
    RunFolder& operator=(const RunFolder&) = delete;

    // Left unfinished (an exception on its way out): says so in the summary, drops the marker.
    ~RunFolder() {
        if (done_) return;
        try {
            JsonSummary s;
            fail("the program stopped with an error before the run finished (see its message)", s);
        } catch (...) {  // nothing more can be said from a destructor; the marker stays
        }
    }

    const std::filesystem::path& dir() const { return dir_; }
    std::filesystem::path file(std::string_view name) const { return dir_ / name; }
    // Where the earlier run's files went; empty when there were none.
    const std::filesystem::path& previous() const { return previous_; }

    // The run reached its target: summary.json with "complete": true, then the marker goes.
    // A summary with a non-finite value its key did not declare may be empty is no result:
    // it is written "complete": false naming the keys, and RunFolderError is thrown.
    void finish(JsonSummary summary) {
        if (const auto bad = summary.undeclared_nonfinite_keys(); !bad.empty()) {
            const auto why = fmt::format("the run ended, but its summary has no finite value for {}", fmt::join(bad, ", "));
            fail(why, std::move(summary));
            throw RunFolderError(fmt::format("run folder '{}': {}", dir_.string(), why));
        }
        summary.set("complete", true);
        close(summary);
    }

    // The run ended without reaching its target: summary.json with "complete": false and the reason.
    void fail(std::string_view reason, JsonSummary summary) {
        summary.set("complete", false).set("failure", reason);
        close(summary);
    }

private:
    void move_aside() {
        namespace fs = std::filesystem;
        if (fs::exists(previous_)) {
            if (!detail::is_empty_dir(previous_) && !detail::looks_like_run_folder(previous_))
                throw RunFolderError(fmt::format("run folder '{}': '{}' is in the way and no run wrote it",
                                                 dir_.string(), previous_.string()));
            if (const auto holder = run_lock_holder(previous_))
                throw RunFolderError(fmt::format("run folder '{}': '{}' is in use by another run ({})", dir_.string(),
                                                 previous_.string(), *holder));
            fs::remove_all(previous_);
        }
        fs::rename(dir_, previous_);
    }
    std::filesystem::path previous_path() const {
        auto p = dir_.lexically_normal();
        if (p.filename().empty()) p = p.parent_path();  // "out/run/" -> "out/run"
        p += ".previous";
        return p;
    }
    void close(const JsonSummary& summary) {
        summary.write(dir_ / run_summary_name);
        done_ = true;
        lock_.remove_marker();
    }

    std::filesystem::path dir_;
    std::filesystem::path previous_;
    RunLock lock_;
    bool done_ = false;
};

// Throws RunFolderError naming the folder and what is missing unless `dir` is a finished run
// folder (see CONTRACT above); returns its summary's numbers.
inline std::map<std::string, double> require_complete_run(const std::filesystem::path& dir) {
    namespace fs = std::filesystem;
    const auto refuse = [&](std::string_view why) {
        return RunFolderError(fmt::format("'{}' is not a finished run: {}", dir.string(), why));
    };
    if (!fs::is_directory(dir)) throw refuse("no such folder");
    if (fs::exists(dir / run_marker_name)) {
        if (const auto holder = run_lock_holder(dir))
            throw refuse(fmt::format("its {} marker is still there ({}): the run is going on", run_marker_name, *holder));
        throw refuse(fmt::format("its {} marker is still there ({}): the run was killed", run_marker_name,
                                 detail::one_line(read_text_file(dir / run_marker_name))));
    }
    if (!fs::exists(dir / run_summary_name)) throw refuse(fmt::format("it has no {}", run_summary_name));
    const auto text = read_text_file(dir / run_summary_name);
    const auto numbers = parse_flat_json(text, (dir / run_summary_name).string());
    const auto it = numbers.find("complete");
    if (it == numbers.end()) throw refuse(fmt::format("its {} has no \"complete\" key", run_summary_name));
    if (it->second != 1.0) {
        const auto texts = parse_flat_json_strings(text, (dir / run_summary_name).string());
        const auto why = texts.find("failure");
        throw refuse(fmt::format("its {} says \"complete\": false ({})", run_summary_name,
                                 why != texts.end() ? why->second : "no reason given"));
    }
    return numbers;
}

}  // namespace crackle::io
