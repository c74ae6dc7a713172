#include "dashboard/gateway/frame_codec.h"

#include <bit>
#include <cstring>

namespace maglev::dashboard {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the frame is little-endian and written by memcpy: a big-endian host needs swaps");

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto at = out.size();
  out.resize(at + sizeof v);
  std::memcpy(out.data() + at, &v, sizeof v);
}

template <class T>
T get(std::span<const std::uint8_t> bytes, std::size_t& at) {
  if (bytes.size() < at + sizeof(T)) {
    throw BadFrame("plot frame: " + std::to_string(bytes.size()) +
                   " bytes end inside the field at " + std::to_string(at));
  }
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

}  // namespace

void encode_plot_frame(const PlotFrame& frame, std::size_t signals,
                       std::vector<std::uint8_t>& out) {
  out.clear();
  const std::size_t b = frame.buckets.size();
  out.reserve(kPlotFrameHeaderBytes + 8 * b + 12 * b * signals);
  for (char c : {'M', 'G', 'L', 'F'}) out.push_back(static_cast<std::uint8_t>(c));
  put<std::uint16_t>(out, kPlotFrameVersion);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(signals));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(b));
  put<std::uint64_t>(out, frame.frame_seq);
  put<std::uint64_t>(out, frame.dropped_before);
  put<std::uint64_t>(out, b == 0 ? 0 : frame.buckets.front().first_seq);
  put<std::uint64_t>(out, b == 0 ? 0 : frame.buckets.back().last_seq);
  for (const auto& bucket : frame.buckets) put<double>(out, bucket.t0_s);
  for (std::size_t s = 0; s < signals; ++s) {
    for (const auto& bucket : frame.buckets) put<float>(out, bucket.min.at(s));
    for (const auto& bucket : frame.buckets) put<float>(out, bucket.max.at(s));
    for (const auto& bucket : frame.buckets) put<float>(out, bucket.last.at(s));
  }
}

PlotFrame decode_plot_frame(std::span<const std::uint8_t> bytes, std::size_t& signals) {
  if (bytes.size() < kPlotFrameHeaderBytes || std::memcmp(bytes.data(), "MGLF", 4) != 0) {
    throw BadFrame("plot frame: no MGLF header in " + std::to_string(bytes.size()) + " bytes");
  }
  std::size_t at = 4;
  const auto version = get<std::uint16_t>(bytes, at);
  if (version != kPlotFrameVersion) {
    throw BadFrame("plot frame: version " + std::to_string(version) + ", this decoder reads " +
                   std::to_string(kPlotFrameVersion));
  }
  signals = get<std::uint16_t>(bytes, at);
  const std::size_t b = get<std::uint32_t>(bytes, at);
  const std::size_t want = kPlotFrameHeaderBytes + 8 * b + 12 * b * signals;
  if (bytes.size() != want) {
    throw BadFrame("plot frame: " + std::to_string(bytes.size()) + " bytes, its header says " +
                   std::to_string(want));
  }
  PlotFrame frame;
  frame.frame_seq = get<std::uint64_t>(bytes, at);
  frame.dropped_before = get<std::uint64_t>(bytes, at);
  frame.first_tick = get<std::uint64_t>(bytes, at);
  frame.last_tick = get<std::uint64_t>(bytes, at);
  frame.buckets.resize(b);
  for (auto& bucket : frame.buckets) {
    bucket.t0_s = get<double>(bytes, at);
    bucket.min.resize(signals);
    bucket.max.resize(signals);
    bucket.last.resize(signals);
  }
  for (std::size_t s = 0; s < signals; ++s) {
    for (auto& bucket : frame.buckets) bucket.min[s] = get<float>(bytes, at);
    for (auto& bucket : frame.buckets) bucket.max[s] = get<float>(bytes, at);
    for (auto& bucket : frame.buckets) bucket.last[s] = get<float>(bytes, at);
  }
  if (b > 0) {
    frame.buckets.front().first_seq = frame.first_tick;
    frame.buckets.back().last_seq = frame.last_tick;
  }
  return frame;
}

}  // namespace maglev::dashboard
