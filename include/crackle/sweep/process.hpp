#pragma once
// One case as a child process: vfork and exec (no copy of a large or MPI parent), stdin from
// /dev/null, stdout and stderr into the case's log.txt, so a crash or abort of the case
// cannot take the sweep down. The child is in its own process group and gets SIGTERM when
// the sweep process dies (Linux PR_SET_PDEATHSIG), so no case runs on as an orphan. Polled with waitpid(WNOHANG) on its own pid only, so the
// runner never reaps children that belong to the rest of the program.
#include <fmt/format.h>

#include <fcntl.h>
#include <signal.h>
#include <pthread.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

extern char** environ;

namespace crackle::sweep {

struct ExitStatus {
    int exit_code = 0;  // when it exited
    int signal = 0;     // when a signal ended it (0: it exited)
    bool ok() const { return signal == 0 && exit_code == 0; }
    std::string describe() const {
        if (signal != 0) {
            const char* name = strsignal(signal);
            return fmt::format("killed by signal {} ({})", signal, name ? name : "unknown");
        }
        return fmt::format("exit code {}", exit_code);
    }
};

// Launcher-owned variables (Open MPI, PMIx, Slurm's PMI) are not passed on: a case program
// built with MPI must start as a singleton, not try to join the sweep's own MPI job.
inline bool is_launcher_variable(std::string_view entry) {
    for (std::string_view p : {"OMPI_", "PMIX_", "PMI_", "OPAL_", "HYDRA_", "MPI_LOCALRANKID", "MPI_LOCALNRANKS"})
        if (entry.starts_with(p)) return true;
    return false;
}

// The child's environment: ours, minus launcher variables, plus `extra` ("NAME=value",
// replacing a variable of the same name).
inline std::vector<std::string> child_environment(const std::vector<std::string>& extra) {
    std::vector<std::string> env;
    for (char** e = environ; e && *e; ++e) {
        std::string_view entry(*e);
        if (is_launcher_variable(entry)) continue;
        const auto name = entry.substr(0, entry.find('=') + 1);
        bool replaced = false;
        for (const auto& x : extra) replaced = replaced || x.starts_with(name);
        if (!replaced) env.emplace_back(entry);
    }
    env.insert(env.end(), extra.begin(), extra.end());
    return env;
}

class ChildProcess {
public:
    // Starts `program args...` with output to `log`. Throws std::runtime_error naming the
    // program when it cannot be started (missing, not executable). `inherit_fd` (>= 0) is passed
    // on open to the child: a lock it then holds with its owner (io/run_lock.hpp).
    ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
                 const std::filesystem::path& log, const std::vector<std::string>& env, int inherit_fd = -1) {
        std::vector<std::string> argv_s{program.string()};
        argv_s.insert(argv_s.end(), args.begin(), args.end());
        std::vector<char*> argv, envp;
        for (auto& a : argv_s) argv.push_back(a.data());
        argv.push_back(nullptr);
        std::vector<std::string> env_copy = env;
        for (auto& e : env_copy) envp.push_back(e.data());
        envp.push_back(nullptr);
        // Opened here, so that the child has nothing left to do but duplicate them.
        const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
        const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (null_fd < 0 || log_fd < 0) {
            const int err = errno;
            if (null_fd >= 0) close(null_fd);
            if (log_fd >= 0) close(log_fd);
            throw std::runtime_error(fmt::format("cannot start '{}': cannot open '{}': {}", program.string(),
                                                 log.string(), std::strerror(err)));
        }
        // A bare name is looked up on PATH, like a shell would.
        const bool search = program.string().find('/') == std::string::npos;
        const pid_t parent = getpid();
        volatile int exec_errno = 0;  // vfork: the child writes it in our memory when exec fails
        sigset_t all, old;
        sigfillset(&all);
        pthread_sigmask(SIG_SETMASK, &all, &old);  // no handler of ours may run in the child
        // vfork, not fork: nothing of a large or MPI parent is copied (as posix_spawn), and the
        // child can still be made to die with its parent (posix_spawn cannot set that).
        pid_ = vfork();
        if (pid_ == 0) {
            for (int sig = 1; sig < NSIG; ++sig) {
                struct sigaction sa {};
                if (sigaction(sig, nullptr, &sa) == 0 && sa.sa_handler != SIG_IGN && sa.sa_handler != SIG_DFL) {
                    sa.sa_handler = SIG_DFL;
                    sa.sa_flags = 0;
                    sigaction(sig, &sa, nullptr);
                }
            }
            setpgid(0, 0);  // its own group: a terminal's ^C reaches the sweep, which passes it on once
            // SIGTERM when the sweep dies, however it dies: the case writes its checkpoint and ends
            // instead of running on as an orphan into a folder a rerun will use.
            prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (getppid() != parent) _exit(127);
            dup2(null_fd, 0), dup2(log_fd, 1), dup2(log_fd, 2);
            if (inherit_fd >= 0) fcntl(inherit_fd, F_SETFD, 0);
            pthread_sigmask(SIG_SETMASK, &old, nullptr);
            if (search) execvpe(argv[0], argv.data(), envp.data());
            else execve(argv[0], argv.data(), envp.data());
            exec_errno = errno;
            _exit(127);
        }
        const int vfork_errno = errno;
        pthread_sigmask(SIG_SETMASK, &old, nullptr);
        close(null_fd), close(log_fd);
        if (pid_ < 0)
            throw std::runtime_error(fmt::format("cannot start '{}': {}", program.string(), std::strerror(vfork_errno)));
        if (exec_errno != 0) {
            int st = 0;
            while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {}
            status_ = ExitStatus{127, 0};
            throw std::runtime_error(fmt::format("cannot start '{}': {}", program.string(), std::strerror(exec_errno)));
        }
    }
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;
    // A child still running when its owner goes away (an exception in the runner) is killed
    // and reaped rather than left behind.
    ~ChildProcess() {
        if (!status_) {
            kill(pid_, SIGKILL);
            int st = 0;
            while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {}
        }
    }

    // The exit status once the child has ended; nothing while it runs.
    std::optional<ExitStatus> poll() {
        if (status_) return status_;
        int st = 0;
        pid_t r = waitpid(pid_, &st, WNOHANG);
        while (r < 0 && errno == EINTR) r = waitpid(pid_, &st, WNOHANG);
        if (r == 0) return std::nullopt;
        if (r < 0) throw std::runtime_error(fmt::format("waitpid({}) failed: {}", pid_, std::strerror(errno)));
        ExitStatus s;
        if (WIFSIGNALED(st)) s.signal = WTERMSIG(st);
        else s.exit_code = WEXITSTATUS(st);
        status_ = s;
        return status_;
    }

    pid_t pid() const { return pid_; }
    // Asks a running child to stop (a case writes its last checkpoint on SIGTERM).
    void signal(int sig) const {
        if (!status_) kill(pid_, sig);
    }

private:
    pid_t pid_ = -1;
    std::optional<ExitStatus> status_;
};

// The last `n` lines of a log file (empty when it cannot be read).
inline std::vector<std::string> tail_lines(const std::filesystem::path& path, std::size_t n) {
    std::ifstream in(path, std::ios::binary);
    std::deque<std::string> last;
    for (std::string line; n > 0 && std::getline(in, line);) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        last.push_back(std::move(line));
        if (last.size() > n) last.pop_front();
    }
    return {last.begin(), last.end()};
}

}  // namespace crackle::sweep
