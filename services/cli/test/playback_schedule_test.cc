#include "playback_schedule.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace tendril::cli {
namespace {

TEST(PlaybackScheduleTest, ParsesRemapsInEitherNaming) {
  EXPECT_EQ(ParseRemap("/tendril/arm/state:=/replayed/state"),
            TopicRemap("/tendril/arm/state", "/replayed/state"));
  EXPECT_EQ(ParseRemap("rt/tendril/arm/state:=rt/x/y"),
            TopicRemap("/tendril/arm/state", "/x/y"));
  EXPECT_THROW(ParseRemap("/tendril/arm/state"), std::invalid_argument);
  EXPECT_THROW(ParseRemap(":=/x"), std::invalid_argument);
  EXPECT_THROW(ParseRemap("/a:="), std::invalid_argument);
  EXPECT_THROW(ParseRemap("a:=/b"), std::invalid_argument);
  try {
    ParseRemap("nonsense");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nonsense"), std::string::npos);
  }
}

TEST(PlaybackScheduleTest, RemapsOnlyTheNamedTopicFirstMatchWins) {
  const std::vector<TopicRemap> remaps = {
      {"/a", "/b"}, {"/a", "/c"}, {"/d", "/e"}};
  EXPECT_EQ(RemappedTopic(remaps, "/a"), "/b");
  EXPECT_EQ(RemappedTopic(remaps, "/d"), "/e");
  EXPECT_EQ(RemappedTopic(remaps, "/b"), "/b");  // Not chained.
  EXPECT_EQ(RemappedTopic({}, "/a"), "/a");
}

TEST(PlaybackScheduleTest, OffsetSkipsEarlierMessagesAndShiftsTheRest) {
  const std::uint64_t t0 = 5'000'000'000;
  // No offset, rate 1: due at the recorded time since the first message.
  EXPECT_EQ(DueSeconds(t0, t0, 0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(*DueSeconds(t0, t0 + 1'500'000'000, 0.0, 1.0), 1.5);
  // Rate 2: twice as fast.
  EXPECT_DOUBLE_EQ(*DueSeconds(t0, t0 + 1'500'000'000, 0.0, 2.0), 0.75);
  // Offset 1 s: messages before it are skipped, the rest due 1 s earlier.
  EXPECT_FALSE(DueSeconds(t0, t0 + 999'999'999, 1.0, 1.0).has_value());
  EXPECT_DOUBLE_EQ(*DueSeconds(t0, t0 + 1'000'000'000, 1.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(*DueSeconds(t0, t0 + 3'000'000'000, 1.0, 4.0), 0.5);
  // An offset past the end skips everything.
  EXPECT_FALSE(DueSeconds(t0, t0 + 3'000'000'000, 10.0, 1.0).has_value());
}

}  // namespace
}  // namespace tendril::cli
