// Who may ask the supervisor for what, when requests come from authenticated identities.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "transport/identity.h"

namespace maglev::supervisor {

/// The identity's role and display name live with the identity (transport/identity.h).
using transport::role_of_subject;
using transport::subject_for_display;

/// The role table: an operator may ask for anything; anyone else authenticated (a controller,
/// the plant, a recorder, another supervisor) only for an e-stop, which can only make the rig
/// safer; a viewer for nothing. An unknown role is treated as a viewer.
bool role_allows(std::string_view role, std::uint32_t action);

}  // namespace maglev::supervisor
