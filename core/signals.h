#pragma once

#include <array>
#include <cstdint>

namespace maglev::core {

/// Upper bound on coil/gap channels of any rig; matches maglev::msg::MAX_CHANNELS in the IDL so a
/// PlantSignals maps one-to-one onto a PlantSample without allocation.
inline constexpr int kMaxChannels = 8;

/// Fixed-size per-channel values; only the first `channel_count` entries are meaningful.
using ChannelArray = std::array<double, kMaxChannels>;

/// What a controller sees at tick k (t_k = k·Ts): the measurements y_k, the reference r_k and the
/// voltage u_k that the plant applies over [t_k, t_k + Ts). u_k is the command the active
/// controller computed from sample k-1 (one-sample computational delay), or a held/fallback
/// value; standby controllers use it in track() to follow the plant. All values are SI.
struct PlantSignals {
  int channel_count = 0;
  std::uint64_t seq = 0;          ///< tick index k
  double t_s = 0.0;               ///< plant time t_k [s]
  ChannelArray gap_m{};           ///< measured gap per channel [m], positive away from the magnet
  ChannelArray coil_current_a{};  ///< measured coil current per channel [A]
  ChannelArray reference_m{};     ///< gap reference r_k per channel [m]
  ChannelArray applied_voltage_v{};  ///< u_k, applied over [t_k, t_k + Ts) [V]
};

}  // namespace maglev::core
