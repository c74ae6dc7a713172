// Who may talk to the gateway: access tokens with a role, and the browser's Origin.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace maglev::dashboard {

/// What a token allows: a viewer watches (live plots, state, recordings); an operator may also
/// send requests to the supervisor, which stays the only authority over the rig.
enum class Role { kViewer, kOperator };

/// The gateway's tokens, one per role. Made at start from the kernel's random source (128 bits,
/// hex) and printed once, or read from a file of `viewer TOKEN` / `operator TOKEN` lines (a lab
/// that hands out fixed tokens). role_of() compares in constant time, so response timing does
/// not reveal how much of a guess was right.
class AccessTokens {
 public:
  /// Fresh random tokens; throws std::runtime_error if the random source cannot be read.
  static AccessTokens generate();
  /// Tokens from `path`; throws std::runtime_error naming the file and line for a bad one
  /// (unknown role, a token shorter than 16 characters, a role given twice, a missing role).
  static AccessTokens from_file(const std::string& path);

  /// The role a presented token grants, if any.
  std::optional<Role> role_of(std::string_view token) const;
  const std::string& viewer() const { return viewer_; }
  const std::string& operator_token() const { return operator_; }

 private:
  AccessTokens(std::string viewer, std::string operator_token);
  std::string viewer_, operator_;
};

/// A random token: `bytes` bytes of /dev/urandom as lowercase hex.
std::string random_token(std::size_t bytes = 16);

/// Whether a browser request's Origin header may reach the gateway: absent (not a browser:
/// curl, a script) or one of `allowed` exactly (scheme, host and port, as browsers send it).
/// Anything else is another site's page trying to use the user's access (cross-site WebSocket
/// hijacking), which a token in a URL alone would not stop.
bool origin_allowed(std::optional<std::string_view> origin,
                    const std::vector<std::string>& allowed);

/// The origins of the gateway's own pages when it listens on `host`:`port` (with `tls`, https):
/// the address itself, and for a loopback address also "localhost" and "127.0.0.1".
std::vector<std::string> own_origins(const std::string& host, unsigned port, bool tls);

}  // namespace maglev::dashboard
