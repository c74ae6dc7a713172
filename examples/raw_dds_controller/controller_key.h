// The controller key of idl/PROTOCOL.md ("Key"): FNV-1a (32 bit) of the id's bytes.
#pragma once

#include <cstdint>
#include <string_view>

namespace raw_dds {

constexpr std::uint32_t controller_key(std::string_view id) {
  std::uint32_t h = 2166136261u;
  for (const char c : id) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 16777619u;
  }
  return h == 0 ? 1u : h;
}

// The document's worked examples: if these fail, the document or this function is wrong.
static_assert(controller_key("pd") == 0x4d4e53d1u);
static_assert(controller_key("servo") == 0x08ad2ce2u);

}  // namespace raw_dds
