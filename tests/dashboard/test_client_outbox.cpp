// A slow browser loses plot frames, counted, and never a state change or an event.
#include <gtest/gtest.h>

#include "dashboard/gateway/client_outbox.h"

namespace maglev::dashboard {
namespace {

TEST(ClientOutbox, ASlowClientGetsTheNewestFrameAndTheCountOfTheOthers) {
  ClientOutbox box;
  for (std::uint8_t i = 1; i <= 5; ++i) box.put_frame({i});
  EXPECT_EQ(box.frames_dropped(), 4u);
  auto next = box.take();
  ASSERT_TRUE(next.frame);
  EXPECT_EQ(next.frame->front(), 5);
  EXPECT_FALSE(box.take().frame) << "a frame sent twice";
}

TEST(ClientOutbox, ControlMessagesAllGoOutInOrderBeforeAnyFrame) {
  ClientOutbox box;
  box.put_frame({1});
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(box.put_control("event " + std::to_string(i)));
  box.put_frame({2});
  for (int i = 0; i < 100; ++i) {
    auto next = box.take();
    ASSERT_TRUE(next.control) << i;
    EXPECT_EQ(*next.control, "event " + std::to_string(i));
  }
  auto last = box.take();
  ASSERT_TRUE(last.frame);
  EXPECT_EQ(last.frame->front(), 2);
  EXPECT_EQ(box.frames_dropped(), 1u);
}

TEST(ClientOutbox, AClientTooFarBehindOnControlIsToBeClosedNotSilentlyTrimmed) {
  ClientOutbox box(3);
  EXPECT_TRUE(box.put_control("a"));
  EXPECT_TRUE(box.put_control("b"));
  EXPECT_TRUE(box.put_control("c"));
  EXPECT_FALSE(box.put_control("d"));
  EXPECT_TRUE(box.overflowed());
  EXPECT_EQ(*box.take().control, "a") << "what was queued is still delivered in order";
}

}  // namespace
}  // namespace maglev::dashboard
