#pragma once
// A real program (one of this package's nodes, or rosbag) started by a rostest in its own
// process group, with its output in a file: the bad-input tests start nodes after they have
// made the bad files, and read the node's exit status and its last words.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

class NodeProcess {
 public:
  // Starts `program` (a path, or a name looked up on PATH) with `args`; stdout and stderr go to
  // `log_path`. file_size_limit > 0: RLIMIT_FSIZE in the child, with SIGXFSZ ignored (so a
  // write beyond it fails with EFBIG, as on a full disk, instead of killing the process).
  NodeProcess(const std::string& program, const std::vector<std::string>& args, const std::string& log_path,
              long file_size_limit = 0)
      : log_path_(log_path) {
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      if (file_size_limit > 0) {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit lim{static_cast<rlim_t>(file_size_limit), static_cast<rlim_t>(file_size_limit)};
        ::setrlimit(RLIMIT_FSIZE, &lim);
      }
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(program.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execvp(program.c_str(), argv.data());
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);  // also from the parent, so a signal right away reaches the group
  }
  ~NodeProcess() {
    if (pid_ > 0 && !status_) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  NodeProcess(const NodeProcess&) = delete;
  NodeProcess& operator=(const NodeProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signalGroup(int sig) const { ::kill(-pid_, sig); }

  // The exit status once the process has ended within `seconds`, else nullopt.
  std::optional<int> waitExit(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!status_) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        status_ = st;
        break;
      }
      if (std::chrono::steady_clock::now() > until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return status_;
  }
  bool running() { return !waitExit(0.0); }
  std::string output() const {
    std::ifstream in(log_path_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// This package's executable `name`: catkin puts the nodes next to the test binaries
// (devel/lib/rcbc), so look beside /proc/self/exe first.
inline std::string packageExecutable(const std::string& name) {
  const auto here = std::filesystem::read_symlink("/proc/self/exe").parent_path() / name;
  if (std::filesystem::exists(here)) return here.string();
  throw std::runtime_error("cannot find the executable " + name + " next to " + here.parent_path().string());
}

// Exit code of a normally ended process, -signal for a killed one.
inline int exitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status); }

// How a program run to its end went: its exit code (exitCode; -1000 when it was still running
// after the wait, then killed) and everything it printed.
struct ProcessOutcome {
  int code = -1000;
  std::string output;
};

inline ProcessOutcome runToEnd(const std::string& program, const std::vector<std::string>& args,
                               const std::string& log_path, double seconds) {
  NodeProcess process(program, args, log_path);
  const auto status = process.waitExit(seconds);
  ProcessOutcome out;
  out.output = process.output();
  if (status) out.code = exitCode(*status);
  return out;
}
