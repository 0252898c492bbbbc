#pragma once
// Output files for the io/ writers: every failure names the path and the OS reason, and
// whole-file outputs (summary.json, .vtp frames, .pvd index, pictures) are replaced
// atomically so a reader never mistakes a half-written file for a finished one.
#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace crackle::io {

struct FileCloser {
    void operator()(std::FILE* f) const noexcept {
        if (f) std::fclose(f);
    }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] inline void throw_io_error(std::string_view what, const std::filesystem::path& path, int err) {
    throw std::runtime_error(fmt::format("cannot {} '{}': {}", what, path.string(),
                                         err != 0 ? std::strerror(err) : "unknown error"));
}

inline FilePtr open_for_writing(const std::filesystem::path& path, const char* mode = "wb") {
    errno = 0;
    FilePtr f(std::fopen(path.string().c_str(), mode));
    if (!f) throw_io_error("open for writing", path, errno);
    return f;
}

inline void write_all(std::FILE* f, std::string_view text, const std::filesystem::path& path) {
    errno = 0;
    if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f) != text.size())
        throw_io_error("write", path, errno);
}

// Writes `text` to path + ".partial", then renames it over `path` (atomic within one
// directory on POSIX). On any failure the partial file is removed and the old file is kept.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
    std::filesystem::path partial = path;
    partial += ".partial";
    std::error_code ignored;
    try {
        FilePtr f = open_for_writing(partial);
        write_all(f.get(), text, partial);
        errno = 0;
        if (std::fflush(f.get()) != 0) throw_io_error("flush", partial, errno);
        if (std::fclose(f.release()) != 0) throw_io_error("close", partial, errno);
    } catch (...) {
        std::filesystem::remove(partial, ignored);
        throw;
    }
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) {
        std::filesystem::remove(partial, ignored);
        throw std::runtime_error(
            fmt::format("cannot rename '{}' to '{}': {}", partial.string(), path.string(), ec.message()));
    }
}

inline std::string read_text_file(const std::filesystem::path& path) {
    errno = 0;
    FilePtr f(std::fopen(path.string().c_str(), "rb"));
    if (!f) throw std::runtime_error(fmt::format("cannot open '{}' for reading: {}", path.string(),
                                                 errno != 0 ? std::strerror(errno) : "unknown error"));
    std::string text;
    char buf[65536];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) text.append(buf, n);
    if (std::ferror(f.get())) throw_io_error("read", path, errno);
    return text;
}

}  // namespace crackle::io
