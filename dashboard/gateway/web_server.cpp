#include "dashboard/gateway/web_server.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "dashboard/gateway/beast.h"
// After beast.h (its <utility> first); here only: Asio's SSL headers need OpenSSL at link time.
#include <boost/beast/ssl.hpp>

#include "dashboard/gateway/recording_library.h"

namespace maglev::dashboard {
namespace {

using namespace web;

/// Beast 1.74 has boost::string_view; the rest of this file std::string_view.
std::string_view sv(beast::string_view s) { return {s.data(), s.size()}; }

/// The value of `key` in a URL's query ("/ws?token=abc" → "abc").
std::optional<std::string> query_value(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == key) {
      return std::string(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

std::optional<std::string> presented_token(const http::request<http::string_body>& req) {
  if (auto q = query_value(sv(req.target()), "token")) return q;
  const std::string_view auth = sv(req[http::field::authorization]);
  if (auth.starts_with("Bearer ")) return std::string(auth.substr(7));
  const std::string_view cookies = sv(req[http::field::cookie]);
  constexpr std::string_view kCookie = "maglev_token=";
  if (const auto at = cookies.find(kCookie); at != std::string_view::npos) {
    const auto start = at + kCookie.size();
    return std::string(cookies.substr(start, cookies.find(';', start) - start));
  }
  return std::nullopt;
}

std::string_view content_type(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript";
  if (ext == ".css") return "text/css";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

}  // namespace

/// A browser's connection with --tls-cert: TLS over the same TCP stream.
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

struct WebServer::Impl {
  WebServerOptions options;
  const AccessTokens& tokens;
  const RigSet& rigs;
  std::vector<std::string> origins;
  /// With --tls-cert and --tls-key: https and wss only. Before `io`: the TLS sessions still
  /// queued there when it is destroyed use it.
  std::optional<net::ssl::context> tls;
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  net::steady_timer frame_timer{io};
  std::unique_ptr<RecordingLibrary> library;  // null: no --recordings
  /// Runs the library's requests one at a time off the web thread; declared after `io` so it is
  /// joined (a load in progress finishes) before the sessions it answers are destroyed.
  net::thread_pool review_worker{1};

  /// What the frame timer wakes: a WebSocket session, over TCP or TLS.
  struct Kickable {
    virtual ~Kickable() = default;
    virtual void kick() = 0;
  };
  std::mutex sessions_mutex;
  /// By a number of the server's own: client ids are per rig (LiveFeed), so they repeat.
  std::map<std::uint64_t, std::weak_ptr<Kickable>> sessions;
  std::uint64_t next_session = 1;

  // ---- WebSocket ------------------------------------------------------------------------------
  template <class Stream>
  class WsSession : public Kickable, public std::enable_shared_from_this<WsSession<Stream>> {
   public:
    WsSession(Impl& server, Stream stream, std::shared_ptr<LiveRig> rig,
              std::shared_ptr<LiveFeed::Client> client)
        : server_(server),
          ws_(std::move(stream)),
          rig_(std::move(rig)),
          client_(std::move(client)) {}
    void start(http::request<http::string_body> req) {
      // The HTTP request's deadline came along with the stream; the WebSocket keeps its own.
      beast::get_lowest_layer(ws_).expires_never();
      ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
      ws_.async_accept(req, [self = this->shared_from_this()](beast::error_code ec) {
        if (ec) return self->close();
        self->read();
        self->kick();
      });
    }
    /// Sends what the outbox holds, one message at a time (Beast allows one write in flight).
    void kick() override {
      if (writing_ || closed_) return;
      if (client_->outbox.overflowed()) {
        closed_ = true;
        ws_.async_close(websocket::close_reason(websocket::close_code::policy_error,
                                                "too far behind on the control channel"),
                        [self = this->shared_from_this()](beast::error_code) { self->close(); });
        return;
      }
      auto next = client_->outbox.take();
      if (next.control) {
        text_ = std::move(*next.control);
        ws_.text(true);
        write(net::buffer(text_));
      } else if (next.frame) {
        frame_ = std::move(*next.frame);
        ws_.binary(true);
        write(net::buffer(frame_));
      }
    }

   private:
    void write(net::const_buffer buffer) {
      writing_ = true;
      ws_.async_write(buffer, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
        self->writing_ = false;
        if (ec) return self->close();
        self->kick();
      });
    }
    void read() {
      ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) return self->close();
        if (self->ws_.got_text() && self->rig_->on_message) {
          self->rig_->on_message(*self->client_, beast::buffers_to_string(self->in_.data()));
        }
        self->in_.consume(self->in_.size());
        self->kick();
        self->read();
      });
    }
    void close() {
      closed_ = true;
      rig_->feed.disconnect(client_->id);
    }

    Impl& server_;
    websocket::stream<Stream> ws_;
    std::shared_ptr<LiveRig> rig_;  // kept alive by its sessions
    std::shared_ptr<LiveFeed::Client> client_;
    beast::flat_buffer in_;
    std::string text_;
    std::vector<std::uint8_t> frame_;
    bool writing_ = false, closed_ = false;
  };

  // ---- HTTP -----------------------------------------------------------------------------------
  template <class Stream>
  class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
   public:
    static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;
    /// `args`: the accepted socket, and for TLS the server's context.
    template <class... Args>
    HttpSession(Impl& server, Args&&... args)
        : server_(server), stream_(std::forward<Args>(args)...) {}
    void start() {
      beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(30));
      if constexpr (kTls) {
        stream_.async_handshake(net::ssl::stream_base::server,
                                [self = this->shared_from_this()](beast::error_code ec) {
                                  if (!ec) self->read();  // else not TLS, or not our cert
                                });
      } else {
        read();
      }
    }

   private:
    void read() {
      http::async_read(stream_, buffer_, req_,
                       [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                         if (!ec) self->handle();
                       });
    }
    void reply(http::status status, std::string body, std::string_view type = "text/plain",
               std::string cookie = "") {
      auto res = std::make_shared<http::response<http::string_body>>(status, req_.version());
      res->set(http::field::server, "maglev-gateway");
      res->set(http::field::content_type, beast::string_view(type.data(), type.size()));
      res->set(http::field::cache_control, "no-store");
      if (!cookie.empty()) res->set(http::field::set_cookie, cookie);
      res->keep_alive(false);
      res->body() = std::move(body);
      res->prepare_payload();
      // The 30 s count from now: a review request's load may have used up the read's.
      beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(30));
      http::async_write(stream_, *res,
                        [self = this->shared_from_this(), res](beast::error_code, std::size_t) {
                          if constexpr (kTls) {
                            // close_notify, so the browser knows the body is complete.
                            self->stream_.async_shutdown([self](beast::error_code) {});
                          } else {
                            beast::error_code ignored;
                            self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          }
                        });
    }
    void handle() {
      const std::optional<std::string_view> origin =
          req_.find(http::field::origin) == req_.end()
              ? std::nullopt
              : std::optional<std::string_view>(sv(req_[http::field::origin]));
      if (!origin_allowed(origin, server_.origins)) {
        return reply(http::status::forbidden, "origin not allowed: " + std::string(*origin) + "\n");
      }
      const auto token = presented_token(req_);
      const auto role = token ? server_.tokens.role_of(*token) : std::nullopt;
      if (!role) {
        return reply(http::status::unauthorized,
                     "an access token is needed (?token=, as printed when the gateway started)\n");
      }
      const std::string_view full = sv(req_.target());
      const std::string target(full.substr(0, full.find('?')));
      if (target == "/ws") {
        // Before any upgrade: a browser told 404 and the rigs there are can offer them.
        const std::string name = query_value(full, "rig").value_or("");
        auto rig = server_.rigs.find(name);
        if (!rig) return reply(http::status::not_found, server_.rigs.unknown_rig_text(name));
        if (websocket::is_upgrade(req_)) {
          auto client = rig->feed.connect(*role, server_.rigs.names());
          auto session = std::make_shared<WsSession<Stream>>(server_, std::move(stream_),
                                                             std::move(rig), std::move(client));
          {
            std::lock_guard lock(server_.sessions_mutex);
            server_.sessions[server_.next_session++] = session;
          }
          return session->start(std::move(req_));
        }
      }
      // The cookie lets the page's own files and its WebSocket in without the token in each URL.
      const std::string cookie = "maglev_token=" + *token + "; Path=/; HttpOnly; SameSite=Strict" +
                                 (kTls ? "; Secure" : "");
      if (target == "/api/status") {
        nlohmann::json j = {{"role", *role == Role::kOperator ? "operator" : "viewer"},
                            {"clients", server_.rigs.clients()},
                            {"frames_dropped", server_.rigs.frames_dropped()},
                            {"commands_unplotted", server_.rigs.commands_unplotted()},
                            {"rigs", server_.rigs.names()}};
        return reply(http::status::ok, j.dump() + "\n", "application/json", cookie);
      }
      if (target == "/api/rigs") {
        return reply(http::status::ok, server_.rigs.rigs_json() + "\n", "application/json", cookie);
      }
      if (RecordingLibrary::serves(target)) return review(full, cookie);
      if (server_.options.web_root.empty()) {
        return reply(http::status::not_found,
                     "this gateway serves no web app (start it with --web-root DIR)\n");
      }
      const std::filesystem::path relative = target == "/" ? "index.html" : target.substr(1);
      if (relative.string().find("..") != std::string::npos) {
        return reply(http::status::bad_request, "bad path\n");
      }
      const auto file = std::filesystem::path(server_.options.web_root) / relative;
      std::ifstream in(file, std::ios::binary);
      if (!in) return reply(http::status::not_found, "not found: " + target + "\n");
      std::ostringstream body;
      body << in.rdbuf();
      reply(http::status::ok, body.str(), content_type(file), cookie);
    }

    /// A review request: answered by the library on the worker, the reply written back here.
    void review(std::string_view target, const std::string& cookie) {
      if (!server_.library) {
        return reply(http::status::not_found,
                     "this gateway serves no recordings (start it with --recordings DIR)\n");
      }
      if (req_.method() != http::verb::get) {
        return reply(http::status::method_not_allowed, "recordings are read with GET\n");
      }
      net::post(server_.review_worker,
                [self = this->shared_from_this(), target = std::string(target), cookie] {
                  LibraryReply answer = self->server_.library->handle(target);
                  net::post(self->stream_.get_executor(),
                            [self, answer = std::move(answer), cookie]() mutable {
                              self->reply(static_cast<http::status>(answer.status),
                                          std::move(answer.body), answer.content_type, cookie);
                            });
                });
    }

    Impl& server_;
    Stream stream_;
    beast::flat_buffer buffer_;
    http::request<http::string_body> req_;
  };

  Impl(WebServerOptions o, const AccessTokens& t, const RigSet& r)
      : options(std::move(o)), tokens(t), rigs(r) {
    beast::error_code ec;
    const auto address = net::ip::make_address(options.address, ec);
    if (ec) throw std::runtime_error("gateway: '" + options.address + "' is not an IP address");
    const tcp::endpoint endpoint(address, options.port);
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      throw std::runtime_error("gateway: cannot listen on " + options.address + ":" +
                               std::to_string(options.port) + ": " + ec.message());
    }
    if (!options.tls_cert.empty() || !options.tls_key.empty()) load_tls();
    origins = own_origins(options.address, acceptor.local_endpoint().port(), tls.has_value());
    if (!options.recordings_dir.empty()) {
      library = std::make_unique<RecordingLibrary>(options.recordings_dir);
    }
  }

  /// TLS 1.2 or later with the lab's certificate (chain) and key, PEM.
  void load_tls() {
    if (options.tls_cert.empty() || options.tls_key.empty()) {
      throw std::runtime_error("gateway: TLS needs both --tls-cert and --tls-key");
    }
    tls.emplace(net::ssl::context::tls_server);
    tls->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                     net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                     net::ssl::context::no_tlsv1_1);
    beast::error_code ec;
    tls->use_certificate_chain_file(options.tls_cert, ec);
    if (ec) {
      throw std::runtime_error("gateway: --tls-cert " + options.tls_cert +
                               ": not a PEM certificate (" + ec.message() + ")");
    }
    tls->use_private_key_file(options.tls_key, net::ssl::context::pem, ec);
    if (ec) {
      throw std::runtime_error("gateway: --tls-key " + options.tls_key +
                               ": not a PEM private key, or not the certificate's (" +
                               ec.message() + ")");
    }
  }

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;  // the acceptor was closed: stopping
      if (tls) {
        std::make_shared<HttpSession<TlsStream>>(*this, std::move(socket), *tls)->start();
      } else {
        std::make_shared<HttpSession<beast::tcp_stream>>(*this, std::move(socket))->start();
      }
      accept();
    });
  }

  void schedule_frames() {
    frame_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / std::max(options.frame_hz, 1.0))));
    frame_timer.async_wait([this](beast::error_code ec) {
      if (ec) return;
      for (const auto& rig : rigs.all()) rig->feed.make_frames();
      std::vector<std::shared_ptr<Kickable>> live;
      {
        std::lock_guard lock(sessions_mutex);
        for (auto it = sessions.begin(); it != sessions.end();) {
          if (auto s = it->second.lock()) {
            live.push_back(std::move(s));
            ++it;
          } else {
            it = sessions.erase(it);
          }
        }
      }
      for (auto& s : live) s->kick();
      schedule_frames();
    });
  }
};

WebServer::WebServer(WebServerOptions options, const AccessTokens& tokens, const RigSet& rigs)
    : impl_(std::make_unique<Impl>(std::move(options), tokens, rigs)) {}

WebServer::~WebServer() = default;

unsigned short WebServer::port() const { return impl_->acceptor.local_endpoint().port(); }

bool WebServer::tls() const { return impl_->tls.has_value(); }

void WebServer::run() {
  impl_->accept();
  impl_->schedule_frames();
  impl_->io.run();
}

void WebServer::stop() {
  net::post(impl_->io, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->frame_timer.cancel();
    impl_->io.stop();
  });
}

}  // namespace maglev::dashboard
