// What the browser plots of a 10 kHz stream: min and max per display bucket, so no peak is lost.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace maglev::dashboard {

/// One display bucket of one frame: the plant-time interval [t0_s, t0_s + width) and, per
/// signal, the minimum, maximum and last value of the ticks that fell in it.
struct Bucket {
  double t0_s = 0.0;
  std::uint64_t first_seq = 0, last_seq = 0;
  std::vector<float> min, max, last;  // one per signal
};

/// Reduces a stream of ticks (plant time, one value per signal) to display buckets of a fixed
/// plant-time width, the width of one pixel of the browser's window (window_s / width_px). A
/// bucket is complete once a tick of a later bucket arrives; take() hands out the complete ones
/// since the last call, which the gateway sends as one frame at display rate. Because every
/// tick's value widens its bucket's [min, max], a one-tick spike shows however far the plot is
/// zoomed out: the decimation the issue asks for ("no peak is lost"). Ticks must come in plant
/// time order (the trace is); a tick older than the open bucket (a restarted plant) restarts the
/// buckets. Not thread-safe: the gateway's trace reader owns it.
class DisplayDecimator {
 public:
  /// `signals`: values per tick; `bucket_s` > 0: the bucket width [s of plant time].
  DisplayDecimator(std::size_t signals, double bucket_s);

  /// One tick: its sequence number, plant time [s] and `signals` values (NaN values are skipped,
  /// so a channel the rig does not have stays empty).
  void add(std::uint64_t seq, double t_s, const float* values);
  /// The buckets completed since the last call, oldest first. With `flush`, also the open one
  /// (a paused stream, or the last frame).
  std::vector<Bucket> take(bool flush = false);

  std::size_t signals() const { return signals_; }
  double bucket_s() const { return bucket_s_; }
  /// Ticks given to add() so far.
  std::uint64_t ticks() const { return ticks_; }

 private:
  void open(std::uint64_t seq, double t_s);
  void close_open();

  std::size_t signals_;
  double bucket_s_;
  bool has_open_ = false;
  std::int64_t open_index_ = 0;  // floor(t / bucket_s) of the open bucket
  Bucket open_;
  std::vector<Bucket> done_;
  std::uint64_t ticks_ = 0;
};

}  // namespace maglev::dashboard
