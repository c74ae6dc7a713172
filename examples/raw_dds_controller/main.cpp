// maglev-raw-dds-controller: a controller for the ball written only from idl/PROTOCOL.md and
// idl/maglev.idl, on Fast DDS's public API. Wiring only: options, signals, the controller, and
// the 100 ms status period, which is also the wait for a stop signal.
#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>
#include <string_view>

#include "dds_controller.h"

namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitYielded = 4;  // another process holds the id

const char* const kUsage =
    "usage: maglev-raw-dds-controller [--domain N] [--rig NAME] [--id ID] [--claim-listen S]\n"
    "                                 [--interface ADDR] [--identity DIR/NAME]\n"
    "  --domain N        DDS domain 0..232 (default: MAGLEV_DDS_DOMAIN, else 0)\n"
    "  --rig NAME        rig partition rig/NAME (default ball)\n"
    "  --id ID           controller id, <= 31 of [A-Za-z0-9_.-] (default raw_pd)\n"
    "  --claim-listen S  seconds to listen for another process with this id first (default 1)\n"
    "  --interface ADDR  UDPv4 interface: 127.0.0.1 (default, the rig on this host, as\n"
    "                    deploy/profiles/local.xml) or any (every interface, as lab.xml)\n"
    "  --identity D/N    DDS Security identity of deploy/security/make-lab-pki.sh\n";

bool valid_id(std::string_view id) {
  if (id.empty() || id.size() > 31) return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text, &end);
  return errno == 0 && end != text && *end == '\0';
}

/// 0 on success, else the exit code (usage printed).
int parse(int argc, char** argv, raw_dds::ControllerOptions& o) {
  const char* env = std::getenv("MAGLEV_DDS_DOMAIN");
  double domain = env != nullptr && *env != '\0' ? std::atof(env) : 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n%s", argv[i], kUsage);
      return kExitUsage;
    }
    const char* value = argv[++i];
    bool ok = true;
    if (arg == "--domain") {
      ok = parse_number(value, domain);
    } else if (arg == "--rig") {
      o.rig = value;
      ok = valid_id(o.rig);
    } else if (arg == "--id") {
      o.id = value;
      ok = valid_id(o.id);
    } else if (arg == "--claim-listen") {
      ok = parse_number(value, o.claim_listen_s) && o.claim_listen_s >= 0.0;
    } else if (arg == "--interface") {
      o.interface = value;
    } else if (arg == "--identity") {
      o.identity = value;
    } else {
      std::fprintf(stderr, "unknown option %s\n%s", argv[i - 1], kUsage);
      return kExitUsage;
    }
    if (!ok) {
      std::fprintf(stderr, "bad value for %s: '%s'\n%s", argv[i - 1], value, kUsage);
      return kExitUsage;
    }
  }
  if (domain < 0 || domain > 232 || domain != static_cast<int>(domain)) {
    std::fprintf(stderr, "the DDS domain is an integer 0..232, not %g\n", domain);
    return kExitUsage;
  }
  o.domain = static_cast<int>(domain);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  raw_dds::ControllerOptions options;
  if (const int bad = parse(argc, argv, options); bad != 0) return bad;

  // Blocked before Fast DDS starts its threads, which inherit the mask: the signals are taken
  // only by sigtimedwait() below, never by a Fast DDS thread.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  try {
    raw_dds::DdsController controller(options);
    std::fprintf(stderr, "maglev-raw-dds-controller: '%s' (key 0x%08x) on rig/%s, domain %d\n",
                 options.id.c_str(), controller.answerer().key(), options.rig.c_str(),
                 options.domain);
    const timespec period{0, 100'000'000};
    for (;;) {
      if (const auto why = controller.yield_reason()) {
        std::fprintf(stderr, "maglev-raw-dds-controller: %s\n", why->c_str());
        return kExitYielded;
      }
      controller.publish_status();
      if (sigtimedwait(&stop, nullptr, &period) > 0) break;
    }
    controller.stop_answering();
    std::fprintf(stderr,
                 "maglev-raw-dds-controller: stopping; %llu commands sent, %llu write failures\n",
                 static_cast<unsigned long long>(controller.answerer().figures().commands_sent),
                 static_cast<unsigned long long>(controller.write_failures()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maglev-raw-dds-controller: %s\n", e.what());
    return kExitRuntime;
  }
  return 0;
}
