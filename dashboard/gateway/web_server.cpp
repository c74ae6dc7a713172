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

#include "dashboard/gateway/beast.h"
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

struct WebServer::Impl {
  WebServerOptions options;
  const AccessTokens& tokens;
  LiveFeed& feed;
  OnMessage on_message;
  std::vector<std::string> origins;
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  net::steady_timer frame_timer{io};
  std::unique_ptr<RecordingLibrary> library;  // null: no --recordings
  /// Runs the library's requests one at a time off the web thread; declared after `io` so it is
  /// joined (a load in progress finishes) before the sessions it answers are destroyed.
  net::thread_pool review_worker{1};

  class WsSession;
  std::mutex sessions_mutex;
  std::map<std::uint64_t, std::weak_ptr<WsSession>> sessions;

  // ---- WebSocket ------------------------------------------------------------------------------
  class WsSession : public std::enable_shared_from_this<WsSession> {
   public:
    WsSession(Impl& server, tcp::socket socket, std::shared_ptr<LiveFeed::Client> client)
        : server_(server), ws_(std::move(socket)), client_(std::move(client)) {}
    void start(http::request<http::string_body> req) {
      ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
      ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
        if (ec) return self->close();
        self->read();
        self->kick();
      });
    }
    /// Sends what the outbox holds, one message at a time (Beast allows one write in flight).
    void kick() {
      if (writing_ || closed_) return;
      if (client_->outbox.overflowed()) {
        closed_ = true;
        ws_.async_close(websocket::close_reason(websocket::close_code::policy_error,
                                                "too far behind on the control channel"),
                        [self = shared_from_this()](beast::error_code) { self->close(); });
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
    std::uint64_t id() const { return client_->id; }

   private:
    void write(net::const_buffer buffer) {
      writing_ = true;
      ws_.async_write(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        self->writing_ = false;
        if (ec) return self->close();
        self->kick();
      });
    }
    void read() {
      ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) return self->close();
        if (self->ws_.got_text()) {
          self->server_.on_message(*self->client_, beast::buffers_to_string(self->in_.data()));
        }
        self->in_.consume(self->in_.size());
        self->kick();
        self->read();
      });
    }
    void close() {
      closed_ = true;
      server_.feed.disconnect(client_->id);
    }

    Impl& server_;
    websocket::stream<beast::tcp_stream> ws_;
    std::shared_ptr<LiveFeed::Client> client_;
    beast::flat_buffer in_;
    std::string text_;
    std::vector<std::uint8_t> frame_;
    bool writing_ = false, closed_ = false;
  };

  // ---- HTTP -----------------------------------------------------------------------------------
  class HttpSession : public std::enable_shared_from_this<HttpSession> {
   public:
    HttpSession(Impl& server, tcp::socket socket) : server_(server), stream_(std::move(socket)) {}
    void start() {
      stream_.expires_after(std::chrono::seconds(30));
      http::async_read(stream_, buffer_, req_,
                       [self = shared_from_this()](beast::error_code ec, std::size_t) {
                         if (!ec) self->handle();
                       });
    }

   private:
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
      stream_.expires_after(std::chrono::seconds(30));
      http::async_write(stream_, *res,
                        [self = shared_from_this(), res](beast::error_code, std::size_t) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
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
      if (target == "/ws" && websocket::is_upgrade(req_)) {
        auto client = server_.feed.connect(*role);
        auto session =
            std::make_shared<WsSession>(server_, stream_.release_socket(), std::move(client));
        {
          std::lock_guard lock(server_.sessions_mutex);
          server_.sessions[session->id()] = session;
        }
        return session->start(std::move(req_));
      }
      // The cookie lets the page's own files and its WebSocket in without the token in each URL.
      const std::string cookie = "maglev_token=" + *token + "; Path=/; HttpOnly; SameSite=Strict";
      if (target == "/api/status") {
        nlohmann::json j = {{"role", *role == Role::kOperator ? "operator" : "viewer"},
                            {"clients", server_.feed.clients()}};
        return reply(http::status::ok, j.dump() + "\n", "application/json", cookie);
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
                [self = shared_from_this(), target = std::string(target), cookie] {
                  LibraryReply answer = self->server_.library->handle(target);
                  net::post(self->stream_.get_executor(),
                            [self, answer = std::move(answer), cookie]() mutable {
                              self->reply(static_cast<http::status>(answer.status),
                                          std::move(answer.body), answer.content_type, cookie);
                            });
                });
    }

    Impl& server_;
    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    http::request<http::string_body> req_;
  };

  Impl(WebServerOptions o, const AccessTokens& t, LiveFeed& f, OnMessage m)
      : options(std::move(o)), tokens(t), feed(f), on_message(std::move(m)) {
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
    origins = own_origins(options.address, acceptor.local_endpoint().port(), false);
    if (!options.recordings_dir.empty()) {
      library = std::make_unique<RecordingLibrary>(options.recordings_dir);
    }
  }

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;  // the acceptor was closed: stopping
      std::make_shared<HttpSession>(*this, std::move(socket))->start();
      accept();
    });
  }

  void schedule_frames() {
    frame_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / std::max(options.frame_hz, 1.0))));
    frame_timer.async_wait([this](beast::error_code ec) {
      if (ec) return;
      feed.make_frames();
      std::vector<std::shared_ptr<WsSession>> live;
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

WebServer::WebServer(WebServerOptions options, const AccessTokens& tokens, LiveFeed& feed,
                     OnMessage on_message)
    : impl_(std::make_unique<Impl>(std::move(options), tokens, feed, std::move(on_message))) {}

WebServer::~WebServer() = default;

unsigned short WebServer::port() const { return impl_->acceptor.local_endpoint().port(); }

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
