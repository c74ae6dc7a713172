// The plot frame's bytes: what the gateway writes, the decoder reads back exactly, and anything
// else is refused with what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "dashboard/gateway/frame_codec.h"

namespace maglev::dashboard {
namespace {

PlotFrame sample_frame() {
  DisplayDecimator d(3, 0.001);
  for (std::uint64_t k = 100; k < 160; ++k) {
    const float v[] = {1.6e-3f + 1e-7f * static_cast<float>(k), static_cast<float>(k),
                       std::nanf("")};
    d.add(k, static_cast<double>(k) * 1e-4, v);
  }
  PlotFrame f;
  f.frame_seq = 7;
  f.dropped_before = 2;
  f.buckets = d.take(true);
  return f;
}

TEST(PlotFrame, RoundTripsEveryFieldAndTheLayoutIsTheDocumentedOne) {
  const PlotFrame f = sample_frame();
  std::vector<std::uint8_t> bytes;
  encode_plot_frame(f, 3, bytes);
  const std::size_t b = f.buckets.size();
  ASSERT_EQ(b, 6u);  // ticks 100..159 in 1 ms buckets: [10, 11), ..., [15, 16) ms
  EXPECT_EQ(bytes.size(), kPlotFrameHeaderBytes + 8 * b + 12 * b * 3);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "MGLF");
  std::size_t signals = 0;
  const PlotFrame g = decode_plot_frame(bytes, signals);
  EXPECT_EQ(signals, 3u);
  EXPECT_EQ(g.frame_seq, 7u);
  EXPECT_EQ(g.dropped_before, 2u);
  EXPECT_EQ(g.first_tick, 100u);
  EXPECT_EQ(g.last_tick, 159u);
  ASSERT_EQ(g.buckets.size(), b);
  for (std::size_t i = 0; i < b; ++i) {
    EXPECT_DOUBLE_EQ(g.buckets[i].t0_s, f.buckets[i].t0_s);
    for (std::size_t s = 0; s < 2; ++s) {
      EXPECT_EQ(g.buckets[i].min[s], f.buckets[i].min[s]);
      EXPECT_EQ(g.buckets[i].max[s], f.buckets[i].max[s]);
      EXPECT_EQ(g.buckets[i].last[s], f.buckets[i].last[s]);
    }
    EXPECT_TRUE(std::isnan(g.buckets[i].max[2]));
  }
}

TEST(PlotFrame, AFrameWithoutBucketsIsValid) {
  PlotFrame f;
  f.frame_seq = 1;
  std::vector<std::uint8_t> bytes;
  encode_plot_frame(f, 4, bytes);
  std::size_t signals = 0;
  EXPECT_EQ(decode_plot_frame(bytes, signals).buckets.size(), 0u);
  EXPECT_EQ(signals, 4u);
}

TEST(PlotFrame, TruncatedPaddedOrForeignBytesAreRefusedSayingWhy) {
  std::vector<std::uint8_t> bytes;
  encode_plot_frame(sample_frame(), 3, bytes);
  std::size_t signals = 0;
  auto cut = bytes;
  cut.pop_back();
  EXPECT_THROW(decode_plot_frame(cut, signals), BadFrame);
  auto padded = bytes;
  padded.push_back(0);
  EXPECT_THROW(decode_plot_frame(padded, signals), BadFrame);
  auto foreign = bytes;
  foreign[0] = 'X';
  EXPECT_THROW(decode_plot_frame(foreign, signals), BadFrame);
  auto future = bytes;
  future[4] = 2;
  try {
    decode_plot_frame(future, signals);
    FAIL() << "a version-2 frame was read";
  } catch (const BadFrame& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(decode_plot_frame(std::span<const std::uint8_t>(), signals), BadFrame);
}

// The browser's decoder (dashboard/web/test/protocol.test.ts) reads this same file: the bytes
// written here are the bytes it is tested on, so the two ends cannot drift apart.
TEST(PlotFrame, TheEncoderWritesTheFrameTheBrowsersDecoderIsTestedOn) {
  const std::string path =
      std::string(MAGLEV_SOURCE_DIR) + "/dashboard/web/test/fixtures/frame_v1.bin";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  const std::vector<std::uint8_t> fixture{std::istreambuf_iterator<char>(in), {}};
  PlotFrame f;
  f.frame_seq = 5;
  f.dropped_before = 2;
  const float nan = std::nanf("");
  const float mins[2][3] = {{1, 2, 3}, {-1, nan, 0}},
              maxs[2][3] = {{1.5f, 2.5f, 3.5f}, {1, nan, 0}},
              lasts[2][3] = {{1.25f, 2.25f, 3.25f}, {0.5f, nan, 0}};
  for (int b = 0; b < 3; ++b) {
    Bucket bucket;
    bucket.t0_s = 0.01 * (b + 1);
    for (int s = 0; s < 2; ++s) {
      bucket.min.push_back(mins[s][b]);
      bucket.max.push_back(maxs[s][b]);
      bucket.last.push_back(lasts[s][b]);
    }
    f.buckets.push_back(bucket);
  }
  f.buckets.front().first_seq = 100;
  f.buckets.back().last_seq = 399;
  std::vector<std::uint8_t> bytes;
  encode_plot_frame(f, 2, bytes);
  EXPECT_EQ(bytes, fixture);
}

}  // namespace
}  // namespace maglev::dashboard
