// The rig I/O frames of RIG_PROTOCOL.md: CRC-32C against published check values, the byte
// layout against hand-written bytes, round trips, and rejection of every kind of bad frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "plant_server/rig_frames.h"

namespace maglev::plant_server::rig_frames {
namespace {

std::vector<std::uint8_t> bytes_of(const char* text) {
  return std::vector<std::uint8_t>(text, text + std::strlen(text));
}

TEST(Crc32c, MatchesPublishedCheckValues) {
  // The catalogue check value of CRC-32/ISCSI (Castagnoli).
  EXPECT_EQ(crc32c(bytes_of("123456789")), 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0x00000000u);
  // RFC 3720 (iSCSI) appendix B.4: 32 bytes of zeros, of ones, and incrementing.
  std::vector<std::uint8_t> zeros(32, 0x00), ones(32, 0xFF), up(32), down(32);
  for (int i = 0; i < 32; ++i) {
    up[i] = static_cast<std::uint8_t>(i);
    down[i] = static_cast<std::uint8_t>(31 - i);
  }
  EXPECT_EQ(crc32c(zeros), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones), 0x62A8AB43u);
  EXPECT_EQ(crc32c(up), 0x46DD794Eu);
  EXPECT_EQ(crc32c(down), 0x113FDB5Cu);
}

TEST(RigFrames, CommandLayoutIsLittleEndianAndFixed) {
  Command c;
  c.seq = 0x0102030405060708ull;
  c.host_time_ns = 0x1112131415161718ll;
  c.flags = command_flags::kEnergise;
  c.channel_count = 2;
  c.voltage_v[0] = 1.0f;   // 0x3F800000
  c.voltage_v[1] = -2.5f;  // 0xC0200000
  std::array<std::uint8_t, kMaxFrameBytes> out{};
  ASSERT_EQ(encode_command(c, out), command_bytes(2));
  EXPECT_EQ(command_bytes(2), 36u);
  const std::vector<std::uint8_t> expected = {
      'M',  'L',  'R',  'G',  1,    1,    2,    0x01,  // magic, version, COMMAND, 2 ch, ENERGISE
      0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  // seq
      0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11,  // host time
      0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x20, 0xC0,  // voltages
  };
  ASSERT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + 32), expected);
  const std::uint32_t crc = crc32c(expected);
  EXPECT_EQ(out[32], crc & 0xFF);
  EXPECT_EQ(out[33], (crc >> 8) & 0xFF);
  EXPECT_EQ(out[34], (crc >> 16) & 0xFF);
  EXPECT_EQ(out[35], crc >> 24);
}

TEST(RigFrames, SampleLayoutPutsAllGapsBeforeAllCurrents) {
  Sample s;
  s.seq = 7;
  s.device_time_ns = 700'000;
  s.status = status_bits::kEnergised | status_bits::kWatchdogTripped;
  s.channel_count = 2;
  s.gap_m = {1.0f, 2.0f};
  s.current_a = {3.0f, 4.0f};
  std::array<std::uint8_t, kMaxFrameBytes> out{};
  ASSERT_EQ(encode_sample(s, out), sample_bytes(2));
  EXPECT_EQ(sample_bytes(2), 44u);
  EXPECT_EQ(out[5], 2);     // SAMPLE
  EXPECT_EQ(out[7], 0x03);  // status
  auto f32_at = [&](std::size_t offset) {
    float v;
    std::uint32_t u = out[offset] | out[offset + 1] << 8 | out[offset + 2] << 16 |
                      static_cast<std::uint32_t>(out[offset + 3]) << 24;
    std::memcpy(&v, &u, 4);
    return v;
  };
  EXPECT_EQ(f32_at(24), 1.0f);
  EXPECT_EQ(f32_at(28), 2.0f);
  EXPECT_EQ(f32_at(32), 3.0f);
  EXPECT_EQ(f32_at(36), 4.0f);
}

TEST(RigFrames, RoundTripsEveryChannelCount) {
  for (int n = 1; n <= kMaxChannels; ++n) {
    Command c;
    c.seq = 1234567890123ull + static_cast<std::uint64_t>(n);
    c.host_time_ns = -5;  // a signed field survives
    c.flags = command_flags::kEnergise | command_flags::kSync;
    c.channel_count = n;
    Sample s;
    s.seq = c.seq + 1;
    s.device_time_ns = 123456789;
    s.status = status_bits::kKnown;
    s.channel_count = n;
    for (int i = 0; i < n; ++i) {
      c.voltage_v[i] = -30.0f + 7.25f * static_cast<float>(i);
      s.gap_m[i] = 1.6e-3f + 1e-5f * static_cast<float>(i);
      s.current_a[i] = 0.75f - 0.1f * static_cast<float>(i);
    }
    std::array<std::uint8_t, kMaxFrameBytes> buf{};
    const std::size_t cb = encode_command(c, buf);
    ASSERT_EQ(cb, command_bytes(n));
    Command c2;
    ASSERT_EQ(decode_command(std::span(buf.data(), cb), n, c2), DecodeError::kOk);
    EXPECT_EQ(c2.seq, c.seq);
    EXPECT_EQ(c2.host_time_ns, c.host_time_ns);
    EXPECT_EQ(c2.flags, c.flags);
    EXPECT_EQ(c2.channel_count, n);
    EXPECT_EQ(c2.voltage_v, c.voltage_v);
    const std::size_t sb = encode_sample(s, buf);
    ASSERT_EQ(sb, sample_bytes(n));
    Sample s2;
    ASSERT_EQ(decode_sample(std::span(buf.data(), sb), 0, s2), DecodeError::kOk);
    EXPECT_EQ(s2.seq, s.seq);
    EXPECT_EQ(s2.device_time_ns, s.device_time_ns);
    EXPECT_EQ(s2.status, s.status);
    EXPECT_EQ(s2.gap_m, s.gap_m);
    EXPECT_EQ(s2.current_a, s.current_a);
  }
}

TEST(RigFrames, EncoderRefusesBadChannelCountsAndShortBuffers) {
  Command c;
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  c.channel_count = 0;
  EXPECT_EQ(encode_command(c, buf), 0u);
  c.channel_count = kMaxChannels + 1;
  EXPECT_EQ(encode_command(c, buf), 0u);
  c.channel_count = 1;
  std::array<std::uint8_t, 31> small{};
  EXPECT_EQ(encode_command(c, small), 0u);
}

// A frame with one byte changed and its CRC recomputed: what a buggy (not noisy) sender makes.
std::vector<std::uint8_t> resealed(std::vector<std::uint8_t> frame, std::size_t at,
                                   std::uint8_t value) {
  frame[at] = value;
  const std::size_t body = frame.size() - 4;
  const std::uint32_t crc = crc32c(std::span(frame.data(), body));
  for (int i = 0; i < 4; ++i) frame[body + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  return frame;
}

class Malformed : public ::testing::Test {
 protected:
  void SetUp() override {
    Sample s;
    s.seq = 42;
    s.channel_count = 1;
    s.gap_m[0] = 1.6e-3f;
    s.current_a[0] = 0.8f;
    std::array<std::uint8_t, kMaxFrameBytes> buf{};
    good_.assign(buf.begin(), buf.begin() + encode_sample(s, buf));
    sentinel_.seq = 999;
    sentinel_.gap_m[0] = 7.0f;
  }
  DecodeError decode(const std::vector<std::uint8_t>& frame, int channels = 1) {
    out_ = sentinel_;
    const DecodeError e = decode_sample(frame, channels, out_);
    if (e != DecodeError::kOk) {
      // A rejected frame leaves the caller's sample exactly as it was.
      EXPECT_EQ(out_.seq, sentinel_.seq);
      EXPECT_EQ(out_.gap_m, sentinel_.gap_m);
    }
    return e;
  }
  std::vector<std::uint8_t> good_;
  Sample sentinel_, out_;
};

TEST_F(Malformed, GoodFrameDecodes) {
  ASSERT_EQ(decode(good_), DecodeError::kOk);
  EXPECT_EQ(out_.seq, 42u);
}

TEST_F(Malformed, EverySingleBitFlipIsACrcError) {
  for (std::size_t bit = 0; bit < good_.size() * 8; ++bit) {
    auto f = good_;
    f[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ASSERT_EQ(decode(f), DecodeError::kBadCrc) << "bit " << bit;
  }
}

TEST_F(Malformed, LengthsThatNoFrameHasAreRejected) {
  EXPECT_EQ(decode({}), DecodeError::kBadLength);
  EXPECT_EQ(decode(std::vector<std::uint8_t>(good_.begin(), good_.begin() + 27)),
            DecodeError::kBadLength);
  EXPECT_EQ(decode(std::vector<std::uint8_t>(kMaxFrameBytes + 1, 0)), DecodeError::kBadLength);
  // A sealed frame one float shorter than its channel count implies.
  std::vector<std::uint8_t> shorter(good_.begin(), good_.end() - 8);
  shorter.resize(shorter.size() + 4);
  EXPECT_EQ(decode(resealed(shorter, 0, 'M')), DecodeError::kBadLength);
}

TEST_F(Malformed, HeaderFieldsAreChecked) {
  EXPECT_EQ(decode(resealed(good_, 0, 'X')), DecodeError::kBadMagic);
  EXPECT_EQ(decode(resealed(good_, 4, 2)), DecodeError::kBadVersion);
  EXPECT_EQ(decode(resealed(good_, 5, 1)), DecodeError::kWrongType);  // a COMMAND
  EXPECT_EQ(decode(resealed(good_, 5, 9)), DecodeError::kWrongType);
  EXPECT_EQ(decode(resealed(good_, 6, 0)), DecodeError::kBadChannelCount);
  EXPECT_EQ(decode(resealed(good_, 6, 9)), DecodeError::kBadChannelCount);
  EXPECT_EQ(decode(good_, 2), DecodeError::kBadChannelCount);  // link set up for 2
  EXPECT_EQ(decode(resealed(good_, 7, 0x80)), DecodeError::kBadFlags);
}

TEST_F(Malformed, NonFiniteMeasurementsAreRejected) {
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::uint32_t u;
    std::memcpy(&u, &bad, 4);
    auto f = good_;
    for (int i = 0; i < 4; ++i) f[28 + i] = static_cast<std::uint8_t>(u >> (8 * i));  // current
    EXPECT_EQ(decode(resealed(f, 0, 'M')), DecodeError::kNonFinite);
  }
}

TEST(RigFrames, CommandsWithUndefinedFlagsOrNanVoltagesAreRejected) {
  Command c;
  c.channel_count = 1;
  c.voltage_v[0] = std::numeric_limits<float>::quiet_NaN();
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const std::size_t n = encode_command(c, buf);
  Command out;
  EXPECT_EQ(decode_command(std::span(buf.data(), n), 1, out), DecodeError::kNonFinite);
  c.voltage_v[0] = 1.0f;
  c.flags = 0x08;
  encode_command(c, buf);
  EXPECT_EQ(decode_command(std::span(buf.data(), n), 1, out), DecodeError::kBadFlags);
  c.flags = 0;
  encode_command(c, buf);
  Sample wrong_kind;
  EXPECT_EQ(decode_sample(std::span(buf.data(), n), 1, wrong_kind), DecodeError::kWrongType);
}

}  // namespace
}  // namespace maglev::plant_server::rig_frames
