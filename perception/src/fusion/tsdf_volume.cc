#include "tendril/perception/fusion/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tendril::perception::fusion {
namespace {

constexpr int B = TsdfVolume::kBlock;

// Bit c of kFaceSets[m] is set when c's axes are among m's: a voxel whose
// local coordinate is 0 on the axes of m is read by the block at offset -c
// for every such c.
constexpr std::uint8_t kFaceSets[8] = {0x01, 0x03, 0x05, 0x0F,
                                       0x11, 0x33, 0x55, 0xFF};

int Local(int i, int j, int k) { return ((k % B) * B + (j % B)) * B + (i % B); }

// The depth at image point (uf, vf): bilinear between the four pixel
// centres around it when they share the nearest pixel's label and lie within
// the truncation of its depth (one surface), else the nearest pixel's.
float Sample(const PinholeCamera& cam, const std::vector<float>& depth,
             const std::vector<PixelLabel>& labels, double uf, double vf,
             size_t nearest, float trunc, bool* interpolated) {
  *interpolated = false;
  const float d0 = depth[nearest];
  const double x = uf - 0.5, y = vf - 0.5;
  const int u0 = int(std::floor(x)), v0 = int(std::floor(y));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= cam.width || v0 + 1 >= cam.height) {
    return d0;
  }
  const size_t i00 = size_t(v0) * cam.width + u0;
  const size_t idx[4] = {i00, i00 + 1, i00 + cam.width, i00 + cam.width + 1};
  for (size_t i : idx) {
    if (labels[i] != labels[nearest] || !(std::abs(depth[i] - d0) < trunc)) {
      return d0;
    }
  }
  const float a = float(x - u0), b = float(y - v0);
  *interpolated = true;
  return (1 - b) * ((1 - a) * depth[idx[0]] + a * depth[idx[1]]) +
         b * ((1 - a) * depth[idx[2]] + a * depth[idx[3]]);
}

}  // namespace

TsdfVolume::TsdfVolume(const Eigen::AlignedBox3d& region_W,
                       const TsdfOptions& options)
    : options_(options), region_W_(region_W) {
  if (region_W.isEmpty() || !region_W.min().allFinite() ||
      !region_W.max().allFinite() || (region_W.sizes().array() <= 0).any()) {
    throw std::invalid_argument(
        "TSDF: the region box must have a positive, finite size");
  }
  if (!(options.voxel_size > 0) || !std::isfinite(options.voxel_size)) {
    throw std::invalid_argument("TSDF: voxel_size must be positive");
  }
  if (!(options.truncation_voxels >= 1) ||
      !std::isfinite(options.truncation_voxels)) {
    throw std::invalid_argument("TSDF: truncation_voxels must be >= 1");
  }
  if (!(options.max_footprint_voxels >= 1)) {
    throw std::invalid_argument(
        "TSDF: max_footprint_voxels must be >= 1 (or infinite)");
  }
  if (!(options.behind_voxels > 0) ||
      !(options.behind_voxels <= options.truncation_voxels)) {
    throw std::invalid_argument(
        "TSDF: behind_voxels must be in (0, truncation_voxels]");
  }
  if (!(options.max_weight > 0) || !(options.min_depth >= 0)) {
    throw std::invalid_argument("TSDF: max_weight and min_depth out of range");
  }
  voxel_size_ = options.voxel_size;
  truncation_ = options.truncation_voxels * voxel_size_;
  // Region voxels are those whose centre lies in the box: indices 1..n along
  // an axis; index 0 and everything past n are the kOutside border.
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) {
    n[a] = int(std::floor(region_W.sizes()[a] / voxel_size_ + 0.5));
    if (n[a] < 1) {
      throw std::invalid_argument(
          "TSDF: the region box is thinner than half a voxel");
    }
    if (n[a] > 4096) {
      throw std::invalid_argument("TSDF: the region box holds too many voxels");
    }
    block_dims_[a] = (n[a] + 2 + B - 1) / B;
    dims_[a] = block_dims_[a] * B;
  }
  origin_W_ = region_W.min() - Eigen::Vector3d::Constant(voxel_size_);
  blocks_.resize(size_t(block_dims_.prod()));
  versions_.assign(blocks_.size() * 8, 0);
  for (int k = 0; k < dims_.z(); ++k) {
    for (int j = 0; j < dims_.y(); ++j) {
      for (int i = 0; i < dims_.x(); ++i) {
        const bool inside = i >= 1 && i <= n.x() && j >= 1 && j <= n.y() &&
                            k >= 1 && k <= n.z();
        TsdfVoxel& v = At(i, j, k);
        v.state = inside ? VoxelState::kUnseen : VoxelState::kOutside;
        v.sdf = inside ? -1.0f : 1.0f;
      }
    }
  }
}

TsdfVoxel& TsdfVolume::At(int i, int j, int k) {
  return blocks_[BlockId(i / B, j / B, k / B)][Local(i, j, k)];
}

const TsdfVoxel& TsdfVolume::voxel(int i, int j, int k) const {
  return blocks_[BlockId(i / B, j / B, k / B)][Local(i, j, k)];
}

float TsdfVolume::Value(int i, int j, int k) const {
  const TsdfVoxel& v = voxel(i, j, k);
  switch (v.state) {
    case VoxelState::kUnseen:
      return -1.0f;
    case VoxelState::kOutside:
      return 1.0f;
    default:
      return v.sdf;
  }
}

Eigen::Vector3i TsdfVolume::BlockCoords(int id) const {
  return Eigen::Vector3i(id % block_dims_.x(),
                         (id / block_dims_.x()) % block_dims_.y(),
                         id / (block_dims_.x() * block_dims_.y()));
}

std::vector<int> TsdfVolume::Integrate(const PinholeCamera& cam,
                                       const std::vector<float>& depth,
                                       const std::vector<PixelLabel>& labels,
                                       const std::vector<float>* weights) {
  const size_t n = size_t(cam.width) * cam.height;
  if (depth.size() != n || labels.size() != n ||
      (weights != nullptr && weights->size() != n)) {
    throw std::invalid_argument("TSDF: images do not match the camera");
  }
  const Eigen::Isometry3d X_CW = cam.X_WC.inverse();
  const Eigen::Matrix3d R = X_CW.linear();
  const Eigen::Vector3d step_i = R.col(0) * voxel_size_;
  const Eigen::Vector3d step_j = R.col(1) * voxel_size_;
  const Eigen::Vector3d step_k = R.col(2) * voxel_size_;
  const float trunc = float(truncation_);
  const float behind = float(options_.behind_voxels * voxel_size_);
  const float inv_trunc = 1.0f / trunc;
  const float max_w = options_.max_weight;
  const double zmin = std::max(options_.min_depth, 1e-6);
  // Beyond this depth a pixel is wider than a voxel.
  const double coarse_z = voxel_size_ * std::min(cam.fx, cam.fy);
  // Beyond this depth a pixel is wider than max_footprint_voxels.
  const double widest_z = options_.max_footprint_voxels * coarse_z;
  // The deepest labelled pixel of each kTile x kTile tile (-inf: none). A
  // voxel changes only if its pixel is labelled and z <= d + trunc, where d
  // (bilinear among pixels within trunc of the nearest pixel's depth d0)
  // is below d0 + trunc: a block whose nearest point lies deeper than every
  // labelled pixel it projects onto by 2 trunc (and a margin for rounding)
  // holds no voxel this frame changes, and is skipped.
  constexpr int kTile = 8;
  const int tiles_x = (cam.width + kTile - 1) / kTile;
  const int tiles_y = (cam.height + kTile - 1) / kTile;
  thread_local std::vector<float> tile_max;
  tile_max.assign(size_t(tiles_x) * tiles_y,
                  -std::numeric_limits<float>::infinity());
  for (int v = 0; v < cam.height; ++v) {
    float* row = tile_max.data() + size_t(v / kTile) * tiles_x;
    for (int u = 0; u < cam.width; ++u) {
      const size_t i = size_t(v) * cam.width + u;
      if (labels[i] == PixelLabel::kInvalid) continue;
      float& m = row[u / kTile];
      m = std::max(m, depth[i]);
    }
  }
  // Each target pixel's largest depth step to a 4-neighbour target pixel
  // (+inf with none).
  thread_local std::vector<float> step;
  if (options_.skip_coarse_samples) {
    step.assign(n, 0.0f);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const size_t i = size_t(v) * cam.width + u;
        if (labels[i] != PixelLabel::kTarget) continue;
        float m = 0.0f;
        bool any = false;
        auto look = [&](size_t j) {
          if (labels[j] != PixelLabel::kTarget) return;
          any = true;
          m = std::max(m, std::abs(depth[j] - depth[i]));
        };
        if (u > 0) look(i - 1);
        if (u + 1 < cam.width) look(i + 1);
        if (v > 0) look(i - cam.width);
        if (v + 1 < cam.height) look(i + cam.width);
        step[i] = any ? m : std::numeric_limits<float>::infinity();
      }
    }
  }
  const double reach = 2.0 * truncation_ + voxel_size_;
  std::vector<int> changed;
  for (int id = 0; id < num_blocks(); ++id) {
    const Eigen::Vector3i b = BlockCoords(id);
    const Eigen::Vector3d lo_W =
        origin_W_ + voxel_size_ * (B * b).cast<double>();
    // Cull blocks wholly behind the camera or beside the image.
    bool all_behind = true, all_front = true;
    bool left = true, right = true, up = true, down = true;
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    double znear = 1e300;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p_C =
          X_CW *
          (lo_W + voxel_size_ * B *
                      Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1));
      if (p_C.z() > zmin) {
        all_behind = false;
        const double u = cam.fx * p_C.x() / p_C.z() + cam.cx;
        const double v = cam.fy * p_C.y() / p_C.z() + cam.cy;
        left &= u < 0;
        right &= u >= cam.width;
        up &= v < 0;
        down &= v >= cam.height;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
        znear = std::min(znear, p_C.z());
      } else {
        left = right = up = down = false;
        all_front = false;
      }
    }
    if (all_behind || left || right || up || down) continue;
    if (all_front) {
      // Its voxels' pixels lie in the corners' projected box (clamped to
      // the image before the conversion to int).
      auto clamp = [](double x, int hi) {
        return int(std::floor(std::clamp(x, 0.0, double(hi))));
      };
      const int tu0 = std::max(0, clamp(umin, cam.width - 1) - 1) / kTile;
      const int tu1 =
          std::min(cam.width - 1, clamp(umax, cam.width - 1) + 1) / kTile;
      const int tv0 = std::max(0, clamp(vmin, cam.height - 1) - 1) / kTile;
      const int tv1 =
          std::min(cam.height - 1, clamp(vmax, cam.height - 1) + 1) / kTile;
      float deepest = -std::numeric_limits<float>::infinity();
      for (int tv = tv0; tv <= tv1; ++tv) {
        for (int tu = tu0; tu <= tu1; ++tu) {
          deepest = std::max(deepest, tile_max[size_t(tv) * tiles_x + tu]);
        }
      }
      if (!(znear <= double(deepest) + reach)) continue;
    }
    bool block_changed = false;
    std::uint8_t touched = 0;  // Bit c: a voxel of face set c was updated.
    Block& block = blocks_[id];
    const Eigen::Vector3d p0_C =
        X_CW * (lo_W + Eigen::Vector3d::Constant(0.5 * voxel_size_));
    for (int lk = 0; lk < B; ++lk) {
      for (int lj = 0; lj < B; ++lj) {
        Eigen::Vector3d p_C = p0_C + lj * step_j + lk * step_k;
        for (int li = 0; li < B; ++li, p_C += step_i) {
          TsdfVoxel& vox = block[(lk * B + lj) * B + li];
          if (vox.state == VoxelState::kOutside) continue;
          const double z = p_C.z();
          if (z <= zmin) continue;
          const double uf = cam.fx * p_C.x() / z + cam.cx;
          const double vf = cam.fy * p_C.y() / z + cam.cy;
          if (!(uf >= 0 && vf >= 0 && uf < cam.width && vf < cam.height)) {
            continue;
          }
          const size_t pix = size_t(int(vf)) * cam.width + size_t(int(uf));
          const PixelLabel label = labels[pix];
          if (label == PixelLabel::kInvalid) continue;
          bool interpolated = false;
          const float d =
              Sample(cam, depth, labels, uf, vf, pix, trunc, &interpolated);
          const float sdf = float(d - z);
          // The nearest pixel's depth stands for the voxel's ray only up to
          // half the depth step to its neighbours: where that exceeds the
          // band behind the surface, the band would clip the errors on one
          // side only (a surface seen at a grazing angle by wide pixels
          // would erode), so such a pixel says nothing of the voxel.
          if (label == PixelLabel::kTarget && !interpolated &&
              options_.skip_coarse_samples && step[pix] > 2.0f * behind) {
            continue;
          }
          float w = 1.0f;
          bool near = false;
          if (label == PixelLabel::kTarget) {
            if (sdf < -behind) continue;  // Hidden behind the surface.
            near = sdf <= trunc;
            // A pixel much wider than the voxel cannot place the surface
            // within it; the free space well in front of it still counts.
            if (near && z > widest_z) continue;
            if (weights != nullptr) w = (*weights)[pix];
          } else if (sdf <= trunc) {
            continue;  // At or behind clutter: no evidence for the target.
          }
          if (options_.footprint_weights && z > coarse_z) {
            const float share = float(coarse_z / z);
            w *= share * share;
          }
          touched |= kFaceSets[(li == 0) | (lj == 0) << 1 | (lk == 0) << 2];
          const float value = std::min(1.0f, sdf * inv_trunc);
          const VoxelState before_state = vox.state;
          const float before = vox.sdf;
          if (vox.state == VoxelState::kUnseen) {
            vox.sdf = value;
            vox.weight = std::min(w, max_w);
            vox.state = VoxelState::kEmpty;
          } else {
            vox.sdf = (vox.sdf * vox.weight + value * w) / (vox.weight + w);
            vox.weight = std::min(vox.weight + w, max_w);
          }
          if (near) vox.state = VoxelState::kNearSurface;
          if (vox.observations < 0xFFFF) ++vox.observations;
          block_changed |= vox.state != before_state ||
                           vox.state == VoxelState::kNearSurface ||
                           vox.sdf != before;
        }
      }
    }
    if (block_changed) changed.push_back(id);
    for (int c = 0; c < 8; ++c) {
      if (touched >> c & 1) ++versions_[size_t(id) * 8 + c];
    }
  }
  return changed;
}

}  // namespace tendril::perception::fusion
