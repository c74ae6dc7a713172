// The checksums and the compressor the writer relies on, against published values and against
// the plain byte-at-a-time definitions they were sped up from.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <span>
#include <string_view>
#include <vector>

#include "transport/mcap/records.h"

namespace maglev::mcap::detail {
namespace {

std::span<const uint8_t> bytes_of(std::string_view text) {
  return {reinterpret_cast<const uint8_t*>(text.data()), text.size()};
}

// The textbook definition: bit by bit over the reflected polynomial.
uint32_t crc32_bitwise(std::span<const uint8_t> bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (uint8_t b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
  }
  return ~c;
}

TEST(Crc32, MatchesThePublishedCheckValues) {
  // The CRC-32/ISO-HDLC check value (the "123456789" catalogue entry, as zlib's crc32 gives).
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(bytes_of("")), 0u);
  EXPECT_EQ(crc32(bytes_of("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

TEST(Crc32, EightAtATimeAgreesWithTheBitwiseDefinitionInAnySplit) {
  std::mt19937 rng(7);
  for (std::size_t n : {1u, 7u, 8u, 9u, 15u, 16u, 63u, 64u, 65u, 1000u, 4099u}) {
    std::vector<uint8_t> data(n);
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    const uint32_t want = crc32_bitwise(data);
    EXPECT_EQ(crc32(data), want) << n << " bytes";
    // Incremental updates split at odd places, as the data-section checksum is fed.
    Crc32 c;
    std::size_t at = 0;
    while (at < n) {
      const std::size_t step = std::min<std::size_t>(1 + rng() % 13, n - at);
      c.update(std::span<const uint8_t>(data).subspan(at, step));
      at += step;
    }
    EXPECT_EQ(c.value(), want) << n << " bytes in pieces";
  }
}

TEST(ZstdCompressor, OneContextRoundTripsChunkAfterChunk) {
  ZstdCompressor compressor;
  std::vector<uint8_t> out;
  std::mt19937 rng(3);
  for (std::size_t n : {100000u, 10u, 0u, 300000u}) {
    std::vector<uint8_t> chunk(n);
    for (std::size_t i = 0; i < n; ++i) chunk[i] = static_cast<uint8_t>(i % 251 == 0 ? rng() : i);
    compressor.compress(chunk, 3, out);
    EXPECT_EQ(zstd_decompress(out, n, "test"), chunk) << n << " bytes";
  }
}

}  // namespace
}  // namespace maglev::mcap::detail
