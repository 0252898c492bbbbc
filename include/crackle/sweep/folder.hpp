#pragma once
// What a sweep driver does with its folder before the sweep runs (biaxial_envelope, rve_study):
//   sweep::claim_folder(dir, settings)  refuses a folder whose settings.txt names other settings
//                                       (a resumed sweep must not mix the cases of two
//                                       experiments); writes `settings` there otherwise
//   sweep::is_lead_process()            rank 0 of an mpirun job, or a process not launched by
//                                       one: the one that writes the driver's own files
// Neither needs MPI or JSON: both read only the launcher's environment and the file.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"

#include <fmt/format.h>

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

inline void claim_folder(const std::filesystem::path& dir, const std::string& settings) {
    const auto file = dir / "settings.txt";
    if (std::filesystem::exists(file) && io::read_text_file(file) != settings)
        throw InvalidArgument(fmt::format("--out {}: a sweep folder of other settings ({}), not ({}); give a new folder "
                                          "or the same options to resume",
                                          dir.string(), io::read_text_file(file), settings));
    std::filesystem::create_directories(dir);
    if (is_lead_process()) io::write_file_atomically(file, settings);
}

}  // namespace crackle::sweep
