#pragma once
// What a sweep is: an ordered list of cases, each one run of a program with arguments that
// writes into its own folder <sweep folder>/<id>. The argument text "{out}" is replaced by
// that folder when the case is launched, so a program learns where to write.
//
// A program can be both the driver and the case: self_case() names this executable with a
// hidden first argument, and case_invocation() recognises it in main():
//
//   int main(int argc, char** argv) {
//       if (auto args = crackle::sweep::case_invocation(argc, argv)) return run_one_case(*args);
//       crackle::sweep::Sweep s{"out/study"};
//       s.add(crackle::sweep::self_case("seed1", {"--seed", "1", "--out", "{out}"}));
//       return crackle::sweep::run(s, {}).exit_code();
//   }
#include "crackle/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <utility>
#include <vector>

namespace crackle::sweep {

struct Case {
    std::string id;                 // file-name safe: letters, digits, '.', '_', '-'; not starting with '.'
    std::filesystem::path program;  // a path (with '/') is used as it is; a bare name is searched on PATH
    std::vector<std::string> args;  // "{out}" anywhere in an argument becomes the case folder
};

// The placeholder replaced by the case folder in a case's arguments.
inline constexpr std::string_view out_placeholder = "{out}";
// The hidden first argument that makes a program run one case instead of a sweep.
inline constexpr std::string_view case_flag = "--crackle-sweep-case";

// Names the runner writes into the sweep folder; no case may take them.
inline constexpr std::array<std::string_view, 6> reserved_names = {"table.csv", "timings.csv", "failures.csv",
                                                                   "sweep_status.json", "summary.json", "RUNNING"};

inline void validate_case_id(std::string_view id) {
    if (id.empty()) throw InvalidArgument("sweep case id is empty: it names the case's folder");
    const bool safe = std::all_of(id.begin(), id.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
               c == '-';
    });
    if (!safe || id.front() == '.')
        throw InvalidArgument(fmt::format(
            "invalid sweep case id '{}': use letters, digits, '.', '_' and '-' only, not starting with '.'", id));
    for (std::string_view r : reserved_names)
        if (id == r || id.starts_with(std::string(r) + "."))
            throw InvalidArgument(fmt::format("invalid sweep case id '{}': the sweep writes a file of that name", id));
}

class Sweep {
public:
    explicit Sweep(std::filesystem::path folder) : folder_(std::move(folder)) {
        if (folder_.empty()) throw InvalidArgument("sweep folder is empty: name the folder the cases write into");
    }

    // Appends a case; the order of add() calls is the order of the rows of table.csv.
    // Throws InvalidArgument for a bad or duplicate id, an empty program, or arguments that
    // never mention "{out}" (the case could not know where to write its summary).
    Sweep& add(Case c) {
        validate_case_id(c.id);
        if (c.program.empty()) throw InvalidArgument(fmt::format("sweep case '{}': program is empty", c.id));
        const bool has_out = std::any_of(c.args.begin(), c.args.end(),
                                         [](const std::string& a) { return a.find(out_placeholder) != a.npos; });
        if (!has_out)
            throw InvalidArgument(fmt::format(
                "sweep case '{}': no argument contains \"{}\", so the case cannot know its folder", c.id,
                out_placeholder));
        if (!ids_.insert(c.id).second) throw InvalidArgument(fmt::format("sweep case id '{}' is used twice", c.id));
        cases_.push_back(std::move(c));
        return *this;
    }

    const std::filesystem::path& folder() const { return folder_; }
    const std::vector<Case>& cases() const { return cases_; }
    std::size_t size() const { return cases_.size(); }
    std::filesystem::path case_dir(std::size_t i) const { return folder_ / cases_.at(i).id; }

private:
    std::filesystem::path folder_;
    std::vector<Case> cases_;
    std::unordered_set<std::string> ids_;
};

// The arguments with "{out}" replaced by `dir`.
inline std::vector<std::string> expand_args(const Case& c, const std::filesystem::path& dir) {
    std::vector<std::string> out;
    out.reserve(c.args.size());
    const std::string d = dir.string();
    for (std::string a : c.args) {
        for (std::size_t p = a.find(out_placeholder); p != a.npos; p = a.find(out_placeholder, p + d.size()))
            a.replace(p, out_placeholder.size(), d);
        out.push_back(std::move(a));
    }
    return out;
}

// This executable's path (Linux /proc/self/exe); throws if it cannot be read.
inline std::filesystem::path self_executable() {
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot find this program's path from /proc/self/exe: " + ec.message());
    return p;
}

// A case that runs this same program with the hidden flag, then `args`.
inline Case self_case(std::string id, std::vector<std::string> args) {
    args.insert(args.begin(), std::string(case_flag));
    return Case{std::move(id), self_executable(), std::move(args)};
}

// When this process was launched as a case (argv[1] is the hidden flag): the arguments after
// the flag. Otherwise nothing: the program is the driver.
inline std::optional<std::vector<std::string>> case_invocation(int argc, const char* const* argv) {
    if (argc < 2 || argv[1] != case_flag) return std::nullopt;
    return std::vector<std::string>(argv + 2, argv + argc);
}

}  // namespace crackle::sweep
