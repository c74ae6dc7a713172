// What a DDS Security identity says of itself: the subject the lab CA signed
// (deploy/security/make-lab-pki.sh), read by every process that decides who may do what.
#pragma once

#include <string>
#include <string_view>

namespace maglev::transport {

/// The role of a DDS Security identity: the OU of its certificate's subject
/// ("/O=maglev-lab/OU=operator/CN=alice", as Fast DDS prints it, or RFC 2253's
/// "CN=alice,OU=operator,O=maglev-lab"). "" when the subject names none.
std::string role_of_subject(std::string_view subject);

/// "/O=maglev-lab/OU=operator/CN=alice" as "CN=alice,OU=operator,O=maglev-lab" (RFC 2253's
/// order, most specific first), so that the name survives the 31 characters of an event's
/// subject; any other text as it is.
std::string subject_for_display(std::string_view subject);

}  // namespace maglev::transport
