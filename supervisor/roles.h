// Who may ask the supervisor for what, when requests come from authenticated identities.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace maglev::supervisor {

/// The role of a DDS Security identity: the OU of its certificate's subject, which the lab CA
/// signed (deploy/security/make-lab-pki.sh: "/O=maglev-lab/OU=operator/CN=alice", as Fast DDS
/// prints it). "" when the subject names none.
std::string role_of_subject(std::string_view subject);

/// "/O=maglev-lab/OU=operator/CN=alice" as "CN=alice,OU=operator,O=maglev-lab" (RFC 2253's
/// order, most specific first), so that the name survives the 31 characters of an event's
/// subject; any other text as it is.
std::string subject_for_display(std::string_view subject);

/// The role table: an operator may ask for anything; anyone else authenticated (a controller,
/// the plant, a recorder, another supervisor) only for an e-stop, which can only make the rig
/// safer; a viewer for nothing. An unknown role is treated as a viewer.
bool role_allows(std::string_view role, std::uint32_t action);

}  // namespace maglev::supervisor
