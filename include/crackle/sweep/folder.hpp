#pragma once
// What a sweep driver does with its folder before the sweep runs (biaxial_envelope, rve_study):
//   auto lock = sweep::claim_folder(dir, settings, inputs)
//                                       refuses a folder whose settings.txt names other settings
//                                       (a resumed sweep must not mix the cases of two
//                                       experiments), a folder another live sweep holds, and one
//                                       that overlaps an input (io/run_inputs.hpp); writes
//                                       `settings` there, holds the folder's RUNNING marker
//                                       locked (io/run_lock.hpp) and removes the summary.json
//                                       of an earlier sweep, so a rerun stopped half-way is never
//                                       read as complete. lock.remove_marker() once the
//                                       driver's summary is written.
//   sweep::is_lead_process()            rank 0 of an mpirun job, or a process not launched by
//                                       one: the one that writes the driver's own files
// Neither needs MPI or JSON: both read only the launcher's environment and the file.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"
#include "crackle/io/run_inputs.hpp"
#include "crackle/io/run_lock.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace crackle::sweep {

// Open MPI's mpirun sets OMPI_COMM_WORLD_RANK, MPICH's Hydra PMI_RANK.
inline bool is_lead_process() {
    for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK"})
        if (const char* v = std::getenv(name)) return std::string(v) == "0";
    return true;
}

// Only the lead process locks (the other ranks of an mpirun job share its folder).
[[nodiscard]] inline io::RunLock claim_folder(const std::filesystem::path& dir, const std::string& settings,
                                              const io::RunInputs& inputs = {}) {
    io::refuse_output_over_inputs(dir, inputs);
    const auto file = dir / "settings.txt";
    if (std::filesystem::exists(file) && io::read_text_file(file) != settings)
        throw InvalidArgument(fmt::format("--out {}: a sweep folder of other settings ({}), not ({}); give a new folder "
                                          "or the same options to resume",
                                          dir.string(), io::read_text_file(file), settings));
    std::filesystem::create_directories(dir);
    if (!is_lead_process()) return {};
    io::RunLock lock(dir, fmt::format("pid {}\nsweep\n", getpid()));
    io::write_file_atomically(file, settings);
    std::filesystem::remove(dir / "summary.json");
    return lock;
}

}  // namespace crackle::sweep
