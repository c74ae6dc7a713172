// DDS domains for tests that run side by side (ctest -j): one no other test process is using.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace maglev::test_support {

namespace detail {
struct DomainLeases {
  std::mutex mutex;
  std::map<int, int> fd_of_domain;
};
inline DomainLeases& domain_leases() {
  static auto* leases = new DomainLeases;  // never destroyed: tests may release at exit
  return *leases;
}
}  // namespace detail

/// Leases a DDS domain of 100..229 that no other process on this host holds, by an exclusive
/// flock on /tmp/maglev-test-domains/<domain>.lock, released by release_test_domain() or when
/// the process exits (however it exits). Picking a domain from the pid alone let two tests that
/// ctest ran at once share one (a plant_server refused to start: "already serves rig 'ball' on
/// DDS domain 160", and the other test's controllers answered it); DDS domain, loop channel and
/// rig partition are all per domain, so a leased domain is the test's alone. `salt` spreads the
/// tests of one process over the range, so a domain whose killed processes are still
/// discoverable for their lease is not the next test's first choice.
inline int lease_test_domain(int salt = 0) {
  constexpr int kFirst = 100, kCount = 130;
  auto& leases = detail::domain_leases();
  std::lock_guard lock(leases.mutex);
  const std::string dir = "/tmp/maglev-test-domains";
  ::mkdir(dir.c_str(), 01777);
  const int start = static_cast<int>((::getpid() + 29L * salt) % kCount);
  for (int i = 0; i < kCount; ++i) {
    const int domain = kFirst + (start + i) % kCount;
    if (leases.fd_of_domain.contains(domain)) continue;
    const std::string path = dir + "/" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      leases.fd_of_domain[domain] = fd;
      return domain;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS test domain in 100..229 (" + dir + ")");
}

/// Gives a leased domain back (once the test's processes have exited).
inline void release_test_domain(int domain) {
  auto& leases = detail::domain_leases();
  std::lock_guard lock(leases.mutex);
  if (auto it = leases.fd_of_domain.find(domain); it != leases.fd_of_domain.end()) {
    ::close(it->second);
    leases.fd_of_domain.erase(it);
  }
}

/// The one domain of a test binary whose tests share it (leased on first use, held till exit).
inline int process_test_domain() {
  static const int domain = lease_test_domain();
  return domain;
}

}  // namespace maglev::test_support
