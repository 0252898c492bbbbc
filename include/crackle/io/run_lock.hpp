#pragma once
// One run per folder: an exclusive flock(2) on the folder's RUNNING marker, held for the run's
// life. The kernel drops the lock when the process ends however it ends, so a marker left by a
// killed run never blocks the next one, while a live run's marker always does: a second run, or
// a --resume, into a folder in use is refused naming the pid in the marker.
//
//   io::RunLock lock(dir, "pid 42\nprogram x\n");   // throws RunFolderError if a live run holds it
//   io::run_lock_holder(dir)                         // the marker text while a live process holds it
//
// The descriptor is close-on-exec: programs a run starts (rsvg-convert) do not inherit the lock,
// unless the owner hands it on on purpose (a sweep to its case process, sweep/process.hpp).
#include <fmt/format.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace crackle::io {

inline constexpr const char* run_marker_name = "RUNNING";

// A folder refused as a run folder, or a run folder that is not finished or is in use.
class RunFolderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string read_fd_text(int fd) {
    std::string text;
    char buf[512];
    for (off_t at = 0;;) {
        const ssize_t n = pread(fd, buf, sizeof buf, at);
        if (n <= 0) break;
        text.append(buf, static_cast<std::size_t>(n)), at += n;
    }
    return text;
}
// "pid 42 started ... program x" from the marker's lines.
inline std::string one_line(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (char& c : text)
        if (c == '\n') c = ' ';
    return text.empty() ? std::string("its marker names no pid yet") : text;
}
}  // namespace detail

// The marker's text (one line) while a live process holds the lock on dir/RUNNING; nothing when
// there is no marker or nobody holds it (a finished or killed run).
inline std::optional<std::string> run_lock_holder(const std::filesystem::path& dir) {
    const auto path = dir / run_marker_name;
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    std::optional<std::string> holder;
    if (flock(fd, LOCK_SH | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK) holder = detail::one_line(detail::read_fd_text(fd));
    } else {
        flock(fd, LOCK_UN);
    }
    close(fd);
    return holder;
}

class RunLock {
public:
    RunLock() = default;  // holds nothing

    // Locks dir/RUNNING (created when missing; the folder must exist) and, when `text` is given,
    // writes it there. Throws RunFolderError naming the folder and the marker's pid when a live
    // process holds the lock, std::runtime_error when the marker cannot be opened.
    explicit RunLock(const std::filesystem::path& dir, std::optional<std::string_view> text = std::nullopt)
        : path_(dir / run_marker_name) {
        // The marker may be replaced (a run finishing removes it) between open and flock: a lock
        // on a file no longer at the path locks nothing, so open again.
        for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
            const int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
            if (fd < 0)
                throw std::runtime_error(fmt::format("cannot open the run marker '{}': {}", path_.string(),
                                                     std::strerror(errno)));
            if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
                const int err = errno;
                const std::string holder = detail::one_line(detail::read_fd_text(fd));
                close(fd);
                if (err == EWOULDBLOCK)
                    throw RunFolderError(fmt::format("'{}' is in use by another run ({}); wait for it to end, stop "
                                                     "it, or give another folder",
                                                     dir.string(), holder));
                throw std::runtime_error(
                    fmt::format("cannot lock the run marker '{}': {}", path_.string(), std::strerror(err)));
            }
            struct stat held {}, at_path {};
            if (fstat(fd, &held) == 0 && stat(path_.c_str(), &at_path) == 0 && held.st_ino == at_path.st_ino &&
                held.st_dev == at_path.st_dev)
                fd_ = fd;
            else
                close(fd);
        }
        if (fd_ < 0) throw std::runtime_error(fmt::format("cannot lock the run marker '{}': it keeps being replaced",
                                                          path_.string()));
        if (text) write(*text);
    }
    RunLock(RunLock&& o) noexcept : path_(std::move(o.path_)), fd_(std::exchange(o.fd_, -1)) {}
    RunLock& operator=(RunLock&& o) noexcept {
        if (this != &o) {
            unlock();
            path_ = std::move(o.path_);
            fd_ = std::exchange(o.fd_, -1);
        }
        return *this;
    }
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;
    // Lets the lock go; the marker stays (a run that did not finish leaves it, and says so).
    ~RunLock() { unlock(); }

    bool held() const { return fd_ >= 0; }
    int descriptor() const { return fd_; }
    const std::filesystem::path& marker() const { return path_; }

    // Replaces the marker's text in place (a new file would not be the one locked).
    void write(std::string_view text) {
        if (ftruncate(fd_, 0) != 0 || pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()))
            throw std::runtime_error(
                fmt::format("cannot write the run marker '{}': {}", path_.string(), std::strerror(errno)));
    }

    // The run is over: the marker is removed while still locked, then the lock goes.
    void remove_marker() {
        if (fd_ < 0) return;
        std::error_code ec;
        std::filesystem::remove(path_, ec);
        unlock();
        if (ec)
            throw std::runtime_error(fmt::format("cannot remove the run marker '{}': {}", path_.string(), ec.message()));
    }

    void unlock() {
        if (fd_ >= 0) close(fd_);  // closing the only descriptor releases the flock
        fd_ = -1;
    }

private:
    std::filesystem::path path_;
    int fd_ = -1;
};

}  // namespace crackle::io
