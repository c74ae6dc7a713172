// The gateway's HTTP and WebSocket server (Boost.Beast): tokens, Origin, static files, frames.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "dashboard/gateway/access.h"
#include "dashboard/gateway/rig_set.h"

namespace maglev::dashboard {

struct WebServerOptions {
  std::string address = "127.0.0.1";  ///< loopback unless a lab asks for more
  unsigned short port = 8090;         ///< 0: any free port (port() says which)
  std::string web_root;               ///< the built browser app; empty: none served
  double frame_hz = 30.0;             ///< plot frames per second to each browser
  std::string recordings_dir;         ///< served for review (recording_library.h); empty: none
  /// PEM certificate (chain) and private key: https and wss only, with the same tokens and an
  /// https Origin; both empty: plain http (loopback, or a lab network the lab trusts).
  std::string tls_cert, tls_key;
};

/// Serves the LiveFeeds of a RigSet. Every request needs a token (`?token=`, `Authorization:
/// Bearer`, or the cookie the first page load sets) and, from a browser, an Origin of the
/// gateway's own pages; otherwise 401 / 403. `GET /ws?rig=NAME` (no rig: the set's first)
/// upgrades to that rig's WebSocket, a rig not in the set answers 404 naming those that are:
/// text messages are the control channel both ways (JSON), binary ones the plot frames
/// (frame_codec.h), and a browser's messages go to its own rig's handler only. `GET /api/rigs`
/// and `/api/status` answer JSON; `/api/recordings…` and `/api/compare` are RecordingLibrary's,
/// answered on a
/// worker thread of their own (decoding a long recording takes seconds, which the live plots
/// must not wait for); anything else is a file under web_root. With a certificate all of it is
/// served over TLS only (https, wss), the rules unchanged. One thread runs all sessions; a slow
/// browser only ever makes its own outbox drop frames.
class WebServer {
 public:
  /// Binds at once; throws std::runtime_error naming the address if it cannot, or the file of a
  /// TLS certificate or key it cannot use. `rigs` may grow while it runs (--all-rigs).
  WebServer(WebServerOptions options, const AccessTokens& tokens, const RigSet& rigs);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  unsigned short port() const;
  /// Whether it serves https and wss (WebServerOptions::tls_cert).
  bool tls() const;
  /// Runs until stop() (from any thread).
  void run();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maglev::dashboard
