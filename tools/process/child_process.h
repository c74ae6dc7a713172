// Child processes of a maglev-hil program (the experiment runner, multi-process tests):
// fork/exec with a log file, signals, bounded waits.
#pragma once

#include <string>
#include <vector>

namespace maglev::process {

/// One child process running a maglev-hil binary, in a process group of its own (a Ctrl-C at
/// the terminal reaches only the parent, which stops its children in the order it chooses) and
/// killed by the kernel if the parent dies. Its stdout and stderr go to `log_path`; the
/// destructor kills it (SIGKILL) if it is still running, so a failing parent never leaves
/// processes behind.
class ChildProcess {
 public:
  ChildProcess(const std::string& name, const std::vector<std::string>& argv,
               const std::string& work_dir, const std::string& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  void signal(int sig) const;
  /// Waits up to timeout_s for exit; returns the exit status (WEXITSTATUS, or 128+signal),
  /// or -1 on timeout.
  int wait(double timeout_s);
  bool running();
  int pid() const { return pid_; }
  const std::string& name() const { return name_; }
  const std::string& log_path() const { return log_path_; }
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

}  // namespace maglev::process
