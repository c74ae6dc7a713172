// The UDP rig frame decoders on arbitrary datagrams. The first byte is the fuzzer's knob: its
// low bits pick the link's channel count (0 = any), its top bit asks for the CRC to be made
// right, since mutations almost never keep a CRC-32C valid and everything past that check would
// otherwise be reached only by the seeds. The rest is the datagram. Beyond "no crash", the
// promises of rig_frames.h that the loop relies on: a rejected frame leaves `out` untouched, and
// an accepted one is exactly what encode produces for what was decoded.
#include <cstring>
#include <span>
#include <vector>

#include "plant_server/rig_frames.h"
#include "tests/fuzz/fuzz_target.h"

namespace rf = maglev::plant_server::rig_frames;
using maglev::fuzz::check;

namespace {

// Bit-wise comparison of the floats: the payload may hold any bit pattern the decoder let
// through, and a poisoned value must not compare equal by accident as NaN never would.
bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same(const rf::Command& a, const rf::Command& b, int channels) {
  bool equal = a.seq == b.seq && a.host_time_ns == b.host_time_ns && a.flags == b.flags &&
               a.channel_count == b.channel_count;
  for (int c = 0; c < channels; ++c) equal = equal && same_bits(a.voltage_v[c], b.voltage_v[c]);
  return equal;
}

bool same(const rf::Sample& a, const rf::Sample& b, int channels) {
  bool equal = a.seq == b.seq && a.device_time_ns == b.device_time_ns && a.status == b.status &&
               a.channel_count == b.channel_count;
  for (int c = 0; c < channels; ++c) {
    equal = equal && same_bits(a.gap_m[c], b.gap_m[c]) && same_bits(a.current_a[c], b.current_a[c]);
  }
  return equal;
}

// Values no valid frame decodes to, so any write by a rejecting decoder shows.
rf::Command poisoned_command() {
  rf::Command c;
  c.seq = 0xA5A5A5A5A5A5A5A5u;
  c.host_time_ns = -1;
  c.flags = 0xA5;
  c.channel_count = -7;
  c.voltage_v.fill(-0.0f);
  return c;
}

rf::Sample poisoned_sample() {
  rf::Sample s;
  s.seq = 0xA5A5A5A5A5A5A5A5u;
  s.device_time_ns = -1;
  s.status = 0xA5;
  s.channel_count = -7;
  s.gap_m.fill(-0.0f);
  s.current_a.fill(-0.0f);
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int expected = (data[0] & 0x7F) % (rf::kMaxChannels + 1);
  std::vector<std::uint8_t> datagram(data + 1, data + size);
  if ((data[0] & 0x80) != 0 && datagram.size() >= rf::kCrcBytes) {
    const std::size_t body = datagram.size() - rf::kCrcBytes;
    const std::uint32_t crc = rf::crc32c(std::span(datagram.data(), body));
    for (std::size_t i = 0; i < rf::kCrcBytes; ++i) {
      datagram[body + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
  }
  const std::span<const std::uint8_t> frame(datagram);
  std::uint8_t buffer[rf::kMaxFrameBytes];

  const rf::Command command_before = poisoned_command();
  rf::Command command = command_before;
  if (rf::decode_command(frame, expected, command) != rf::DecodeError::kOk) {
    check(same(command, command_before, rf::kMaxChannels), "rejected command changed its output");
  } else {
    check(command.channel_count >= 1 && command.channel_count <= rf::kMaxChannels, "channels");
    check(expected == 0 || command.channel_count == expected, "command channel count");
    const std::size_t n = rf::encode_command(command, buffer);
    check(n == frame.size() && std::memcmp(buffer, frame.data(), n) == 0,
          "re-encoded command differs from the frame");
    rf::Command again = poisoned_command();
    check(rf::decode_command(std::span(buffer, n), expected, again) == rf::DecodeError::kOk &&
              same(again, command, command.channel_count),
          "command round trip");
  }

  const rf::Sample sample_before = poisoned_sample();
  rf::Sample sample = sample_before;
  if (rf::decode_sample(frame, expected, sample) != rf::DecodeError::kOk) {
    check(same(sample, sample_before, rf::kMaxChannels), "rejected sample changed its output");
  } else {
    check(sample.channel_count >= 1 && sample.channel_count <= rf::kMaxChannels, "channels");
    check(expected == 0 || sample.channel_count == expected, "sample channel count");
    const std::size_t n = rf::encode_sample(sample, buffer);
    check(n == frame.size() && std::memcmp(buffer, frame.data(), n) == 0,
          "re-encoded sample differs from the frame");
    rf::Sample again = poisoned_sample();
    check(rf::decode_sample(std::span(buffer, n), expected, again) == rf::DecodeError::kOk &&
              same(again, sample, sample.channel_count),
          "sample round trip");
  }
  return 0;
}
