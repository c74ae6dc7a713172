// maglev-gateway: one rig's live view and controls for browsers, or several rigs'. Wiring only.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <thread>

#include "dashboard/gateway/rig_feeds.h"
#include "dashboard/gateway/rig_set.h"
#include "dashboard/gateway/web_server.h"
#include "transport/thread_guard.h"

namespace db = maglev::dashboard;
namespace transport = maglev::transport;

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("maglev-gateway"));
  CLI::App app{"maglev-gateway: a rig's live plots, state and controls for browsers"};
  transport::ParticipantConfig participant;
  participant.name = "gateway";
  std::vector<std::string> rig_names{"ball"};
  bool all_rigs = false;
  db::WebServerOptions web;
  std::string tokens_file;
  app.add_option("--rig", rig_names,
                 "rig name; repeat it for several rigs (the first is the default of /ws)")
      ->capture_default_str();
  app.add_flag("--all-rigs", all_rigs,
               "also serve every rig discovered on the domain (a plant/info writer in partition "
               "rig/NAME); without --rig, only those");
  app.add_option("--domain", participant.domain_id, "DDS domain (default: MAGLEV_DDS_DOMAIN or 0)");
  app.add_option("--identity", participant.identity,
                 "DDS Security identity DIR/NAME (deploy/security/make-lab-pki.sh: gateway)");
  app.add_option("--listen", web.address,
                 "address to listen on; the default keeps the gateway to this machine")
      ->capture_default_str();
  app.add_option("--port", web.port, "TCP port (0: any free one)")->capture_default_str();
  app.add_option("--tokens", tokens_file,
                 "file of `viewer TOKEN` and `operator TOKEN` lines (default: fresh random "
                 "tokens, printed once)");
  app.add_option("--web-root", web.web_root, "the built browser app to serve");
  app.add_option("--recordings", web.recordings_dir,
                 "a recordings directory to serve for review (the supervisor's recordings_dir, "
                 "e.g. recordings)");
  auto* cert =
      app.add_option("--tls-cert", web.tls_cert,
                     "PEM certificate (chain): serve https and wss only, for a lab network")
          ->check(CLI::ExistingFile);
  app.add_option("--tls-key", web.tls_key, "the certificate's PEM private key")
      ->check(CLI::ExistingFile)
      ->needs(cert);
  cert->needs(app.get_option("--tls-key"));
  app.add_option("--frame-hz", web.frame_hz, "plot frames per second to each browser")
      ->check(CLI::Range(1.0, 120.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (all_rigs && app.count("--rig") == 0) rig_names.clear();
  for (const auto& name : rig_names) {
    if (!db::RigSet::valid_name(name)) {
      std::cerr << "--rig '" << name << "': a rig name is 1 to 64 of A-Z a-z 0-9 . _ -\n";
      return 2;
    }
  }
  try {
    const auto tokens = tokens_file.empty() ? db::AccessTokens::generate()
                                            : db::AccessTokens::from_file(tokens_file);
    const sigset_t signals = transport::block_stop_signals();
    std::atomic<bool> dds_thread_died{false};
    transport::install_thread_guard(
        {.process = "maglev-gateway",
         .consequence = "the gateway exits (status 3); browsers lose their view, the rigs are "
                        "unaffected",
         .failed = &dds_thread_died});
    db::RigSet rigs;
    db::RigFeeds feeds(participant, rigs);
    for (const auto& name : rig_names) feeds.add(name);  // a repeated name: served once
    db::WebServer server(web, tokens, rigs);
    if (std::error_code ec;
        !web.recordings_dir.empty() && !std::filesystem::is_directory(web.recordings_dir, ec)) {
      // Not fatal: the supervisor makes the directory with its first recording.
      spdlog::warn("--recordings {}: no such directory (yet); the list stays empty until it is",
                   web.recordings_dir);
    }
    const std::string base = std::string(server.tls() ? "https://" : "http://") + web.address +
                             ":" + std::to_string(server.port());
    // A rig's own page, with the viewer's token (an operator's URL takes "rig=" the same way).
    const auto rig_line = [&](const std::string& name) {
      return "  rig '" + name + "': " + base + "/?rig=" + name + "&token=" + tokens.viewer();
    };
    const auto names = rigs.names();
    std::string served = names.size() == 1 ? "rig " : names.empty() ? "" : "rigs ";
    for (std::size_t i = 0; i < names.size(); ++i) {
      served += (i == 0 ? "'" : ", '") + names[i] + "'";
    }
    if (all_rigs)
      served += names.empty() ? "every rig it discovers" : " and every rig it discovers";
    // Printed once, to stdout: whoever started the gateway hands them out. The viewer and
    // operator lines stay the first two URLs (deploy/procs.sh and the tests read them); they
    // open the default rig.
    std::cout << "maglev-gateway of " << served << " on " << base << "\n"
              << "  viewer:   " << base << "/?token=" << tokens.viewer() << "\n"
              << "  operator: " << base << "/?token=" << tokens.operator_token() << "\n";
    if (names.size() > 1 || all_rigs) {
      for (const auto& name : names) std::cout << rig_line(name) << "\n";
    }
    std::cout << std::flush;
    if (all_rigs) {
      feeds.discover([&](const std::string& name) {
        spdlog::info("rig '{}' discovered: serving it", name);
        std::cout << rig_line(name) << std::endl;
      });
    }
    std::thread web_thread([&] { server.run(); });
    const int signal =
        transport::wait_for_stop_signal(signals, dds_thread_died, "maglev-gateway", 3);
    spdlog::info("signal {}: stopping", signal);
    server.stop();
    web_thread.join();
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
