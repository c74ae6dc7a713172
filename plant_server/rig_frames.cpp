#include "plant_server/rig_frames.h"

#include <bit>
#include <cmath>

namespace maglev::plant_server::rig_frames {

namespace {

// Byte-wise table of the reflected polynomial, built at compile time so the loop path does
// no initialisation and the firmware authors can compare against the same 256 words.
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

// Explicit byte order, so the frames are little-endian whatever the host is.
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, float v) { put_u32(p, std::bit_cast<std::uint32_t>(v)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
float get_f32(const std::uint8_t* p) { return std::bit_cast<float>(get_u32(p)); }

void put_header(std::uint8_t* p, FrameType type, int channels, std::uint8_t flags,
                std::uint64_t seq, std::int64_t time_ns) {
  put_u32(p, kMagic);
  p[4] = kVersion;
  p[5] = static_cast<std::uint8_t>(type);
  p[6] = static_cast<std::uint8_t>(channels);
  p[7] = flags;
  put_u64(p + 8, seq);
  put_u64(p + 16, static_cast<std::uint64_t>(time_ns));
}

std::size_t seal(std::span<std::uint8_t> out, std::size_t body_bytes) {
  put_u32(out.data() + body_bytes, crc32c(out.first(body_bytes)));
  return body_bytes + kCrcBytes;
}

// Checks shared by both frame kinds, in the order RIG_PROTOCOL.md documents: length bounds,
// CRC, then the header fields, then the length the channel count implies.
DecodeError check_frame(std::span<const std::uint8_t> frame, FrameType type, int expected_channels,
                        std::size_t (*bytes_for)(int)) {
  if (frame.size() < kHeaderBytes + kCrcBytes || frame.size() > kMaxFrameBytes)
    return DecodeError::kBadLength;
  const std::size_t body = frame.size() - kCrcBytes;
  if (crc32c(frame.first(body)) != get_u32(frame.data() + body)) return DecodeError::kBadCrc;
  if (get_u32(frame.data()) != kMagic) return DecodeError::kBadMagic;
  if (frame[4] != kVersion) return DecodeError::kBadVersion;
  if (frame[5] != static_cast<std::uint8_t>(type)) return DecodeError::kWrongType;
  const int channels = frame[6];
  if (channels < 1 || channels > kMaxChannels ||
      (expected_channels != 0 && channels != expected_channels))
    return DecodeError::kBadChannelCount;
  if (frame.size() != bytes_for(channels)) return DecodeError::kBadLength;
  return DecodeError::kOk;
}

std::size_t command_bytes_fn(int channels) { return command_bytes(channels); }
std::size_t sample_bytes_fn(int channels) { return sample_bytes(channels); }

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const std::uint8_t b : bytes) crc = (crc >> 8) ^ kCrcTable[(crc ^ b) & 0xFFu];
  return crc ^ 0xFFFFFFFFu;
}

std::size_t encode_command(const Command& command, std::span<std::uint8_t> out) {
  const int n = command.channel_count;
  if (n < 1 || n > kMaxChannels || out.size() < command_bytes(n)) return 0;
  std::uint8_t* p = out.data();
  put_header(p, FrameType::kCommand, n, command.flags, command.seq, command.host_time_ns);
  for (int c = 0; c < n; ++c) put_f32(p + kHeaderBytes + 4 * c, command.voltage_v[c]);
  return seal(out, kHeaderBytes + 4 * static_cast<std::size_t>(n));
}

std::size_t encode_sample(const Sample& sample, std::span<std::uint8_t> out) {
  const int n = sample.channel_count;
  if (n < 1 || n > kMaxChannels || out.size() < sample_bytes(n)) return 0;
  std::uint8_t* p = out.data();
  put_header(p, FrameType::kSample, n, sample.status, sample.seq, sample.device_time_ns);
  for (int c = 0; c < n; ++c) {
    put_f32(p + kHeaderBytes + 4 * c, sample.gap_m[c]);
    put_f32(p + kHeaderBytes + 4 * (n + c), sample.current_a[c]);
  }
  return seal(out, kHeaderBytes + 8 * static_cast<std::size_t>(n));
}

DecodeError decode_command(std::span<const std::uint8_t> frame, int expected_channels,
                           Command& out) {
  if (const DecodeError e =
          check_frame(frame, FrameType::kCommand, expected_channels, command_bytes_fn);
      e != DecodeError::kOk)
    return e;
  const std::uint8_t* p = frame.data();
  if ((p[7] & ~command_flags::kKnown) != 0) return DecodeError::kBadFlags;
  Command c;
  c.channel_count = p[6];
  c.flags = p[7];
  c.seq = get_u64(p + 8);
  c.host_time_ns = static_cast<std::int64_t>(get_u64(p + 16));
  for (int i = 0; i < c.channel_count; ++i) {
    c.voltage_v[i] = get_f32(p + kHeaderBytes + 4 * i);
    if (!std::isfinite(c.voltage_v[i])) return DecodeError::kNonFinite;
  }
  out = c;
  return DecodeError::kOk;
}

DecodeError decode_sample(std::span<const std::uint8_t> frame, int expected_channels, Sample& out) {
  if (const DecodeError e =
          check_frame(frame, FrameType::kSample, expected_channels, sample_bytes_fn);
      e != DecodeError::kOk)
    return e;
  const std::uint8_t* p = frame.data();
  if ((p[7] & ~status_bits::kKnown) != 0) return DecodeError::kBadFlags;
  Sample s;
  s.channel_count = p[6];
  s.status = p[7];
  s.seq = get_u64(p + 8);
  s.device_time_ns = static_cast<std::int64_t>(get_u64(p + 16));
  for (int i = 0; i < s.channel_count; ++i) {
    s.gap_m[i] = get_f32(p + kHeaderBytes + 4 * i);
    s.current_a[i] = get_f32(p + kHeaderBytes + 4 * (s.channel_count + i));
    if (!std::isfinite(s.gap_m[i]) || !std::isfinite(s.current_a[i]))
      return DecodeError::kNonFinite;
  }
  out = s;
  return DecodeError::kOk;
}

const char* to_string(DecodeError error) {
  switch (error) {
    case DecodeError::kOk:
      return "ok";
    case DecodeError::kBadLength:
      return "bad length";
    case DecodeError::kBadCrc:
      return "bad CRC";
    case DecodeError::kBadMagic:
      return "bad magic";
    case DecodeError::kBadVersion:
      return "unsupported version";
    case DecodeError::kWrongType:
      return "wrong frame type";
    case DecodeError::kBadChannelCount:
      return "bad channel count";
    case DecodeError::kBadFlags:
      return "undefined flag bits";
    case DecodeError::kNonFinite:
      return "non-finite value";
  }
  return "unknown";
}

}  // namespace maglev::plant_server::rig_frames
