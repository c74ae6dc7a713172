#include "transport/loop_clock.h"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace maglev::transport {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}
}  // namespace

std::int64_t monotonic_ns() { return clock_ns(CLOCK_MONOTONIC); }
std::int64_t wall_clock_ns() { return clock_ns(CLOCK_REALTIME); }

void sleep_until_ns(std::int64_t deadline_ns, std::int64_t spin_ns) {
  if (spin_ns > 0) {
    if (deadline_ns - spin_ns > monotonic_ns()) sleep_until_ns(deadline_ns - spin_ns, 0);
    while (monotonic_ns() < deadline_ns) {
    }
    return;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::string apply_realtime(const RealtimeOptions& options) {
  std::string problems;
  if (options.timer_slack_ns > 0 &&
      prctl(PR_SET_TIMERSLACK, options.timer_slack_ns, 0, 0, 0) != 0) {
    problems += std::string("timer slack: ") + std::strerror(errno) + "; ";
  }
  if (options.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    problems += std::string("mlockall failed: ") + std::strerror(errno) + "; ";
  }
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    if (int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); rc != 0) {
      problems +=
          "CPU affinity " + std::to_string(options.cpu) + " failed: " + std::strerror(rc) + "; ";
    }
  }
  if (options.sched_fifo) {
    sched_param param{};
    param.sched_priority = options.fifo_priority;
    if (int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
      problems += "SCHED_FIFO priority " + std::to_string(options.fifo_priority) +
                  " failed: " + std::strerror(rc) +
                  " (needs root or CAP_SYS_NICE / rtprio limit); ";
    }
  }
  return problems;
}

bool running_sched_fifo() {
  int policy = 0;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  return policy == SCHED_FIFO;
}

std::string set_thread_slice(std::int64_t slice_ns) {
  // A SCHED_FIFO (or batch, idle) thread keeps its policy: setting the attribute below would
  // make it SCHED_OTHER.
  if (sched_getscheduler(0) != SCHED_OTHER) return {};
  // glibc 2.36 has no sched_setattr wrapper; the layout is the kernel's (SCHED_ATTR_SIZE_VER1).
  struct SchedAttr {
    std::uint32_t size;
    std::uint32_t sched_policy;
    std::uint64_t sched_flags;
    std::int32_t sched_nice;
    std::uint32_t sched_priority;
    std::uint64_t sched_runtime, sched_deadline, sched_period;
    std::uint32_t sched_util_min, sched_util_max;
  } attr{};
  attr.size = sizeof attr;
  attr.sched_policy = SCHED_OTHER;
  errno = 0;
  attr.sched_nice = getpriority(PRIO_PROCESS, 0);  // keep the thread's nice value
  attr.sched_runtime = static_cast<std::uint64_t>(slice_ns);
  if (syscall(SYS_sched_setattr, 0, &attr, 0) != 0) {
    return std::string("time slice ") + std::to_string(slice_ns) + " ns: " + std::strerror(errno);
  }
  return {};
}

void map_large_blocks_individually(std::size_t min_bytes) {
  // Setting the threshold also ends glibc's dynamic raising of it (which would move blocks of
  // this size back into the arenas after the first large free).
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(min_bytes));
}

void return_free_heap_pages() { malloc_trim(0); }

}  // namespace maglev::transport
