// Deterministic message payloads shared by the unit tests and the
// conformance file writer (which must not depend on GoogleTest).
#pragma once

#include <cstdint>
#include <vector>

namespace maglev::mcap::test {

/// Deterministic payload for message `i` of channel `ch`: the length varies
/// (so chunk boundaries fall at odd places) and every byte depends on both.
inline std::vector<uint8_t> payload(uint16_t ch, uint32_t i) {
  std::vector<uint8_t> p(8 + (i * 7 + ch * 13) % 57);
  uint32_t x = 0x9E3779B9u * (i + 1) ^ (ch * 0x85EBCA6Bu);
  for (auto& b : p) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<uint8_t>(x);
  }
  return p;
}

}  // namespace maglev::mcap::test
