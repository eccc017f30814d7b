#include "tools/burrow_eval/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace burrow::eval {

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& args,
                           const std::string& stdout_path, const std::string& stderr_path) {
  // Everything the child needs is prepared before fork: between fork and exec only
  // async-signal-safe calls are allowed (other threads of the harness may hold malloc's lock).
  std::vector<std::string> argv_text{program};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  const int out_fd = open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err_fd = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out_fd < 0 || err_fd < 0) {
    if (out_fd >= 0) close(out_fd);
    if (err_fd >= 0) close(err_fd);
    throw std::runtime_error("cannot create " + stdout_path + " / " + stderr_path + ": " + std::strerror(errno));
  }
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
#ifdef __linux__
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the harness died before prctl took effect
#endif
    // exec resets the harness's SIGINT/SIGTERM handlers to the default; nothing else to undo.
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    execve(program.c_str(), argv.data(), environ);
    _exit(127);
  }
  const int fork_errno = errno;
  close(out_fd);
  close(err_fd);
  if (pid_ < 0) throw std::runtime_error("cannot start " + program + ": " + std::strerror(fork_errno));
  setpgid(pid_, pid_);  // also from the parent, so the group exists before any Stop()
}

ChildProcess::~ChildProcess() { Stop(1.0); }

bool ChildProcess::Exited(bool block) {
  if (reaped_ || pid_ <= 0) return true;
  // WNOWAIT leaves the zombie in place: while it exists its pid (and process group id) cannot be
  // reused, so signalling the group stays safe until Stop() reaps it.
  siginfo_t info{};
  const int flags = WEXITED | WNOWAIT | (block ? 0 : WNOHANG);
  if (waitid(P_PID, static_cast<id_t>(pid_), &info, flags) != 0 || info.si_pid != pid_) return false;
  exit_code_ = info.si_code == CLD_EXITED ? info.si_status : 128 + info.si_status;
  return true;
}

bool ChildProcess::Running() { return !Exited(false); }

bool ChildProcess::WaitExit(double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!Exited(false)) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

int ChildProcess::Stop(double grace_s) {
  if (reaped_ || pid_ <= 0) return exit_code_;
  if (!Exited(false)) {
    kill(-pid_, SIGTERM);
    if (!WaitExit(grace_s)) {
      kill(-pid_, SIGKILL);
      Exited(true);
    }
  }
  kill(-pid_, SIGKILL);  // anything the child left behind in its group
  waitpid(pid_, nullptr, 0);
  reaped_ = true;
  return exit_code_;
}

}  // namespace burrow::eval
