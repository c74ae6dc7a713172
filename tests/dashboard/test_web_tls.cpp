// The gateway's web server with a certificate: https and wss only, the same token and Origin
// rules. A self-signed certificate is made with the openssl tool at test time; the client is
// Boost.Beast over Asio's SSL, trusting exactly that certificate. No DDS: a WebServer in-process
// over one rig's empty LiveFeed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "dashboard/gateway/beast.h"
#include "dashboard/gateway/web_server.h"
// After beast.h (its <utility> first).
#include <boost/asio/ssl/host_name_verification.hpp>
#include <boost/beast/ssl.hpp>

namespace maglev::dashboard {
namespace {

using namespace web;
namespace fs = std::filesystem;
namespace ssl = net::ssl;
using nlohmann::json;

class Tls : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(MAGLEV_TEST_TMP) / ("tls-" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "recordings");
    // P-256 rather than RSA: made in milliseconds. The SAN is what the client checks.
    const std::string command =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 "
        "-nodes -days 1 -subj /CN=127.0.0.1 -addext "
        "subjectAltName=IP:127.0.0.1 -keyout " +
        key() + " -out " + cert() + " 2>" + (dir_ / "openssl.log").string();
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    WebServerOptions o;
    o.port = 0;
    o.tls_cert = cert();
    o.tls_key = key();
    o.recordings_dir = (dir_ / "recordings").string();
    rigs_.add(std::make_shared<LiveRig>("ball"));
    server_ = std::make_unique<WebServer>(o, tokens_, rigs_);
    thread_ = std::thread([this] { server_->run(); });
    port_ = std::to_string(server_->port());
  }
  void TearDown() override {
    if (server_) server_->stop();
    if (thread_.joinable()) thread_.join();
    server_.reset();
    fs::remove_all(dir_);
  }
  std::string cert() const { return (dir_ / "cert.pem").string(); }
  std::string key() const { return (dir_ / "key.pem").string(); }

  /// A client context that trusts only the test's certificate and checks the name in it.
  ssl::context client_context() const {
    ssl::context ctx(ssl::context::tls_client);
    ctx.load_verify_file(cert());
    ctx.set_verify_mode(ssl::verify_peer);
    ctx.set_verify_callback(ssl::host_name_verification("127.0.0.1"));
    return ctx;
  }

  struct Response {
    int status = 0;
    std::string body, cookie;
  };
  Response https_get(const std::string& target, const std::string& origin = "") {
    net::io_context io;
    ssl::context ctx = client_context();
    beast::ssl_stream<beast::tcp_stream> stream(io, ctx);
    tcp::resolver resolver(io);
    beast::get_lowest_layer(stream).connect(resolver.resolve("127.0.0.1", port_));
    stream.handshake(ssl::stream_base::client);
    http::request<http::empty_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1:" + port_);
    if (!origin.empty()) req.set(http::field::origin, origin);
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    const auto cookie = res[http::field::set_cookie];
    return {static_cast<int>(res.result_int()), res.body(),
            std::string(cookie.data(), cookie.size())};
  }

  fs::path dir_;
  AccessTokens tokens_ = AccessTokens::generate();
  RigSet rigs_;
  std::unique_ptr<WebServer> server_;
  std::thread thread_;
  std::string port_;
};

TEST_F(Tls, HttpsWithTheSameTokenAndOriginRules) {
  ASSERT_TRUE(server_->tls());
  EXPECT_EQ(https_get("/api/status").status, 401) << "no token";
  const Response ok = https_get("/api/status?token=" + tokens_.viewer());
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(json::parse(ok.body)["role"], "viewer");
  EXPECT_NE(ok.cookie.find("; Secure"), std::string::npos) << ok.cookie;
  EXPECT_EQ(https_get("/api/status?token=" + tokens_.operator_token(), "https://127.0.0.1:" + port_)
                .status,
            200);
  EXPECT_EQ(https_get("/api/status?token=" + tokens_.viewer(), "http://127.0.0.1:" + port_).status,
            403)
      << "the plain-http origin is not the gateway's own page";
  const Response list = https_get("/api/recordings?token=" + tokens_.viewer());
  EXPECT_EQ(list.status, 200) << list.body;
  EXPECT_TRUE(json::parse(list.body)["recordings"].empty());
}

TEST_F(Tls, WssCarriesTheHello) {
  net::io_context io;
  ssl::context ctx = client_context();
  websocket::stream<beast::ssl_stream<beast::tcp_stream>> ws(io, ctx);
  tcp::resolver resolver(io);
  beast::get_lowest_layer(ws).connect(resolver.resolve("127.0.0.1", port_));
  ws.next_layer().handshake(ssl::stream_base::client);
  ws.handshake("127.0.0.1:" + port_, "/ws?token=" + tokens_.operator_token());
  beast::flat_buffer buffer;
  ws.read(buffer);
  ASSERT_TRUE(ws.got_text());
  const json hello = json::parse(beast::buffers_to_string(buffer.data()));
  EXPECT_EQ(hello["type"], "hello") << hello.dump();
  EXPECT_EQ(hello["role"], "operator");
  ws.close(websocket::close_code::normal);
}

TEST_F(Tls, PlainHttpAndClientsThatDoNotTrustTheCertificateGetNothing) {
  {
    net::io_context io;
    beast::tcp_stream stream(io);
    tcp::resolver resolver(io);
    stream.connect(resolver.resolve("127.0.0.1", port_));
    http::request<http::empty_body> req(http::verb::get, "/api/status?token=" + tokens_.viewer(),
                                        11);
    req.set(http::field::host, "127.0.0.1");
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(stream, buffer, res, ec);
    EXPECT_TRUE(ec) << "a plain-http answer from a TLS gateway: " << res.result_int();
  }
  {
    net::io_context io;
    ssl::context ctx(ssl::context::tls_client);  // the system's CAs only: not the lab's cert
    ctx.set_default_verify_paths();
    ctx.set_verify_mode(ssl::verify_peer);
    beast::ssl_stream<beast::tcp_stream> stream(io, ctx);
    tcp::resolver resolver(io);
    beast::get_lowest_layer(stream).connect(resolver.resolve("127.0.0.1", port_));
    beast::error_code ec;
    stream.handshake(ssl::stream_base::client, ec);
    EXPECT_TRUE(ec) << "a self-signed certificate was trusted";
  }
  // The server goes on serving after both.
  EXPECT_EQ(https_get("/api/status?token=" + tokens_.viewer()).status, 200);
}

TEST(TlsFiles, AMissingOrForeignCertificateOrKeyIsNamed) {
  const fs::path dir = fs::path(MAGLEV_TEST_TMP) / ("tls-files-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "junk.pem") << "not a certificate\n";
  const AccessTokens tokens = AccessTokens::generate();
  RigSet rigs;
  auto error_of = [&](const std::string& cert, const std::string& key) -> std::string {
    WebServerOptions o;
    o.port = 0;
    o.tls_cert = cert;
    o.tls_key = key;
    try {
      WebServer server(o, tokens, rigs);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(started)";
  };
  const std::string junk = (dir / "junk.pem").string();
  EXPECT_NE(error_of(junk, junk).find("--tls-cert " + junk), std::string::npos)
      << error_of(junk, junk);
  EXPECT_NE(error_of(junk, "").find("both --tls-cert and --tls-key"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace maglev::dashboard
