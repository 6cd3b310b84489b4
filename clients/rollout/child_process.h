#pragma once

// A child process of a runner (sgad-rollout starts the policy service and simulators):
// started with fork/exec in its own process group, stdout and stderr appended to a log
// file, and killed with its group when the handle is destroyed.

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace sgad {

/// One started child process. Movable, not copyable. Not thread-safe.
class ChildProcess {
 public:
  /// Starts `argv` (argv[0] is looked up in PATH unless it contains a '/'), with its
  /// output going to `log_path` (created or truncated). Throws std::runtime_error naming
  /// the program if the log cannot be opened or the program cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Kills the process group (SIGKILL) if it still runs, and reaps it.
  ~ChildProcess();

  /// True until the process has been seen to exit (polls without blocking).
  bool Running();
  /// Waits up to `timeout` for the exit. Returns the exit code, 128+signal if it was
  /// killed, or -1 on timeout (the process keeps running).
  int Wait(std::chrono::milliseconds timeout);
  /// Asks the process to stop (SIGTERM), waits up to `grace`, then kills it. Returns
  /// the exit status as Wait() does.
  int Stop(std::chrono::milliseconds grace);
  /// The last `max_lines` lines of its log, for error messages.
  std::string LogTail(int max_lines = 20) const;
  /// The program's name (argv[0]).
  const std::string& name() const { return name_; }
  /// Where its output goes.
  const std::string& log_path() const { return log_path_; }

 private:
  void Reap(int status);

  pid_t pid_ = -1;
  std::string name_, log_path_;
  bool exited_ = false;
  int exit_code_ = -1;
};

}  // namespace sgad
