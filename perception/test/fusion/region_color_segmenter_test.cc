#include "tendril/perception/fusion/region_color_segmenter.h"

#include <gtest/gtest.h>

namespace tendril::perception::fusion {
namespace {

// A 40x30 camera at the origin looking along +z at a wall at depth 1; the
// left columns u < 25 are pure red, the others pure blue.
struct Scene {
  PinholeCamera cam;
  std::vector<float> depth;
  std::vector<std::uint8_t> rgb, usable;
  SegmenterInput input() const { return {&cam, &depth, &rgb, &usable}; }
};

Scene Wall() {
  Scene s;
  s.cam.width = 40;
  s.cam.height = 30;
  s.cam.fx = s.cam.fy = 40;
  s.cam.cx = 20;
  s.cam.cy = 15;
  const size_t n = 40 * 30;
  s.depth.assign(n, 1.0f);
  s.usable.assign(n, 1);
  s.rgb.assign(3 * n, 0);
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      s.rgb[3 * (v * 40 + u) + (u < 25 ? 0 : 2)] = 255;
    }
  }
  return s;
}

// x = (u + 0.5 - 20) / 40 in [0, 0.25] gives u = 20..29 (10 columns);
// y = (v + 0.5 - 15) / 40 in [-0.1, 0.1] gives v = 11..18 (8 rows).
const Eigen::AlignedBox3d kRegion(Eigen::Vector3d(0, -0.1, 0.9),
                                  Eigen::Vector3d(0.25, 0.1, 1.1));

int Count(const std::vector<std::uint8_t>& m) {
  int c = 0;
  for (auto x : m) c += x;
  return c;
}

TEST(RegionColorSegmenterTest, RegionAloneKeepsThePixelsInTheBox) {
  const Scene s = Wall();
  std::vector<std::uint8_t> out;
  RegionColorSegmenter(kRegion, std::nullopt).Segment(s.input(), &out);
  EXPECT_EQ(Count(out), 80);
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      const bool want = u >= 20 && u <= 29 && v >= 11 && v <= 18;
      EXPECT_EQ(out[v * 40 + u], want) << u << " " << v;
    }
  }
}

TEST(RegionColorSegmenterTest, HueRangesWrapThroughZero) {
  const Scene s = Wall();
  std::vector<std::uint8_t> out;
  planner::HsvRange red;  // Pure red has hue 0.
  red.hue_min = 170;
  red.hue_max = 10;
  red.saturation_min = 100;
  RegionColorSegmenter(kRegion, red).Segment(s.input(), &out);
  EXPECT_EQ(Count(out), 5 * 8);  // Columns 20..24.
  for (int v = 0; v < 30; ++v) {
    for (int u = 25; u < 40; ++u) EXPECT_EQ(out[v * 40 + u], 0);
  }
  planner::HsvRange not_red = red;
  not_red.hue_min = 5;
  not_red.hue_max = 10;
  RegionColorSegmenter(kRegion, not_red).Segment(s.input(), &out);
  EXPECT_EQ(Count(out), 0);
  planner::HsvRange blue;  // Pure blue has hue 120.
  blue.hue_min = 110;
  blue.hue_max = 130;
  RegionColorSegmenter(kRegion, blue).Segment(s.input(), &out);
  EXPECT_EQ(Count(out), 5 * 8);  // Columns 25..29.
}

TEST(RegionColorSegmenterTest, UnusablePixelsAndOtherDepthsAreNotTarget) {
  Scene s = Wall();
  s.usable[15 * 40 + 22] = 0;
  s.depth[16 * 40 + 22] = 2.0f;  // Behind the box.
  std::vector<std::uint8_t> out;
  RegionColorSegmenter(kRegion, std::nullopt).Segment(s.input(), &out);
  EXPECT_EQ(Count(out), 78);
  EXPECT_EQ(out[15 * 40 + 22], 0);
  EXPECT_EQ(out[16 * 40 + 22], 0);
}

TEST(RegionColorSegmenterTest, RefusesEmptyRegionsAndBadRanges) {
  EXPECT_THROW(
      RegionColorSegmenter(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0),
                                               Eigen::Vector3d(0, 1, 1)),
                           std::nullopt),
      std::invalid_argument);
  planner::HsvRange bad;
  bad.hue_max = 200;
  EXPECT_THROW(RegionColorSegmenter(kRegion, bad), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception::fusion
