#include "supervisor/roles.h"

#include "transport/wire_types.h"

namespace maglev::supervisor {

bool role_allows(std::string_view role, std::uint32_t action) {
  if (role == "operator") return true;
  const bool authenticated_party =
      role == "controller" || role == "plant" || role == "supervisor" || role == "recorder";
  return authenticated_party && action == msg::REQUEST_ESTOP;
}

}  // namespace maglev::supervisor
