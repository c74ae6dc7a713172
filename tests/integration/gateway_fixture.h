// maglev-gateway started against the real lockstep rig, for the gateway's own tests
// (test_gateway.cpp) and the browser's (test_web_dashboard.cpp): its address and tokens read
// from what it prints, an HTTP GET, and a Beast WebSocket client.
#pragma once

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>

#include "dashboard/gateway/beast.h"
#include "loop_fixture.h"

namespace maglev::testing {

class GatewayTest : public LoopTest {
 protected:
  using json = nlohmann::json;

  /// Starts maglev-gateway as process `name` on a free port, with `extra` arguments, serving
  /// `rigs` (default: the test's rig_; each a --rig); reads its port and tokens from what it
  /// prints (into port_, viewer_token_, operator_token_, which keep the newest gateway's) and
  /// returns the port.
  std::string start_gateway(const std::vector<std::string>& extra = {},
                            const std::string& name = "gateway",
                            const std::optional<std::vector<std::string>>& rigs = std::nullopt) {
    std::vector<std::string> argv{binary("maglev-gateway"), "--port", "0"};
    for (const auto& rig : rigs.value_or(std::vector<std::string>{rig_})) {
      argv.insert(argv.end(), {"--rig", rig});
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    processes_[name] = std::make_unique<Process>(name, argv, work_dir_.string(),
                                                 (work_dir_ / (name + ".log")).string());
    const std::regex line(R"(operator: http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+))");
    const std::regex viewer_line(R"(viewer: +http://127\.0\.0\.1:\d+/\?token=([0-9a-f]+))");
    EXPECT_TRUE(wait_until(
        [&] {
          const std::string log = processes_.at(name)->log();
          std::smatch m, v;
          if (!std::regex_search(log, m, line) || !std::regex_search(log, v, viewer_line)) {
            return false;
          }
          port_ = m[1];
          operator_token_ = m[2];
          viewer_token_ = v[1];
          return true;
        },
        20))
        << processes_.at(name)->log();
    return port_;
  }

  struct Response {
    int status = 0;
    std::string content_type, body;
  };
  /// An HTTP GET of the newest gateway (or the one on `port`), with `origin` when given.
  Response http_get(const std::string& target, const std::string& origin = "",
                    const std::string& port = "") {
    namespace web = dashboard::web;
    web::net::io_context io;
    web::tcp::resolver resolver(io);
    web::beast::tcp_stream stream(io);
    stream.connect(resolver.resolve("127.0.0.1", port.empty() ? port_ : port));
    web::http::request<web::http::empty_body> req(web::http::verb::get, target, 11);
    req.set(web::http::field::host, "127.0.0.1");
    if (!origin.empty()) req.set(web::http::field::origin, origin);
    web::http::write(stream, req);
    web::beast::flat_buffer buffer;
    web::http::response<web::http::string_body> res;
    web::http::read(stream, buffer, res);
    const auto type = res[web::http::field::content_type];
    return {static_cast<int>(res.result_int()), std::string(type.data(), type.size()), res.body()};
  }
  int http_status(const std::string& target, const std::string& origin = "") {
    return http_get(target, origin).status;
  }

  /// A browser's WebSocket, without the browser.
  struct Client {
    dashboard::web::net::io_context io;
    dashboard::web::websocket::stream<dashboard::web::tcp::socket> ws{io};
    /// The WebSocket of `rig` (empty: the gateway's default rig).
    void open(const std::string& port, const std::string& token, const std::string& rig = "") {
      dashboard::web::tcp::resolver resolver(io);
      dashboard::web::net::connect(ws.next_layer(), resolver.resolve("127.0.0.1", port));
      ws.handshake("127.0.0.1:" + port,
                   "/ws?token=" + token + (rig.empty() ? std::string() : "&rig=" + rig));
    }
    /// The next message: text as JSON (binary: an object {"binary": size}), into `frame`. None
    /// within `wait` is a test failure and a null message (the socket is of no further use):
    /// a gateway that falls silent must fail the test, not hang it until ctest's timeout.
    json next(std::vector<std::uint8_t>* frame = nullptr,
              std::chrono::milliseconds wait = std::chrono::seconds(30)) {
      namespace beast = dashboard::web::beast;
      beast::flat_buffer buffer;
      bool done = false;
      beast::error_code ec;
      ws.async_read(buffer, [&](beast::error_code e, std::size_t) {
        done = true;
        ec = e;
      });
      io.restart();
      io.run_for(wait);
      if (!done) {
        beast::error_code ignored;
        ws.next_layer().cancel(ignored);
        io.restart();
        io.run();  // the cancelled read's handler
        ADD_FAILURE() << "no message from the gateway within " << wait.count() << " ms";
        return json();
      }
      if (ec) throw beast::system_error(ec);
      if (ws.got_text()) {
        return json::parse(dashboard::web::beast::buffers_to_string(buffer.data()));
      }
      const auto* p = static_cast<const std::uint8_t*>(buffer.data().data());
      if (frame) frame->assign(p, p + buffer.size());
      return json{{"binary", buffer.size()}};
    }
    /// Reads until `want(message)` or `limit` messages.
    json until(const std::function<bool(const json&)>& want, int limit = 2000,
               std::vector<std::uint8_t>* frame = nullptr) {
      for (int i = 0; i < limit; ++i) {
        json m = next(frame);
        if (m.is_null() || want(m)) return m;
      }
      return json();
    }
    /// Every message that comes within `wait` (binary as in next()); the socket is of no further
    /// use afterwards (its read is cancelled).
    std::vector<json> all_within(std::chrono::milliseconds wait) {
      namespace beast = dashboard::web::beast;
      std::vector<json> got;
      beast::flat_buffer buffer;
      std::function<void()> read_one = [&] {
        ws.async_read(buffer, [&](beast::error_code ec, std::size_t) {
          if (ec) return;
          got.push_back(ws.got_text() ? json::parse(beast::buffers_to_string(buffer.data()))
                                      : json{{"binary", buffer.size()}});
          buffer.consume(buffer.size());
          read_one();
        });
      };
      read_one();
      io.restart();
      io.run_for(wait);
      beast::error_code ignored;
      ws.next_layer().cancel(ignored);
      io.restart();
      io.run();  // the cancelled read's handler
      return got;
    }
    void send(const json& m) {
      ws.text(true);
      ws.write(dashboard::web::net::buffer(m.dump()));
    }
  };

  std::string port_, operator_token_, viewer_token_;
};

}  // namespace maglev::testing
