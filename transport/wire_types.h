// The generated wire types, with the layout checks that keep the 10 kHz types
// eligible for Fast DDS data sharing. fastddsgen 2.3 reports is_plain() even for
// structs that contain padding, in which case data sharing silently corrupts
// samples; asserting the exact size catches a member order that needs padding.
#pragma once

#include <maglev.h>
#include <maglevPubSubTypes.h>

#include <cstdint>
#include <string_view>

namespace maglev::transport {

namespace wire = ::maglev::msg;

inline constexpr std::size_t kWireChannels = wire::MAX_CHANNELS;

static_assert(sizeof(wire::PlantSample) == 2 * 8 + 4 * kWireChannels * 8 + 4 * 4,
              "PlantSample has padding: reorder its members (8-byte first)");
static_assert(sizeof(wire::VoltageCommand) == 2 * 8 + kWireChannels * 8 + 4 * 4,
              "VoltageCommand has padding: reorder its members (8-byte first)");
static_assert(alignof(wire::PlantSample) == 8 && alignof(wire::VoltageCommand) == 8);

/// Key of a controller on the 10 kHz topics: FNV-1a (32 bit) of its id. The ids
/// themselves travel on controller/status; keys keep the loop types plain. 0 means
/// "no controller" and is never produced for a non-empty id.
constexpr std::uint32_t controller_key(std::string_view id) {
  std::uint32_t hash = 2166136261u;
  for (char c : id) {
    hash ^= static_cast<std::uint8_t>(c);
    hash *= 16777619u;
  }
  return hash == 0 ? 1u : hash;
}

}  // namespace maglev::transport

namespace maglev::msg {
/// The text of idl/maglev.idl, compiled in (the omgidl schema of every recorded channel).
extern const char* const kIdlText;
}  // namespace maglev::msg
