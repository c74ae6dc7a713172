#include "dashboard/gateway/display_decimator.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace maglev::dashboard {

DisplayDecimator::DisplayDecimator(std::size_t signals, double bucket_s)
    : signals_(signals), bucket_s_(bucket_s) {
  if (!(bucket_s > 0.0) || !std::isfinite(bucket_s)) {
    throw std::invalid_argument("display bucket width must be a positive number of seconds");
  }
}

void DisplayDecimator::open(std::uint64_t seq, double t_s) {
  open_index_ = static_cast<std::int64_t>(std::floor(t_s / bucket_s_));
  open_.t0_s = static_cast<double>(open_index_) * bucket_s_;
  open_.first_seq = open_.last_seq = seq;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  open_.min.assign(signals_, nan);
  open_.max.assign(signals_, nan);
  open_.last.assign(signals_, nan);
  has_open_ = true;
}

void DisplayDecimator::close_open() {
  if (!has_open_) return;
  done_.push_back(std::move(open_));
  open_ = Bucket{};
  has_open_ = false;
}

void DisplayDecimator::add(std::uint64_t seq, double t_s, const float* values) {
  ++ticks_;
  const auto index = static_cast<std::int64_t>(std::floor(t_s / bucket_s_));
  if (!has_open_) {
    open(seq, t_s);
  } else if (index != open_index_) {
    close_open();
    open(seq, t_s);
  }
  open_.last_seq = seq;
  for (std::size_t s = 0; s < signals_; ++s) {
    const float v = values[s];
    if (std::isnan(v)) continue;
    // NaN compares false: the first value of a bucket sets both ends.
    if (!(open_.min[s] <= v)) open_.min[s] = v;
    if (!(open_.max[s] >= v)) open_.max[s] = v;
    open_.last[s] = v;
  }
}

std::vector<Bucket> DisplayDecimator::take(bool flush) {
  if (flush) close_open();
  std::vector<Bucket> out;
  out.swap(done_);
  return out;
}

}  // namespace maglev::dashboard
