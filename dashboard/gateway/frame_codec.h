// The binary plot frame the gateway sends the browser over its WebSocket, and its decoder.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dashboard/gateway/display_decimator.h"

namespace maglev::dashboard {

/// A plot frame: the buckets completed since the previous frame, for the signals named in the
/// stream's announcement (sent once, as JSON, on the never-dropped channel). Little-endian:
///
///     offset  size         field
///     0       4            magic "MGLF"
///     4       2            version (1)
///     6       2            signal count S
///     8       4            bucket count B
///     12      8            frame sequence number (per client, from 1)
///     20      8            frames dropped for this client before this one (slow client)
///     28      8            first tick (seq) of the first bucket
///     36      8            last tick (seq) of the last bucket
///     44      8 B          bucket start times [s of plant time], float64
///     44+8B   4 B S x 3    per signal: B minima, B maxima, B last values, float32 (NaN: none)
///
/// float32 keeps 7 significant digits: 0.1 nm at a gap of 1.6 mm, below any display.
struct PlotFrame {
  std::uint64_t frame_seq = 0;
  std::uint64_t dropped_before = 0;
  std::uint64_t first_tick = 0, last_tick = 0;
  std::vector<Bucket> buckets;
};

inline constexpr std::uint16_t kPlotFrameVersion = 1;
inline constexpr std::size_t kPlotFrameHeaderBytes = 44;

/// Encodes `frame` for `signals` signals (every bucket must have that many) into `out`.
void encode_plot_frame(const PlotFrame& frame, std::size_t signals, std::vector<std::uint8_t>& out);

/// What a bad frame is: its text says what is wrong and at which byte.
struct BadFrame : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Decodes what encode_plot_frame() wrote; throws BadFrame for anything else (a truncated or
/// padded frame, another magic or version). The browser's decoder reads the same layout.
PlotFrame decode_plot_frame(std::span<const std::uint8_t> bytes, std::size_t& signals);

}  // namespace maglev::dashboard
