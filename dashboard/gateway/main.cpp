// maglev-gateway: one rig's live view and controls for browsers. Wiring only.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <thread>

#include "dashboard/gateway/gateway_node.h"
#include "dashboard/gateway/web_server.h"
#include "transport/thread_guard.h"

int main(int argc, char** argv) {
  namespace db = maglev::dashboard;
  spdlog::set_default_logger(spdlog::stderr_color_mt("maglev-gateway"));
  CLI::App app{"maglev-gateway: a rig's live plots, state and controls for browsers"};
  maglev::transport::ParticipantConfig participant;
  participant.name = "gateway";
  db::WebServerOptions web;
  std::string tokens_file;
  app.add_option("--rig", participant.rig, "rig name")->capture_default_str();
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
  try {
    const auto tokens = tokens_file.empty() ? db::AccessTokens::generate()
                                            : db::AccessTokens::from_file(tokens_file);
    const sigset_t signals = maglev::transport::block_stop_signals();
    std::atomic<bool> dds_thread_died{false};
    maglev::transport::install_thread_guard(
        {.process = "maglev-gateway",
         .consequence = "the gateway exits (status 3); browsers lose their view, the rig is "
                        "unaffected",
         .failed = &dds_thread_died});
    db::LiveFeed feed;
    maglev::transport::Participant dds(participant);
    db::GatewayNode node(dds, feed);
    db::WebServer server(web, tokens, feed,
                         [&](const db::LiveFeed::Client& c, const std::string& text) {
                           node.on_client_message(c, text);
                         });
    if (std::error_code ec;
        !web.recordings_dir.empty() && !std::filesystem::is_directory(web.recordings_dir, ec)) {
      // Not fatal: the supervisor makes the directory with its first recording.
      spdlog::warn("--recordings {}: no such directory (yet); the list stays empty until it is",
                   web.recordings_dir);
    }
    const std::string base = std::string(server.tls() ? "https://" : "http://") + web.address +
                             ":" + std::to_string(server.port());
    // Printed once, to stdout: whoever started the gateway hands them out.
    std::cout << "maglev-gateway of rig '" << participant.rig << "' on " << base << "\n"
              << "  viewer:   " << base << "/?token=" << tokens.viewer() << "\n"
              << "  operator: " << base << "/?token=" << tokens.operator_token() << std::endl;
    std::thread web_thread([&] { server.run(); });
    const int signal =
        maglev::transport::wait_for_stop_signal(signals, dds_thread_died, "maglev-gateway", 3);
    spdlog::info("signal {}: stopping", signal);
    server.stop();
    web_thread.join();
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
