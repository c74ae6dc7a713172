// The rig I/O wire format of plant_server/RIG_PROTOCOL.md: fixed-layout little-endian UDP
// frames between the plant host and an embedded I/O board, protected by CRC-32C. Pure
// functions on byte buffers, shared by the host backend (udp_rig) and the rig emulator, so
// both sides are the same code and the tests pin the layout once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/signals.h"

namespace maglev::plant_server::rig_frames {

/// "MLRG" in wire byte order (0x4D 0x4C 0x52 0x47): the first four bytes of every frame.
inline constexpr std::uint32_t kMagic = 0x47524C4Du;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 24;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr int kMaxChannels = core::kMaxChannels;

/// Byte 5 of a frame.
enum class FrameType : std::uint8_t { kCommand = 1, kSample = 2 };

/// COMMAND flag bits (byte 7, host → device).
namespace command_flags {
/// The power stage drives the coils with the frame's voltages; clear: coils de-energised.
inline constexpr std::uint8_t kEnergise = 0x01;
/// De-energise at once and latch until a command with neither kEnergise nor kEstop.
inline constexpr std::uint8_t kEstop = 0x02;
/// Do not apply or advance; answer the present measurement tagged with this seq, and expect
/// the next COMMAND to carry this seq (start-up and resynchronisation).
inline constexpr std::uint8_t kSync = 0x04;
inline constexpr std::uint8_t kKnown = kEnergise | kEstop | kSync;
}  // namespace command_flags

/// SAMPLE status bits (byte 7, device → host).
namespace status_bits {
inline constexpr std::uint8_t kEnergised = 0x01;        // the coils were driven over the tick
inline constexpr std::uint8_t kWatchdogTripped = 0x02;  // latched: no valid command in time
inline constexpr std::uint8_t kEstopLatched = 0x04;     // latched by a kEstop command
inline constexpr std::uint8_t kCommandGap = 0x08;  // ≥ 1 command before this one never arrived
inline constexpr std::uint8_t kKnown = kEnergised | kWatchdogTripped | kEstopLatched | kCommandGap;
}  // namespace status_bits

inline constexpr std::size_t command_bytes(int channels) {
  return kHeaderBytes + 4 * static_cast<std::size_t>(channels) + kCrcBytes;
}
inline constexpr std::size_t sample_bytes(int channels) {
  return kHeaderBytes + 8 * static_cast<std::size_t>(channels) + kCrcBytes;
}
/// Largest frame of either kind: receive buffers of this size never truncate a valid frame.
inline constexpr std::size_t kMaxFrameBytes = sample_bytes(kMaxChannels);

/// Host → device: the drive for [t_k, t_k + Ts), answered by the SAMPLE of tick k + 1.
struct Command {
  std::uint64_t seq = 0;          // k
  std::int64_t host_time_ns = 0;  // host CLOCK_MONOTONIC when sent (diagnostics only)
  std::uint8_t flags = 0;         // command_flags
  int channel_count = 0;          // 1 … kMaxChannels
  std::array<float, kMaxChannels> voltage_v{};
};

/// Device → host: the measurement at one tick.
struct Sample {
  std::uint64_t seq = 0;            // the tick it was taken at
  std::int64_t device_time_ns = 0;  // device clock when sampled (an emulator: plant time)
  std::uint8_t status = 0;          // status_bits
  int channel_count = 0;            // 1 … kMaxChannels
  std::array<float, kMaxChannels> gap_m{};
  std::array<float, kMaxChannels> current_a{};
};

/// Why a datagram was rejected; kOk when it decoded.
enum class DecodeError {
  kOk,
  kBadLength,  // shorter than a header plus CRC, longer than any frame, or not the
               // length its channel count implies
  kBadCrc,     // CRC-32C over the frame does not match its last four bytes
  kBadMagic,
  kBadVersion,
  kWrongType,        // a valid frame, but not the kind this side receives
  kBadChannelCount,  // 0, above kMaxChannels, or not the count this link was set up for
  kBadFlags,         // a flag/status bit this version does not define
  kNonFinite,        // a payload value is NaN or infinite
};

/// CRC-32C (Castagnoli): polynomial 0x1EDC6F41 (reflected 0x82F63B78), init 0xFFFFFFFF,
/// input and output reflected, final XOR 0xFFFFFFFF; crc32c("123456789") = 0xE3069283.
std::uint32_t crc32c(std::span<const std::uint8_t> bytes);

/// Writes `command` into `out` (at least command_bytes(channel_count) long) and returns the
/// frame length, or 0 if the channel count is out of range or `out` too short.
std::size_t encode_command(const Command& command, std::span<std::uint8_t> out);
std::size_t encode_sample(const Sample& sample, std::span<std::uint8_t> out);

/// Decodes one datagram. `expected_channels` is the link's channel count (0: accept any
/// valid count). On anything but kOk, `out` is left untouched, so a bad frame cannot leak
/// into the caller's state.
DecodeError decode_command(std::span<const std::uint8_t> frame, int expected_channels,
                           Command& out);
DecodeError decode_sample(std::span<const std::uint8_t> frame, int expected_channels, Sample& out);

const char* to_string(DecodeError error);

}  // namespace maglev::plant_server::rig_frames
