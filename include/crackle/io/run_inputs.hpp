#pragma once
// A run's output folder must not overlap what it reads: a rerun moves its folder aside to
// "<out>.previous" (run_folder.hpp), which would take inputs inside it along, and writing into an
// input folder mixes outputs with the files they came from. So --out equal to, containing, or
// inside an input (--parameters DIR, the folder of --packing FILE, a resume source) is refused.
//
//   io::refuse_output_over_inputs("out/x", {{"--parameters", "data/parameters"}});
#include "crackle/io/run_lock.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace crackle::io {

struct RunInput {
    std::string option;          // as the user typed it: "--parameters"
    std::filesystem::path path;  // a folder, or a file (its folder is what is compared)
};
using RunInputs = std::vector<RunInput>;

namespace detail {
// Absolute, normalised, links resolved where they exist; no trailing separator.
inline std::filesystem::path comparable(const std::filesystem::path& p) {
    std::error_code ec;
    auto c = std::filesystem::weakly_canonical(std::filesystem::absolute(p), ec);
    if (ec) c = std::filesystem::absolute(p).lexically_normal();
    if (c.filename().empty()) c = c.parent_path();
    return c;
}
// a equals b or lies inside it.
inline bool within(const std::filesystem::path& a, const std::filesystem::path& b) {
    const auto [ia, ib] = std::mismatch(a.begin(), a.end(), b.begin(), b.end());
    return ib == b.end();
}
}  // namespace detail

// Throws RunFolderError naming the option, both paths and how they overlap.
inline void refuse_output_over_inputs(const std::filesystem::path& out, const RunInputs& inputs) {
    namespace fs = std::filesystem;
    if (out.empty()) return;
    const auto o = detail::comparable(out);
    for (const auto& in : inputs) {
        if (in.path.empty()) continue;
        const auto folder = fs::is_regular_file(in.path) ? detail::comparable(in.path).parent_path()
                                                         : detail::comparable(in.path);
        const char* how = o == folder                  ? "is"
                          : detail::within(folder, o) ? "contains"
                          : detail::within(o, folder) ? "is inside"
                                                      : nullptr;
        if (how)
            throw RunFolderError(fmt::format("--out {} {} the folder of {} {}: a run must not write where it reads; "
                                             "give another --out",
                                             out.string(), how, in.option, in.path.string()));
    }
}

}  // namespace crackle::io
