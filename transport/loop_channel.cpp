#include "transport/loop_channel.h"

#include <fcntl.h>
#include <linux/futex.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <ctime>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace maglev::transport {

void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns) {
  timespec timeout{};
  timespec* timeout_ptr = nullptr;
  if (timeout_ns >= 0) {
    timeout.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
    timeout.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
    timeout_ptr = &timeout;
  }
  // FUTEX_WAIT takes a relative timeout; EAGAIN (the word changed), EINTR and ETIMEDOUT all
  // mean "look again", which every caller does.
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT, expected, timeout_ptr,
            nullptr, 0);
}

void futex_wake(std::atomic<std::uint32_t>& word, int count) {
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE, count, nullptr, nullptr,
            0);
}

void futex_wait_bits(std::atomic<std::uint32_t>& word, std::uint32_t expected,
                     std::int64_t timeout_ns, std::uint32_t bits) {
  // FUTEX_WAIT_BITSET takes an absolute CLOCK_MONOTONIC timeout.
  timespec deadline{};
  timespec* deadline_ptr = nullptr;
  if (timeout_ns >= 0) {
    const std::int64_t at_ns = monotonic_ns() + timeout_ns;
    deadline.tv_sec = static_cast<time_t>(at_ns / 1'000'000'000);
    deadline.tv_nsec = static_cast<long>(at_ns % 1'000'000'000);
    deadline_ptr = &deadline;
  }
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_BITSET, expected,
            deadline_ptr, nullptr, bits);
}

void futex_wake_bits(std::atomic<std::uint32_t>& word, int count, std::uint32_t bits) {
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_BITSET, count, nullptr,
            nullptr, bits);
}

namespace {
constexpr std::uint64_t kMagic = 0x4d41474c4f4f5031ull;  // "MAGLOOP1"
// Bumped whenever LoopSegment, LoopSample, LoopCommand or CommandSlots change layout.
constexpr std::uint32_t kLayoutVersion = 3;
constexpr std::uint32_t kActiveBit = 1, kShadowBit = 2;  // futex wake classes

bool process_alive(int pid) {
  if (pid <= 0) return false;
  return ::kill(pid, 0) == 0 || errno == EPERM;
}
}  // namespace

/// The shared layout. The header is written before the file gets its public name and never
/// changes after; the rest is atomics and seqlocks.
struct LoopSegment {
  std::atomic<std::uint64_t> magic{0};
  std::uint32_t layout_version = kLayoutVersion;
  std::uint32_t segment_bytes = sizeof(LoopSegment);
  std::int32_t plant_pid = 0;
  std::int32_t domain = 0;
  std::int64_t created_wall_ns = 0;
  char rig[64] = {};
  alignas(64) std::atomic<std::uint32_t> sample_count{0};  // bumped after each sample: the futex
  // Controllers inside futex_wait, by class (may over-count: a waiter killed inside its wait).
  std::atomic<std::uint32_t> active_waiters{0};
  std::atomic<std::uint32_t> shadow_waiters{0};
  // The sample_count whose sample the shadows were woken for (by the active controller once it
  // answered, or by the plant at its next tick if it did not).
  std::atomic<std::uint32_t> shadows_woken_for{0};
  alignas(64) Seqlock<LoopSample> sample;
  alignas(64) CommandSlots commands;
};
static_assert(std::is_trivially_copyable_v<LoopSample> &&
              std::is_trivially_copyable_v<LoopCommand>);
static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "seqlock words must be address-free to live in shared memory");

std::string loop_channel_path(int domain, const std::string& rig) {
  if (rig.empty() || rig.size() > 60) {
    throw std::invalid_argument("rig name '" + rig + "' must have 1 to 60 characters");
  }
  for (char c : rig) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok)
      throw std::invalid_argument("rig name '" + rig + "' has characters other than [A-Za-z0-9_-]");
  }
  return "/dev/shm/maglev-loop.d" + std::to_string(domain) + "." + rig;
}

// ---- host -------------------------------------------------------------------------------------

LoopChannelHost::LoopChannelHost(int domain, const std::string& rig)
    : path_(loop_channel_path(domain, rig)) {
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("loop channel " + path_ + ": " + what);
  };
  if (auto existing = LoopChannelClient::open(domain, rig)) {
    fail("plant_server pid " + std::to_string(existing->plant_pid()) + " already serves rig '" +
         rig + "' on DDS domain " + std::to_string(domain) + " on this host");
  }
  const std::string temporary = path_ + ".new." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0660);
  if (fd < 0) fail(std::string("cannot create ") + temporary + ": " + std::strerror(errno));
  void* memory = MAP_FAILED;
  // 0660 whatever the umask: controllers of the plant's group may attach (deploy/README.md).
  if (::fchmod(fd, 0660) == 0 && ::ftruncate(fd, sizeof(LoopSegment)) == 0) {
    memory = ::mmap(nullptr, sizeof(LoopSegment), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  }
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (memory == MAP_FAILED || !stat_ok) {
    ::unlink(temporary.c_str());
    fail(std::string("cannot map ") + temporary + ": " + std::strerror(saved_errno));
  }
  inode_ = st.st_ino;
  segment_ = new (memory) LoopSegment();
  segment_->plant_pid = static_cast<std::int32_t>(::getpid());
  segment_->domain = domain;
  segment_->created_wall_ns = wall_clock_ns();
  std::memcpy(segment_->rig, rig.data(), rig.size());
  segment_->magic.store(kMagic, std::memory_order_release);
  // Atomic replacement: a reader sees the stale segment or this one, never a half-made one.
  if (::rename(temporary.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::munmap(memory, sizeof(LoopSegment));
    ::unlink(temporary.c_str());
    segment_ = nullptr;
    fail(std::string("cannot rename into place: ") + std::strerror(e));
  }
}

LoopChannelHost::~LoopChannelHost() {
  if (segment_ == nullptr) return;
  // Only our own file: a later plant may have replaced it after deciding this one was stale.
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && st.st_ino == inode_) ::unlink(path_.c_str());
  ::munmap(segment_, sizeof(LoopSegment));
}

void LoopChannelHost::store(const LoopSample& sample) noexcept {
  // Shadows not yet woken for the previous sample (its active controller has not answered, or
  // there is none): now, before the new sample replaces it.
  const std::uint32_t previous = segment_->sample_count.load(std::memory_order_relaxed);
  if (segment_->shadows_woken_for.exchange(previous, std::memory_order_acq_rel) != previous &&
      segment_->shadow_waiters.load(std::memory_order_seq_cst) != 0) {
    futex_wake_bits(segment_->sample_count, INT_MAX, kShadowBit);
    ++wake_calls_;
  }
  segment_->sample.store(sample);
  // seq_cst on both sides pairs with the controller's waiter count and its futex check: either
  // wake() sees a waiter and wakes it, or the waiter's futex_wait sees the new count and returns.
  stored_count_ = segment_->sample_count.fetch_add(1, std::memory_order_seq_cst) + 1;
}

void LoopChannelHost::wake(bool wake_all) noexcept {
  std::uint32_t bits = 0;
  const bool active_waits = segment_->active_waiters.load(std::memory_order_seq_cst) != 0;
  if (active_waits) bits |= kActiveBit;
  // No active controller waits here (none named yet, or it answers over DDS): nobody would wake
  // the shadows in time, so they are woken now.
  if (!active_waits) wake_all = true;
  // Realtime: only the active controller's answer has a deadline, so it alone is woken here and
  // gets a CPU at once; it wakes the shadows after answering. Lockstep and paced wait for all
  // answers, which two CPUs compute best at the same time.
  if (wake_all) {
    segment_->shadows_woken_for.store(stored_count_, std::memory_order_release);
    if (segment_->shadow_waiters.load(std::memory_order_seq_cst) != 0) bits |= kShadowBit;
  }
  if (bits != 0) {
    futex_wake_bits(segment_->sample_count, INT_MAX, bits);
    ++wake_calls_;
  }
}

CommandSlots& LoopChannelHost::commands() noexcept { return segment_->commands; }

// ---- client -----------------------------------------------------------------------------------

std::unique_ptr<LoopChannelClient> LoopChannelClient::open(int domain, const std::string& rig,
                                                           std::string* why) {
  auto no = [&](const std::string& reason) -> std::unique_ptr<LoopChannelClient> {
    if (why != nullptr) *why = reason;
    return nullptr;
  };
  const std::string path = loop_channel_path(domain, rig);
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return no(path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size != static_cast<off_t>(sizeof(LoopSegment))) {
    ::close(fd);
    return no(path + ": not a loop channel of this version (size " + std::to_string(st.st_size) +
              ", expected " + std::to_string(sizeof(LoopSegment)) + ")");
  }
  void* memory = ::mmap(nullptr, sizeof(LoopSegment), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (memory == MAP_FAILED) return no(path + ": cannot map: " + std::strerror(errno));
  auto* segment = static_cast<LoopSegment*>(memory);
  std::string reason;
  if (segment->magic.load(std::memory_order_acquire) != kMagic ||
      segment->layout_version != kLayoutVersion) {
    reason = path + ": not a loop channel of layout version " + std::to_string(kLayoutVersion);
  } else if (!process_alive(segment->plant_pid)) {
    reason = path + ": left by plant_server pid " + std::to_string(segment->plant_pid) +
             ", which has exited";
  }
  if (!reason.empty()) {
    ::munmap(memory, sizeof(LoopSegment));
    return no(reason);
  }
  return std::unique_ptr<LoopChannelClient>(new LoopChannelClient(path, segment, st.st_ino));
}

LoopChannelClient::LoopChannelClient(std::string path, LoopSegment* segment, unsigned long inode)
    : path_(std::move(path)), segment_(segment), inode_(inode) {
  seen_count_ = segment_->sample_count.load(std::memory_order_acquire);
}

LoopChannelClient::~LoopChannelClient() { ::munmap(segment_, sizeof(LoopSegment)); }

bool LoopChannelClient::next_sample(LoopSample& out, std::int64_t timeout_ns,
                                    bool active) noexcept {
  std::uint32_t count = segment_->sample_count.load(std::memory_order_acquire);
  if (count == seen_count_) {
    std::atomic<std::uint32_t>& waiters =
        active ? segment_->active_waiters : segment_->shadow_waiters;
    waiters.fetch_add(1, std::memory_order_seq_cst);
    futex_wait_bits(segment_->sample_count, seen_count_, timeout_ns,
                    active ? kActiveBit : kShadowBit);
    waiters.fetch_sub(1, std::memory_order_relaxed);
    count = segment_->sample_count.load(std::memory_order_acquire);
    if (count == seen_count_) return false;
  }
  seen_count_ = count;
  // The plant may already be writing the next sample; it writes every 100 us, so a few tries
  // always find a quiet moment unless the plant died mid-write.
  for (int attempt = 0; attempt < 64; ++attempt) {
    if (segment_->sample.try_load(out)) return true;
  }
  return false;
}

bool LoopChannelClient::post(const LoopCommand& command) noexcept {
  return segment_->commands.post(command);
}

void LoopChannelClient::wake_shadows() noexcept {
  if (segment_->shadows_woken_for.exchange(seen_count_, std::memory_order_acq_rel) != seen_count_ &&
      segment_->shadow_waiters.load(std::memory_order_seq_cst) != 0) {
    futex_wake_bits(segment_->sample_count, INT_MAX, kShadowBit);
  }
}

bool LoopChannelClient::plant_gone() const {
  if (!process_alive(segment_->plant_pid)) return true;
  struct stat st {};
  return ::stat(path_.c_str(), &st) != 0 || st.st_ino != inode_;
}

int LoopChannelClient::plant_pid() const { return segment_->plant_pid; }

}  // namespace maglev::transport
