#include "tendril/perception/fusion/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tendril::perception::fusion {
namespace {

constexpr int B = TsdfVolume::kBlock;

int Local(int i, int j, int k) { return ((k % B) * B + (j % B)) * B + (i % B); }

// The depth at image point (uf, vf): bilinear between the four pixel
// centres around it when they share the nearest pixel's label and lie within
// the truncation of its depth (one surface), else the nearest pixel's.
float Sample(const PinholeCamera& cam, const std::vector<float>& depth,
             const std::vector<PixelLabel>& labels, double uf, double vf,
             size_t nearest, float trunc) {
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
  const float inv_trunc = 1.0f / trunc;
  const float max_w = options_.max_weight;
  const double zmin = std::max(options_.min_depth, 1e-6);
  std::vector<int> changed;
  for (int id = 0; id < num_blocks(); ++id) {
    const Eigen::Vector3i b = BlockCoords(id);
    const Eigen::Vector3d lo_W =
        origin_W_ + voxel_size_ * (B * b).cast<double>();
    // Cull blocks wholly behind the camera or beside the image.
    bool all_behind = true;
    bool left = true, right = true, up = true, down = true;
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
      } else {
        left = right = up = down = false;
      }
    }
    if (all_behind || left || right || up || down) continue;
    bool block_changed = false;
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
          const float d = Sample(cam, depth, labels, uf, vf, pix, trunc);
          const float sdf = float(d - z);
          float w = 1.0f;
          bool near = false;
          if (label == PixelLabel::kTarget) {
            if (sdf < -trunc) continue;  // Hidden behind the surface.
            near = sdf <= trunc;
            if (weights != nullptr) w = (*weights)[pix];
          } else if (sdf <= trunc) {
            continue;  // At or behind clutter: no evidence for the target.
          }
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
  }
  return changed;
}

}  // namespace tendril::perception::fusion
