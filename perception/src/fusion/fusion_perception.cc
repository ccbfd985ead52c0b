#include "tendril/perception/fusion_perception.h"

#include <octomap/OcTree.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "tendril/perception/fusion/region_color_segmenter.h"

namespace tendril::perception {
namespace {

using fusion::PixelLabel;

// An HSV range around an rgb colour in [0, 1]: hue +-10, saturation from
// half of the colour's, any value but the darkest.
planner::HsvRange RangeAround(const Eigen::Vector3d& rgb) {
  cv::Mat px(1, 1, CV_8UC3);
  for (int c = 0; c < 3; ++c) {
    px.at<cv::Vec3b>(0, 0)[c] =
        cv::saturate_cast<std::uint8_t>(std::lround(255.0 * rgb[c]));
  }
  cv::Mat hsv;
  cv::cvtColor(px, hsv, cv::COLOR_RGB2HSV);
  const cv::Vec3b h = hsv.at<cv::Vec3b>(0, 0);
  planner::HsvRange r;
  r.hue_min = (int(h[0]) + 180 - 10) % 180;
  r.hue_max = (int(h[0]) + 10) % 180;
  r.saturation_min = h[1] / 2;
  r.value_min = 30;
  return r;
}

void CheckFrame(const SensorFrame& f, const planner::ArmModel& arm) {
  ValidateFrame(f);
  if (!(f.cx > 0 && f.cx < f.width && f.cy > 0 && f.cy < f.height)) {
    throw std::invalid_argument(
        "camera intrinsics do not match the image: principal point (" +
        std::to_string(f.cx) + ", " + std::to_string(f.cy) +
        ") lies outside the " + std::to_string(f.width) + "x" +
        std::to_string(f.height) + " image");
  }
  if (!std::isfinite(f.fx) || !std::isfinite(f.fy)) {
    throw std::invalid_argument("camera focal lengths are not finite");
  }
  if (f.arm.size() != arm.sections.size()) {
    throw std::invalid_argument(
        "arm state has " + std::to_string(f.arm.size()) +
        " sections, the arm " + std::to_string(arm.sections.size()));
  }
  for (size_t k = 0; k < f.arm.size(); ++k) {
    const auto& q = f.arm[k];
    if (!std::isfinite(q.length) || !std::isfinite(q.curvature) ||
        !std::isfinite(q.phi) || q.length < 0 || q.curvature < 0) {
      throw std::invalid_argument("arm state of section " +
                                  std::to_string(k + 1) + " is not usable");
    }
  }
  for (size_t i = 0; i < f.depth.size(); ++i) {
    const float d = f.depth[i];
    if (std::isnan(d)) continue;  // No measurement.
    if (!std::isfinite(d) || d <= 0) {
      throw std::invalid_argument(
          "depth at pixel (" + std::to_string(i % f.width) + ", " +
          std::to_string(i / f.width) + ") is " + std::to_string(d) +
          "; expected a positive finite depth or NaN");
    }
  }
}

}  // namespace

fusion::PinholeCamera CameraOf(const SensorFrame& f) {
  fusion::PinholeCamera c;
  c.width = f.width;
  c.height = f.height;
  c.fx = f.fx;
  c.fy = f.fy;
  c.cx = f.cx;
  c.cy = f.cy;
  c.X_WC = f.X_WC;
  return c;
}

struct FusionPerception::Scratch {
  std::vector<std::uint8_t> arm_mask;
  std::vector<std::uint8_t> usable;
  std::vector<std::uint8_t> is_target;
  std::vector<PixelLabel> labels;
  std::vector<float> arm_depth;
  std::vector<float> depth;  // The frame's, no-return pixels at range max.
  std::vector<float> weights;
  std::vector<Eigen::Vector3f> clutter;
  std::shared_ptr<pcl::PointCloud<pcl::PointXYZ>> cloud =
      std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>
      normal_estimation;
  pcl::PointCloud<pcl::Normal> normals;
};

FusionPerception::FusionPerception(const FusionPerceptionOptions& options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {}

FusionPerception::~FusionPerception() = default;

void FusionPerception::Reset(const planner::Scene& scene) {
  Eigen::AlignedBox3d region;
  std::optional<planner::HsvRange> color;
  if (scene.target.unknown) {
    region = scene.target.unknown->region_W;
    color = scene.target.unknown->color;
  } else if (scene.target.mesh_W.num_vertices() > 0) {
    for (const auto& v : scene.target.mesh_W.vertices) region.extend(v);
    region.min().array() -= options_.known_target_margin;
    region.max().array() += options_.known_target_margin;
    color = RangeAround(scene.target.color);
  } else {
    throw std::invalid_argument("scene '" + scene.name +
                                "' has neither a target mesh nor a region");
  }
  if (region.isEmpty() || (region.sizes().array() <= 0).any()) {
    throw std::invalid_argument("scene '" + scene.name +
                                "': the target's region has zero or "
                                "negative size");
  }
  // Build everything first, so that a throw leaves the plugin as it was.
  auto self_filter =
      std::make_unique<fusion::ArmSelfFilter>(scene.arm, options_.self_filter);
  auto segmenter =
      std::make_unique<fusion::RegionColorSegmenter>(region, color);
  auto tsdf = std::make_unique<fusion::TsdfVolume>(region, options_.tsdf);
  auto obstacles = std::make_unique<fusion::ObstacleMap>(options_.obstacles);
  auto mesher =
      std::make_unique<fusion::IncrementalMesher>(*tsdf, options_.mesher);
  auto known = std::make_unique<fusion::KnownObstacleFilter>(
      scene.obstacles, options_.known_obstacle_margin);
  arm_ = scene.arm;
  self_filter_ = std::move(self_filter);
  segmenter_ = std::move(segmenter);
  mesher_.reset();
  tsdf_ = std::move(tsdf);
  mesher_ = std::move(mesher);
  obstacles_ = std::move(obstacles);
  known_obstacles_ = std::move(known);
  last_changed_blocks_.clear();
  last_labels_.clear();
  range_min_ = scene.camera.present ? scene.camera.range_min : 0.0;
  range_max_ = scene.camera.present ? scene.camera.range_max : 0.0;
  no_return_frames_ = 0;
}

bool FusionPerception::NearFrustumFree(const fusion::PinholeCamera& cam) const {
  const double h = 0.5 * tsdf_->voxel_size();
  const double z_end = range_min_ + 2.0 * h;
  const Eigen::Vector3d origin_W =
      tsdf_->Center(0, 0, 0) - Eigen::Vector3d::Constant(h);
  const Eigen::Vector3i& dims = tsdf_->dims();
  const octomap::OcTree& tree = obstacles_->tree();
  auto free_at = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d g = (p_W - origin_W) / tsdf_->voxel_size();
    const Eigen::Vector3i i(int(std::floor(g.x())), int(std::floor(g.y())),
                            int(std::floor(g.z())));
    if ((i.array() >= 0).all() && (i.array() < dims.array()).all()) {
      const fusion::VoxelState s = tsdf_->voxel(i.x(), i.y(), i.z()).state;
      if (s != fusion::VoxelState::kOutside) {
        return s == fusion::VoxelState::kEmpty;
      }
    }
    if (known_obstacles_->Explains(p_W)) return false;
    const octomap::OcTreeNode* node = tree.search(p_W.x(), p_W.y(), p_W.z());
    return node == nullptr || !tree.isNodeOccupied(node);
  };
  const int levels = int(std::ceil(z_end / h));
  for (int l = 0; l <= levels; ++l) {
    const double z = z_end * l / levels;
    // The frustum's section at depth z, sampled at most h apart.
    const double x0 = -cam.cx / cam.fx * z,
                 x1 = (cam.width - cam.cx) / cam.fx * z;
    const double y0 = -cam.cy / cam.fy * z,
                 y1 = (cam.height - cam.cy) / cam.fy * z;
    const int nx = std::max(1, int(std::ceil((x1 - x0) / h)));
    const int ny = std::max(1, int(std::ceil((y1 - y0) / h)));
    for (int a = 0; a <= ny; ++a) {
      for (int b = 0; b <= nx; ++b) {
        const Eigen::Vector3d p_C(x0 + (x1 - x0) * b / nx,
                                  y0 + (y1 - y0) * a / ny, z);
        if (!free_at(cam.X_WC * p_C)) return false;
      }
    }
  }
  return true;
}

void FusionPerception::SetSegmenter(
    std::unique_ptr<fusion::TargetSegmenter> segmenter) {
  if (segmenter == nullptr) {
    throw std::invalid_argument("the segmenter may not be null");
  }
  segmenter_ = std::move(segmenter);
}

const planner::TriangleMesh& FusionPerception::mesh() const {
  return mesher_ ? mesher_->mesh() : empty_mesh_;
}

const std::vector<std::uint32_t>& FusionPerception::observations() const {
  return mesher_ ? mesher_->observations() : empty_observations_;
}

bool FusionPerception::uses_color() const {
  return segmenter_ != nullptr && segmenter_->needs_color();
}

bool FusionPerception::OnFrame(const SensorFrame& frame) {
  if (!tsdf_) throw std::logic_error("fusion: OnFrame before Reset");
  CheckFrame(frame, *arm_);
  // Without it the region alone would decide, and whatever else lies in
  // the region (the table under the target, a nearby obstacle) would be
  // fused as the target.
  if (frame.rgb.empty() && uses_color()) {
    throw std::invalid_argument(
        "fusion: the target is segmented by colour, but the frame has no "
        "colour image");
  }
  const fusion::PinholeCamera cam = CameraOf(frame);
  const size_t n = frame.depth.size();

  // 1. Self-filter, 2. segmentation.
  Scratch& k = *scratch_;
  self_filter_->Mask(cam, frame.depth, frame.arm, &k.arm_mask);
  const std::vector<std::uint8_t>& arm_mask = k.arm_mask;
  std::vector<std::uint8_t>& usable = k.usable;
  usable.resize(n);
  for (size_t i = 0; i < n; ++i) {
    usable[i] = !std::isnan(frame.depth[i]) && !arm_mask[i];
  }
  std::vector<std::uint8_t>& is_target = k.is_target;
  fusion::SegmenterInput in;
  in.camera = &cam;
  in.depth = &frame.depth;
  in.rgb = &frame.rgb;
  in.usable = &usable;
  segmenter_->Segment(in, &is_target);
  std::vector<PixelLabel>& labels = k.labels;
  labels.assign(n, PixelLabel::kInvalid);
  bool any_target = false;
  for (size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    labels[i] = is_target[i] ? PixelLabel::kTarget : PixelLabel::kOther;
    any_target |= is_target[i] != 0;
  }

  // Weights: the cosine of the incidence angle, from PCL's integral-image
  // normals of the organised cloud in C. Images wider than 160 pixels are
  // sampled every `stride` pixels first, which keeps the cost of a frame
  // (the integral images) that of a 160-pixel-wide one. The cloud, the
  // estimator's integral images and the normals are kept across frames.
  std::vector<float>& weights = k.weights;
  weights.clear();
  if (options_.min_incidence_weight > 0 && any_target) {
    const int stride = std::max(1, frame.width / 160);
    const int sw = frame.width / stride, sh = frame.height / stride;
    pcl::PointCloud<pcl::PointXYZ>& cloud = *k.cloud;
    if (int(cloud.width) != sw || int(cloud.height) != sh) {
      cloud = pcl::PointCloud<pcl::PointXYZ>(sw, sh);
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int sv = 0; sv < sh; ++sv) {
      for (int su = 0; su < sw; ++su) {
        const int u = su * stride, v = sv * stride;
        const size_t i = size_t(v) * frame.width + u;
        pcl::PointXYZ& p = cloud(su, sv);
        if (labels[i] == PixelLabel::kTarget) {
          const Eigen::Vector3d q = cam.BackProject(u, v, frame.depth[i]);
          p = pcl::PointXYZ(float(q.x()), float(q.y()), float(q.z()));
        } else {
          p = pcl::PointXYZ(nan, nan, nan);
        }
      }
    }
    auto& ne = k.normal_estimation;
    ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(4.0f);
    ne.setInputCloud(k.cloud);
    pcl::PointCloud<pcl::Normal>& normals = k.normals;
    ne.compute(normals);
    const float floor = float(options_.min_incidence_weight);
    weights.assign(n, floor);
    for (int v = 0; v < frame.height; ++v) {
      const int sv = std::min(v / stride, sh - 1);
      for (int u = 0; u < frame.width; ++u) {
        const size_t i = size_t(v) * frame.width + u;
        if (labels[i] != PixelLabel::kTarget) continue;
        const pcl::Normal& nn = normals(std::min(u / stride, sw - 1), sv);
        if (!std::isfinite(nn.normal_x)) continue;
        const Eigen::Vector3d ray = cam.BackProject(u, v, 1.0).normalized();
        const double c = std::abs(
            ray.dot(Eigen::Vector3d(nn.normal_x, nn.normal_y, nn.normal_z)));
        weights[i] = std::max(floor, float(c));
      }
    }
  }

  // No-return pixels (FusionPerceptionOptions::no_return_clears) clear
  // along their rays as clutter at the range's end, when the near frustum
  // is proven free and their ray misses the padded arm.
  const std::vector<float>* depth = &frame.depth;
  bool no_return = false;
  if (options_.no_return_clears && range_max_ > range_min_) {
    for (size_t i = 0; i < n && !no_return; ++i) {
      no_return = std::isnan(frame.depth[i]);
    }
    no_return = no_return && NearFrustumFree(cam);
  }
  if (no_return) {
    self_filter_->RenderArmDepth(cam, frame.arm, &k.arm_depth);
    k.depth = frame.depth;
    const float far = float(range_max_);
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(frame.depth[i]) && std::isinf(k.arm_depth[i])) {
        k.depth[i] = far;
        labels[i] = PixelLabel::kOther;
      }
    }
    depth = &k.depth;
    ++no_return_frames_;
  }
  // 3. TSDF, 4. meshing of the changed blocks.
  const std::vector<int> changed = tsdf_->Integrate(
      cam, *depth, labels, weights.empty() ? nullptr : &weights);
  if (no_return) {
    // They are not clutter for the obstacle map.
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(frame.depth[i])) labels[i] = PixelLabel::kInvalid;
    }
  }
  last_changed_blocks_ = mesher_->Update(changed);

  // 5. Clutter into the octree, but for what the known obstacles explain.
  // Images wider than 160 pixels are sampled every width/160 pixels: a
  // 640-pixel tip camera's pixels are far finer than the octree's cells.
  std::vector<Eigen::Vector3f>& clutter = k.clutter;
  clutter.clear();
  const int step = std::max(1, frame.width / 160);
  for (int v = 0; v < frame.height; v += step) {
    for (int u = 0; u < frame.width; u += step) {
      const size_t i = size_t(v) * frame.width + u;
      if (labels[i] != PixelLabel::kOther) continue;
      const Eigen::Vector3d p_W =
          frame.X_WC * cam.BackProject(u, v, frame.depth[i]);
      if (known_obstacles_->Explains(p_W)) continue;
      clutter.push_back(p_W.cast<float>());
    }
  }
  obstacles_->Insert(clutter, frame.X_WC.translation());
  last_labels_.swap(labels);  // The old labels' buffer serves the next frame.
  return !last_changed_blocks_.empty();
}

}  // namespace tendril::perception
