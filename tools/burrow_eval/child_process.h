#pragma once
// ChildProcess: one program burrow-eval runs (burrow-sim, burrow-controller), in a process group of
// its own so that a terminal's Ctrl-C reaches only burrow-eval, which then stops its children in
// order, and so that Stop() also reaches anything the child started. stdout and stderr go to files
// in the trial's folder. The child is also asked to die with the harness (PR_SET_PDEATHSIG on
// Linux), so a burrow-eval killed with SIGKILL leaves no orphans either. Not copyable; the
// destructor stops the child if it still runs.

#include <sys/types.h>

#include <string>
#include <vector>

namespace burrow::eval {

class ChildProcess {
 public:
  // Starts `program args...`; throws std::runtime_error if it cannot be started.
  ChildProcess(const std::string& program, const std::vector<std::string>& args, const std::string& stdout_path,
               const std::string& stderr_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // True while the child has not exited.
  bool Running();
  // SIGTERM to the group, up to `grace_s` for it to exit, then SIGKILL; reaps the child. Returns
  // the exit code (128 + signal if killed by one). Idempotent.
  int Stop(double grace_s);
  // Waits up to `timeout_s` for the child to exit by itself; false if it still runs.
  bool WaitExit(double timeout_s);

  pid_t pid() const { return pid_; }
  // Exit code once exited (128 + signal number if killed), -1 while running.
  int exit_code() const { return exit_code_; }

 private:
  // Whether the child has exited (without reaping it); `block` waits for it.
  bool Exited(bool block);

  pid_t pid_ = -1;
  bool reaped_ = false;
  int exit_code_ = -1;
};

}  // namespace burrow::eval
