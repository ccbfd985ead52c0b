#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "tendril/perception/fusion/depth_view.h"

namespace tendril::perception::fusion {

/// Options of TsdfVolume; every field has a default.
struct TsdfOptions {
  double voxel_size = 0.004;       ///< Edge of a voxel, metres (3–5 mm).
  double truncation_voxels = 3.0;  ///< The band |sdf| <= this many voxels.
  /// How far behind a measured surface (along the ray) a target pixel
  /// updates voxels, in voxels (in (0, truncation_voxels]). A measurement
  /// says nothing of what lies behind the surface; a band as deep as the
  /// truncation in front assumes the target is at least that thick, and
  /// where it is thinner (limbs, the gaps between them) the bands of its
  /// two sides fill the gap with measured surface: on the held-out s0002's
  /// Wuson 3 voxels gave 83 % of the observed vertices within 3 mm of the
  /// true surface, 1.5 voxels (6 mm, 2.4 sigma of the depth noise at
  /// 0.5 m) 98.8 % (docs/perception.md, "Accuracy").
  double behind_voxels = 1.5;
  float max_weight = 64.0f;  ///< Cap on a voxel's accumulated weight.
  /// A pixel whose footprint at a voxel (its depth over the focal length)
  /// is wider than the voxel updates it with the weight scaled by
  /// (voxel / footprint)^2, the share of the pixel the voxel covers.
  bool footprint_weights = true;
  /// A target pixel whose depth cannot be interpolated at a voxel (a
  /// neighbour is not target or lies a truncation away) and whose depth
  /// step to its neighbours exceeds twice the band behind the surface does
  /// not update the voxel.
  bool skip_coarse_samples = true;
  /// A target pixel wider at a voxel than this many voxels (depth > this ×
  /// voxel × focal length) does not update the voxel's surface band, only
  /// the free space more than a truncation in front of its surface.
  double max_footprint_voxels = 3.0;
  double min_depth = 0.01;  ///< Nearer measurements are ignored.
};

/// What has been learnt about a voxel.
enum class VoxelState : std::uint8_t {
  kUnseen = 0,       ///< No frame has said anything: inside, for meshing.
  kEmpty = 1,        ///< Seen free (in front of a measured surface), only.
  kNearSurface = 2,  ///< Once within the truncation band of a target surface.
  kOutside = 3,      ///< The border layer outside the region: always free.
};

/// One voxel: the truncated signed distance (in units of the truncation,
/// in [-1, 1], positive in front of the surface), its weight, the number of
/// frames that observed it, and its state.
struct TsdfVoxel {
  float sdf = -1.0f;
  float weight = 0.0f;
  std::uint16_t observations = 0;
  VoxelState state = VoxelState::kUnseen;
};

/// A TSDF over the task's region box, in blocks of 8^3 voxels, integrated
/// projectively with weights. The grid holds the region plus one layer of
/// kOutside voxels on each side (and up to the next block), so that the
/// zero level set of Value() is closed: unseen space counts as inside.
class TsdfVolume {
 public:
  static constexpr int kBlock = 8;  ///< Voxels per block edge.
  using Block = std::array<TsdfVoxel, kBlock * kBlock * kBlock>;

  /// Throws std::invalid_argument when the region is empty, of zero or
  /// negative size or not finite, or an option is out of range.
  TsdfVolume(const Eigen::AlignedBox3d& region_W,
             const TsdfOptions& options = {});

  /// Integrates one frame: for every region voxel that projects into a
  /// pixel with a label, sdf = depth(pixel) - z_C(voxel). A target pixel
  /// updates voxels with sdf >= -behind_voxels voxels (clamped to +1 beyond
  /// the truncation in front);
  /// an kOther pixel only clears voxels more than a truncation in front of
  /// it. Each updated voxel's observation count grows by one. `depth` and
  /// `labels` have one value per pixel; `weights` (optional, may be null)
  /// scales the weight of each target pixel. Returns the ids of the blocks
  /// whose voxels changed, ascending.
  std::vector<int> Integrate(const PinholeCamera& camera,
                             const std::vector<float>& depth,
                             const std::vector<PixelLabel>& labels,
                             const std::vector<float>* weights = nullptr);

  /// The value meshing uses at global voxel (i, j, k): sdf when seen, -1
  /// when unseen, +1 outside the region.
  float Value(int i, int j, int k) const;
  const TsdfVoxel& voxel(int i, int j, int k) const;
  /// How many frames updated a voxel of block `id` whose local coordinate
  /// is 0 on every axis of face set `c` (bit 0: x, 1: y, 2: z; c = 0: any
  /// voxel): the voxels the block at coordinates (its) - Offset(c) reads
  /// for meshing. Unchanged counts mean unchanged voxels there.
  std::uint32_t version(int id, int c) const {
    return versions_[size_t(id) * 8 + c];
  }
  /// The voxels of block `id`, x fastest: ((z * kBlock) + y) * kBlock + x.
  const Block& block(int id) const { return blocks_[id]; }
  /// The centre of global voxel (i, j, k) in W.
  Eigen::Vector3d Center(int i, int j, int k) const {
    return origin_W_ + voxel_size_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  }

  /// Voxels along each axis (a multiple of kBlock).
  const Eigen::Vector3i& dims() const { return dims_; }
  /// Blocks along each axis.
  const Eigen::Vector3i& block_dims() const { return block_dims_; }
  int num_blocks() const { return int(blocks_.size()); }
  /// The block id of block coordinates (bx, by, bz).
  int BlockId(int bx, int by, int bz) const {
    return (bz * block_dims_.y() + by) * block_dims_.x() + bx;
  }
  Eigen::Vector3i BlockCoords(int id) const;
  double voxel_size() const { return voxel_size_; }
  double truncation() const { return truncation_; }
  const Eigen::AlignedBox3d& region_W() const { return region_W_; }
  const TsdfOptions& options() const { return options_; }

 private:
  TsdfVoxel& At(int i, int j, int k);

  TsdfOptions options_;
  Eigen::AlignedBox3d region_W_;
  double voxel_size_ = 0;
  double truncation_ = 0;
  Eigen::Vector3d origin_W_;  // Corner of voxel (0, 0, 0).
  Eigen::Vector3i dims_;
  Eigen::Vector3i block_dims_;
  std::vector<Block> blocks_;
  std::vector<std::uint32_t> versions_;  // 8 per block, see version().
};

}  // namespace tendril::perception::fusion
