// Child processes for multi-process tests: fork/exec with a log file, signals, bounded waits.
#pragma once

#include <string>
#include <vector>

namespace maglev::testing {

/// One child process running a maglev-hil binary. Its stdout and stderr go to `log_path`
/// (read it when a test fails); the destructor kills it (SIGKILL) if it is still running,
/// so a failing test never leaves processes behind.
class Process {
 public:
  Process(const std::string& name, const std::vector<std::string>& argv,
          const std::string& work_dir, const std::string& log_path);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  void signal(int sig) const;
  /// Waits up to timeout_s for exit; returns the exit status (WEXITSTATUS, or 128+signal),
  /// or -1 on timeout.
  int wait(double timeout_s);
  bool running();
  int pid() const { return pid_; }
  const std::string& name() const { return name_; }
  std::string log() const;

 private:
  std::string name_;
  std::string log_path_;
  int pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// Runs a command to completion (bounded); returns exit code and captured output.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
CommandResult run_command(const std::vector<std::string>& argv, const std::string& work_dir,
                          double timeout_s);

}  // namespace maglev::testing
