#include "controller_node/isolated_load.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace maglev::controller_node {

std::optional<std::string> crash_of_isolated_load(const std::function<void()>& load,
                                                  double timeout_s) {
  const pid_t child = ::fork();
  if (child < 0) return std::string("could not fork to load it safely: ") + std::strerror(errno);
  if (child == 0) {
    try {
      load();
    } catch (...) {
      // The parent repeats the load and reports this error itself.
    }
    ::_exit(0);  // no atexit handlers, no flushing of the parent's buffers
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) {
      return std::string("lost the loading child: ") + std::strerror(errno);
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return "loading it did not finish within " + std::to_string(static_cast<int>(timeout_s)) +
             " s (a plugin's factory, parser or builder hangs)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    const char* name = ::sigabbrev_np(signal);
    return "loading it crashed the process with SIG" + std::string(name != nullptr ? name : "?") +
           " (signal " + std::to_string(signal) +
           ") in the plugin library's factory, parser or builder";
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    return "loading it exited the process with status " + std::to_string(WEXITSTATUS(status)) +
           " (a plugin library called exit)";
  }
  return std::nullopt;
}

}  // namespace maglev::controller_node
