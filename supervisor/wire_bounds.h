// The string and sequence bounds of the wire that the supervisor truncates to, tied to
// the IDL: the strings at compile time (below), the sequences by
// tests/supervisor/test_idl_bounds.cpp, which reads the bounds out of the IDL text.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>

#include "transport/wire_types.h"

namespace maglev::supervisor {

/// `text` cut to its first `max_chars` characters. A bounded IDL string silently drops
/// what does not fit; cutting first makes the truncation a visible, deliberate step.
inline std::string truncated(std::string_view text, std::size_t max_chars) {
  return std::string(text.substr(0, max_chars));
}

/// The capacity of a generated bounded string member: fastddsgen 2.3 emits string<N> as
/// eprosima::fastrtps::fixed_string<N>, whose max_size is N.
template <class Member>
inline constexpr std::size_t kWireCapacity = std::remove_cvref_t<Member>::max_size;

static_assert(kWireCapacity<decltype(msg::ControllerStatus{}.controller_id())> ==
              msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorDirective{}.active_controller_id())> ==
              msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::Trip{}.subject())> == msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::Trip{}.detail())> == msg::MAX_DETAIL_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorState{}.active_controller_id())> ==
              msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorState{}.recording_path())> ==
              msg::MAX_TEXT_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorEvent{}.subject())> == msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorEvent{}.text())> == msg::MAX_TEXT_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorRequest{}.argument())> == msg::MAX_ID_LENGTH);
static_assert(kWireCapacity<decltype(msg::SupervisorRequest{}.requester())> ==
              msg::MAX_REQUESTER_LENGTH);

}  // namespace maglev::supervisor
