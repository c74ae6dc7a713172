#include "dashboard/gateway/access.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maglev::dashboard {
namespace {

bool equal_in_constant_time(std::string_view a, std::string_view b) {
  // The length is not secret (every token has the same); the content is.
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

}  // namespace

std::string random_token(std::size_t bytes) {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  std::string raw(bytes, '\0');
  if (!urandom.read(raw.data(), static_cast<std::streamsize>(bytes))) {
    throw std::runtime_error("cannot read /dev/urandom for an access token");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes);
  for (unsigned char c : raw) {
    out.push_back(kHex[c >> 4]);
    out.push_back(kHex[c & 15]);
  }
  return out;
}

AccessTokens::AccessTokens(std::string viewer, std::string operator_token)
    : viewer_(std::move(viewer)), operator_(std::move(operator_token)) {}

AccessTokens AccessTokens::generate() { return AccessTokens(random_token(), random_token()); }

AccessTokens AccessTokens::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the token file");
  std::string viewer, operator_token, line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::string role, token, extra;
    if (!(words >> role) || role.front() == '#') continue;
    const auto fail = [&](const std::string& what) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + what);
    };
    if (!(words >> token) || (words >> extra)) fail("expected `viewer TOKEN` or `operator TOKEN`");
    if (token.size() < 16)
      fail("a token of at least 16 characters, not " + std::to_string(token.size()));
    std::string* slot = role == "viewer" ? &viewer : role == "operator" ? &operator_token : nullptr;
    if (slot == nullptr) fail("unknown role '" + role + "' (viewer or operator)");
    if (!slot->empty()) fail("the " + role + " token is given twice");
    *slot = token;
  }
  if (viewer.empty() || operator_token.empty()) {
    throw std::runtime_error(path + ": needs a viewer and an operator token");
  }
  if (viewer == operator_token) throw std::runtime_error(path + ": the two roles share a token");
  return AccessTokens(viewer, operator_token);
}

std::optional<Role> AccessTokens::role_of(std::string_view token) const {
  // Both compared whatever the first gives, so the time does not tell the roles apart.
  const bool is_operator = equal_in_constant_time(token, operator_);
  const bool is_viewer = equal_in_constant_time(token, viewer_);
  if (is_operator) return Role::kOperator;
  if (is_viewer) return Role::kViewer;
  return std::nullopt;
}

bool origin_allowed(std::optional<std::string_view> origin,
                    const std::vector<std::string>& allowed) {
  if (!origin) return true;
  for (const auto& a : allowed) {
    if (*origin == a) return true;
  }
  return false;
}

std::vector<std::string> own_origins(const std::string& host, unsigned port, bool tls) {
  const std::string scheme = tls ? "https://" : "http://";
  const std::string suffix = ":" + std::to_string(port);
  // An IPv6 literal is bracketed in a URL, hence in an Origin.
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  std::vector<std::string> out{scheme + shown + suffix};
  if (host == "127.0.0.1" || host == "localhost" || host == "::1") {
    for (const char* loopback : {"127.0.0.1", "localhost"}) {
      const std::string o = scheme + loopback + suffix;
      if (o != out.front()) out.push_back(o);
    }
  }
  return out;
}

}  // namespace maglev::dashboard
