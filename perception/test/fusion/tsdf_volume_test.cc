#include "tendril/perception/fusion/tsdf_volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace tendril::perception::fusion {
namespace {

// A camera at the origin of W looking along +z at a wall of depth `d`.
PinholeCamera Camera(int w = 80, int h = 60) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 60;
  c.cx = w / 2.0;
  c.cy = h / 2.0;
  return c;
}

Eigen::AlignedBox3d Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return Eigen::AlignedBox3d(lo, hi);
}

TEST(TsdfVolumeTest, RefusesRegionsOfZeroOrNegativeSize) {
  EXPECT_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, 0.0, 0.1})),
               std::invalid_argument);
  EXPECT_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, -0.1, 0.1})),
               std::invalid_argument);
  EXPECT_THROW(TsdfVolume(Eigen::AlignedBox3d()), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TsdfVolume(Box({0, 0, nan}, {0.1, 0.1, 0.1})),
               std::invalid_argument);
  TsdfOptions bad;
  bad.voxel_size = 0;
  EXPECT_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, 0.1, 0.1}), bad),
               std::invalid_argument);
  // The band behind a surface: positive, no deeper than the truncation.
  for (double behind : {0.0, -1.0, 3.5, nan}) {
    TsdfOptions b;
    b.behind_voxels = behind;
    EXPECT_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, 0.1, 0.1}), b),
                 std::invalid_argument)
        << behind;
  }
  TsdfOptions full;
  full.behind_voxels = full.truncation_voxels;
  EXPECT_NO_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, 0.1, 0.1}), full));
}

TEST(TsdfVolumeTest, GridCoversTheRegionInBlocksWithAnOutsideBorder) {
  // 0.1 / 0.004 = 25 region voxels, + 2 border = 27, 4 blocks of 8 = 32.
  TsdfVolume tsdf(Box({0, 0, 0}, {0.1, 0.06, 0.02}));
  EXPECT_EQ(tsdf.dims(), Eigen::Vector3i(32, 24, 8));
  EXPECT_EQ(tsdf.block_dims(), Eigen::Vector3i(4, 3, 1));
  EXPECT_EQ(tsdf.voxel(0, 5, 3).state, VoxelState::kOutside);
  EXPECT_EQ(tsdf.voxel(26, 5, 3).state, VoxelState::kOutside);
  EXPECT_EQ(tsdf.voxel(25, 15, 5).state, VoxelState::kUnseen);
  EXPECT_EQ(tsdf.voxel(1, 1, 1).state, VoxelState::kUnseen);
  EXPECT_NEAR(
      (tsdf.Center(1, 1, 1) - Eigen::Vector3d(0.002, 0.002, 0.002)).norm(), 0,
      1e-12);
  EXPECT_EQ(tsdf.Value(0, 0, 0), 1.0f);
  EXPECT_EQ(tsdf.Value(3, 3, 3), -1.0f);
}

TEST(TsdfVolumeTest, AWallGivesTheAnalyticSignedDistance) {
  const double d = 0.5;
  TsdfVolume tsdf(Box({-0.04, -0.03, 0.46}, {0.04, 0.03, 0.54}));
  const PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  std::vector<float> depth(n, float(d));
  std::vector<PixelLabel> labels(n, PixelLabel::kTarget);
  const auto changed = tsdf.Integrate(cam, depth, labels);
  EXPECT_FALSE(changed.empty());
  const double trunc = tsdf.truncation();
  // Updated up to behind_voxels behind the wall, a truncation in front.
  const double back = tsdf.options().behind_voxels * tsdf.voxel_size();
  int near = 0, empty = 0, hidden = 0;
  for (int k = 0; k < tsdf.dims().z(); ++k) {
    for (int j = 0; j < tsdf.dims().y(); ++j) {
      for (int i = 0; i < tsdf.dims().x(); ++i) {
        const TsdfVoxel& v = tsdf.voxel(i, j, k);
        if (v.state == VoxelState::kOutside) continue;
        const double z = tsdf.Center(i, j, k).z();
        const double sdf = d - z;  // Every pixel of the wall has depth d.
        if (sdf < -back - 1e-9) {
          EXPECT_EQ(v.state, VoxelState::kUnseen) << i << " " << j << " " << k;
          EXPECT_EQ(v.observations, 0);
          ++hidden;
        } else if (sdf > trunc + 1e-9) {
          EXPECT_EQ(v.state, VoxelState::kEmpty);
          EXPECT_FLOAT_EQ(v.sdf, 1.0f);
          EXPECT_EQ(v.observations, 1);
          ++empty;
        } else if (std::abs(sdf + back) > 1e-9 &&
                   std::abs(sdf - trunc) > 1e-9) {
          EXPECT_EQ(v.state, VoxelState::kNearSurface);
          EXPECT_NEAR(v.sdf, sdf / trunc, 1e-5);
          ++near;
        }
      }
    }
  }
  EXPECT_GT(near, 100);
  EXPECT_GT(empty, 100);
  EXPECT_GT(hidden, 100);
}

TEST(TsdfVolumeTest, CountsGrowPerFrameAndWeightsAverage) {
  TsdfVolume tsdf(Box({-0.02, -0.02, 0.48}, {0.02, 0.02, 0.52}));
  const PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  std::vector<PixelLabel> labels(n, PixelLabel::kTarget);
  // Two frames at depths 0.500 and 0.504: the average is 0.502.
  tsdf.Integrate(cam, std::vector<float>(n, 0.500f), labels);
  tsdf.Integrate(cam, std::vector<float>(n, 0.504f), labels);
  int checked = 0;
  for (int k = 1; k < tsdf.dims().z(); ++k) {
    const TsdfVoxel& v = tsdf.voxel(5, 5, k);
    if (v.state != VoxelState::kNearSurface) continue;
    const double z = tsdf.Center(5, 5, k).z();
    // Inside the band for both frames: up to behind_voxels behind the
    // deeper wall, up to a truncation in front of the nearer one.
    const double back = tsdf.options().behind_voxels * tsdf.voxel_size();
    if (0.502 - z > tsdf.truncation() - 0.002 || z - 0.502 > back - 0.002) {
      continue;
    }
    EXPECT_EQ(v.observations, 2);
    EXPECT_NEAR(v.sdf, (0.502 - z) / tsdf.truncation(), 1e-4);
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(TsdfVolumeTest, ClutterOnlyClearsSpaceInFrontOfIt) {
  TsdfVolume tsdf(Box({-0.02, -0.02, 0.46}, {0.02, 0.02, 0.54}));
  const PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  tsdf.Integrate(cam, std::vector<float>(n, 0.5f),
                 std::vector<PixelLabel>(n, PixelLabel::kOther));
  for (int k = 1; k < tsdf.dims().z(); ++k) {
    const TsdfVoxel& v = tsdf.voxel(5, 5, k);
    if (v.state == VoxelState::kOutside) continue;
    const double z = tsdf.Center(5, 5, k).z();
    if (z < 0.5 - tsdf.truncation() - 1e-9) {
      EXPECT_EQ(v.state, VoxelState::kEmpty) << z;
    } else if (z > 0.5 - tsdf.truncation() + 1e-9) {
      EXPECT_EQ(v.state, VoxelState::kUnseen) << z;
    }
  }
}

TEST(TsdfVolumeTest, InvalidPixelsAndBlocksOutOfViewAreUntouched) {
  TsdfVolume tsdf(Box({-0.02, -0.02, 0.46}, {0.02, 0.02, 0.54}));
  PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  EXPECT_TRUE(tsdf.Integrate(cam, std::vector<float>(n, 0.5f),
                             std::vector<PixelLabel>(n, PixelLabel::kInvalid))
                  .empty());
  // Looking away (rotated by pi about x): the region is behind the camera.
  cam.X_WC.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(tsdf.Integrate(cam, std::vector<float>(n, 0.5f),
                             std::vector<PixelLabel>(n, PixelLabel::kTarget))
                  .empty());
  for (int k = 1; k < 10; ++k) {
    EXPECT_EQ(tsdf.voxel(5, 5, k).state, VoxelState::kUnseen);
  }
  EXPECT_THROW(tsdf.Integrate(cam, std::vector<float>(n - 1, 0.5f),
                              std::vector<PixelLabel>(n, PixelLabel::kTarget)),
               std::invalid_argument);
}

// A wall at 0.5 m across a region from 0.40 to 0.60 m deep: a voxel is
// updated exactly when its centre lies at most behind_voxels behind the wall
// (checked voxel by voxel), so the blocks wholly behind are skipped whole,
// and version(block, c) counts a frame exactly when some updated voxel of
// the block has local coordinate 0 on every axis of c (brute force over the
// voxels' observation counts).
TEST(TsdfVolumeTest, UpdatesExactlyTheBandAndCountsFaceVersions) {
  TsdfVolume tsdf(Box({-0.03, -0.03, 0.40}, {0.03, 0.03, 0.60}));
  const PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  const float d = 0.5f;
  tsdf.Integrate(cam, std::vector<float>(n, d),
                 std::vector<PixelLabel>(n, PixelLabel::kTarget));
  // A target pixel updates voxels up to behind_voxels behind its surface.
  const double back = tsdf.options().behind_voxels * tsdf.voxel_size();
  const Eigen::Vector3i dims = tsdf.dims();
  constexpr int B = TsdfVolume::kBlock;
  std::vector<std::array<int, 8>> expected(size_t(tsdf.num_blocks()),
                                           std::array<int, 8>{});
  int updated = 0, behind = 0;
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        const TsdfVoxel& v = tsdf.voxel(i, j, k);
        if (v.state == VoxelState::kOutside) continue;
        const double z = tsdf.Center(i, j, k).z();
        if (z < d + back - 1e-4) {
          EXPECT_EQ(v.observations, 1) << i << " " << j << " " << k;
        } else if (z > d + back + 1e-4) {
          EXPECT_EQ(v.observations, 0) << i << " " << j << " " << k;
          EXPECT_EQ(v.state, VoxelState::kUnseen);
          ++behind;
        }
        if (v.observations == 0) continue;
        ++updated;
        const int m = (i % B == 0) | (j % B == 0) << 1 | (k % B == 0) << 2;
        const int id = tsdf.BlockId(i / B, j / B, k / B);
        for (int c = 0; c < 8; ++c) {
          if ((c & m) == c) expected[id][c] = 1;
        }
      }
    }
  }
  EXPECT_GT(updated, 1000);
  EXPECT_GT(behind, 1000);
  int skipped = 0;
  for (int id = 0; id < tsdf.num_blocks(); ++id) {
    for (int c = 0; c < 8; ++c) {
      EXPECT_EQ(int(tsdf.version(id, c)), expected[id][c])
          << "block " << id << " face set " << c;
    }
    skipped += expected[id][0] == 0;
  }
  EXPECT_GT(skipped, 0);  // Blocks wholly behind the wall.
}

// A wall seen nearly edge-on by wide pixels (as the tip camera looking down
// past a bottle's side from above sees it): the solid x <= 0, z in [0,
// 0.12] (its face x = 0 and its top are target), the floor z = 0 beside it
// clutter; a 32 x 24 camera with fx = 18 looking straight down from x =
// 0.06 at heights 0.55 to 0.15 m (pixels 8 to 30 mm wide at the wall).
// Rendered by exact ray casting here. The fused face must lie where the
// wall is: with skip_coarse_samples the zero crossing of every observed
// column is within 2 mm of x = 0 (median within 1 mm); without it the
// one-sided clipping behind the surface erodes columns by more than 3 mm.
struct GrazingWall {
  static constexpr double kTop = 0.12, kBack = -0.05, kCameraX = 0.06;
  static PinholeCamera CameraAt(double height) {
    PinholeCamera c = Camera(32, 24);  // Centred principal point.
    c.fx = c.fy = 18;
    c.X_WC.linear() =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    c.X_WC.translation() = Eigen::Vector3d(kCameraX, 0, height);
    return c;
  }
  // Depth (along the optical axis) and label of every pixel.
  static void Render(const PinholeCamera& c, std::vector<float>* depth,
                     std::vector<PixelLabel>* labels) {
    depth->assign(size_t(c.width) * c.height, 0.0f);
    labels->assign(depth->size(), PixelLabel::kOther);
    const Eigen::Vector3d o = c.X_WC.translation();
    for (int v = 0; v < c.height; ++v) {
      for (int u = 0; u < c.width; ++u) {
        const size_t i = size_t(v) * c.width + u;
        // W-direction of the ray, scaled so that depth t moves z by -t.
        const Eigen::Vector3d r = c.X_WC.linear() * c.BackProject(u, v, 1.0);
        const double t_top = o.z() - kTop;
        const double x_top = o.x() + t_top * r.x();
        double t = o.z();  // The floor.
        PixelLabel label = PixelLabel::kOther;
        if (x_top >= kBack && x_top <= 0) {
          t = t_top;
          label = PixelLabel::kTarget;
        } else if (r.x() < 0) {
          const double t_face = -o.x() / r.x();
          if (o.z() - t_face >= 0 && o.z() - t_face <= kTop) {
            t = t_face;
            label = PixelLabel::kTarget;
          } else if (o.x() + o.z() * r.x() <= 0) {
            label = PixelLabel::kInvalid;  // Would hit the solid's foot.
          }
        }
        (*depth)[i] = float(t);
        (*labels)[i] = label;
      }
    }
  }
  // The fused face's x in each observed column (j, k) of the face's middle:
  // where Value changes sign from the +x side, linearly interpolated.
  static std::vector<double> FaceCrossings(const TsdfVolume& tsdf) {
    std::vector<double> xs;
    const Eigen::Vector3i dims = tsdf.dims();
    for (int k = 0; k < dims.z(); ++k) {
      for (int j = 0; j < dims.y(); ++j) {
        const Eigen::Vector3d c = tsdf.Center(0, j, k);
        if (c.z() < 0.03 || c.z() > 0.09 || std::abs(c.y()) > 0.015) continue;
        for (int i = dims.x() - 2; i > 0; --i) {
          const float a = tsdf.Value(i, j, k), b = tsdf.Value(i - 1, j, k);
          if (a >= 0 && b < 0) {
            if (tsdf.voxel(i - 1, j, k).state != VoxelState::kNearSurface) {
              break;  // Unseen behind free space: no measured face here.
            }
            const double xa = tsdf.Center(i, j, k).x();
            const double xb = tsdf.Center(i - 1, j, k).x();
            xs.push_back(xa + (xb - xa) * a / (a - b));
            break;
          }
        }
      }
    }
    return xs;
  }
  static std::vector<double> Fuse(const TsdfOptions& options) {
    TsdfVolume tsdf(Box({-0.04, -0.04, 0.02}, {0.04, 0.04, 0.10}), options);
    std::vector<float> depth;
    std::vector<PixelLabel> labels;
    for (double h = 0.55; h >= 0.15 - 1e-9; h -= 0.01) {
      const PinholeCamera c = CameraAt(h);
      Render(c, &depth, &labels);
      tsdf.Integrate(c, depth, labels);
    }
    return FaceCrossings(tsdf);
  }
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(TsdfVolumeTest, AWallSeenEdgeOnByWidePixelsDoesNotErode) {
  const std::vector<double> xs = GrazingWall::Fuse(TsdfOptions{});
  ASSERT_GE(xs.size(), 10u);
  for (double x : xs) EXPECT_NEAR(x, 0.0, 0.002);
  EXPECT_LT(std::abs(Median(xs)), 0.001);

  TsdfOptions old;
  old.skip_coarse_samples = false;
  const std::vector<double> eroded = GrazingWall::Fuse(old);
  ASSERT_FALSE(eroded.empty());
  EXPECT_LT(*std::min_element(eroded.begin(), eroded.end()), -0.003);
}

// A wall 0.8 m away seen by pixels 0.8 / 60 = 13 mm wide, beyond
// max_footprint_voxels (3 x 4 mm): the surface band is left alone, the free
// space more than a truncation in front of the wall is cleared. With no
// limit the same frame measures the band.
TEST(TsdfVolumeTest, PixelsFarWiderThanAVoxelOnlyClearFreeSpace) {
  const PinholeCamera cam = Camera();
  const size_t n = size_t(cam.width) * cam.height;
  const std::vector<float> depth(n, 0.8f);
  const std::vector<PixelLabel> labels(n, PixelLabel::kTarget);
  auto count = [&](const TsdfOptions& options, int* near, int* empty,
                   int* wrong) {
    TsdfVolume tsdf(Box({-0.02, -0.02, 0.74}, {0.02, 0.02, 0.84}), options);
    tsdf.Integrate(cam, depth, labels);
    *near = *empty = *wrong = 0;
    for (int k = 0; k < tsdf.dims().z(); ++k) {
      for (int j = 0; j < tsdf.dims().y(); ++j) {
        for (int i = 0; i < tsdf.dims().x(); ++i) {
          const TsdfVoxel& v = tsdf.voxel(i, j, k);
          const double sdf = 0.8 - tsdf.Center(i, j, k).z();
          if (v.state == VoxelState::kNearSurface) ++*near;
          if (v.state == VoxelState::kEmpty) {
            ++*empty;
            if (sdf <= tsdf.truncation()) ++*wrong;
          }
        }
      }
    }
  };
  int near = 0, empty = 0, wrong = 0;
  count(TsdfOptions{}, &near, &empty, &wrong);
  EXPECT_EQ(near, 0);
  EXPECT_GT(empty, 100);
  EXPECT_EQ(wrong, 0);  // Nothing within a truncation of the wall cleared.
  TsdfOptions unlimited;
  unlimited.max_footprint_voxels = std::numeric_limits<double>::infinity();
  count(unlimited, &near, &empty, &wrong);
  EXPECT_GT(near, 100);
  TsdfOptions bad;
  bad.max_footprint_voxels = 0.5;
  EXPECT_THROW(TsdfVolume(Box({0, 0, 0}, {0.1, 0.1, 0.1}), bad),
               std::invalid_argument);
}

}  // namespace

}  // namespace tendril::perception::fusion
