#include "tendril/viz/plan_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "tendril/model/io/world_export.h"
#include "tendril/model/kinematics.h"

namespace tendril::viz {
namespace {

using planner::Configuration;
using planner::TriangleMesh;

constexpr int kPanel = 520;

struct Colored {
  TriangleMesh mesh;
  cv::Vec3d bgr;  // 0..1.
  double alpha = 1.0;
};

// The arm's solid as a triangle mesh: rings along every section's backbone.
TriangleMesh ArmMesh(const planner::ArmModel& arm, const Configuration& C,
                     int only_section = -1) {
  TriangleMesh mesh;
  const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
  const int around = 14;
  for (int k = 0; k < arm.num_sections(); ++k) {
    if (only_section >= 0 && k != only_section) continue;
    const double s = C[k].length, w = arm.sections[k].radius;
    const int along =
        2 + static_cast<int>(std::ceil(C[k].curvature * s / 0.15 + s / 0.01));
    const int first = mesh.num_vertices();
    for (int j = 0; j <= along; ++j) {
      const Eigen::Isometry3d X =
          frames.X_WS[k] * planner::ArcFrame(C[k].curvature, s * j / along);
      for (int a = 0; a < around; ++a) {
        const double t = 2 * M_PI * a / around;
        mesh.vertices.push_back(
            X * Eigen::Vector3d(w * std::cos(t), w * std::sin(t), 0.0));
      }
    }
    for (int j = 0; j < along; ++j) {
      for (int a = 0; a < around; ++a) {
        const int p = first + j * around + a;
        const int q = first + j * around + (a + 1) % around;
        mesh.triangles.emplace_back(p, q, q + around);
        mesh.triangles.emplace_back(p, q + around, p + around);
      }
    }
  }
  return mesh;
}

// An orthographic camera: x right, y down in the image, depth along view.
struct View {
  Eigen::Matrix3d R_VW;  // Rows: image right, image down, into the picture.
  Eigen::Vector3d center_W;
  double pixels_per_metre = 1.0;
  cv::Point2d origin;

  Eigen::Vector3d Project(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d v = R_VW * (p_W - center_W);
    return {origin.x + pixels_per_metre * v.x(),
            origin.y + pixels_per_metre * v.y(), v.z()};
  }
};

View MakeView(double azimuth, double elevation, const Eigen::AlignedBox3d& box,
              cv::Point2d origin) {
  // Looking from direction (azimuth, elevation) toward the box centre.
  const Eigen::Vector3d from(std::cos(elevation) * std::cos(azimuth),
                             std::cos(elevation) * std::sin(azimuth),
                             std::sin(elevation));
  const Eigen::Vector3d forward = -from;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(forward.dot(up)) > 0.99) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right).normalized();
  View view;
  view.R_VW.row(0) = right.transpose();
  view.R_VW.row(1) = down.transpose();
  view.R_VW.row(2) = forward.transpose();
  view.center_W = box.center();
  double extent = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d v =
        view.R_VW *
        (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) -
         view.center_W);
    extent = std::max({extent, std::abs(v.x()), std::abs(v.y())});
  }
  view.pixels_per_metre = 0.46 * kPanel / std::max(extent, 1e-3);
  view.origin = origin;
  return view;
}

class Raster {
 public:
  Raster(cv::Mat* image, cv::Rect panel)
      : image_(image),
        panel_(panel),
        depth_(panel.height, panel.width,
               std::numeric_limits<double>::infinity()) {}

  void Fill(const View& view, const Colored& item, double dmin, double dmax) {
    const Eigen::Vector3d light =
        (view.R_VW.transpose() * Eigen::Vector3d(-0.3, -0.6, -1.0))
            .normalized();
    for (const Eigen::Vector3i& t : item.mesh.triangles) {
      const Eigen::Vector3d& a = item.mesh.vertices[t[0]];
      const Eigen::Vector3d& b = item.mesh.vertices[t[1]];
      const Eigen::Vector3d& c = item.mesh.vertices[t[2]];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-15) continue;
      const double lambert = std::abs(n.normalized().dot(light));
      Triangle(view.Project(a), view.Project(b), view.Project(c),
               item.bgr * (0.3 + 0.7 * lambert), item.alpha, dmin, dmax);
    }
  }

 private:
  void Triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                const Eigen::Vector3d& p2, const cv::Vec3d& shade, double alpha,
                double dmin, double dmax) {
    const double x0 = std::floor(std::min({p0.x(), p1.x(), p2.x()}));
    const double x1 = std::ceil(std::max({p0.x(), p1.x(), p2.x()}));
    const double y0 = std::floor(std::min({p0.y(), p1.y(), p2.y()}));
    const double y1 = std::ceil(std::max({p0.y(), p1.y(), p2.y()}));
    const double area = (p1.x() - p0.x()) * (p2.y() - p0.y()) -
                        (p2.x() - p0.x()) * (p1.y() - p0.y());
    if (std::abs(area) < 1e-12) return;
    for (int y = std::max<int>(y0, 0);
         y <= std::min<int>(y1, panel_.height - 1); ++y) {
      for (int x = std::max<int>(x0, 0);
           x <= std::min<int>(x1, panel_.width - 1); ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 =
            ((p1.x() - px) * (p2.y() - py) - (p2.x() - px) * (p1.y() - py)) /
            area;
        const double w1 =
            ((p2.x() - px) * (p0.y() - py) - (p0.x() - px) * (p2.y() - py)) /
            area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * p0.z() + w1 * p1.z() + w2 * p2.z();
        double& zb = depth_(y, x);
        if (z >= zb) continue;
        if (alpha >= 1.0) zb = z;
        // Nearer is brighter: depth cueing for the 3-D reading.
        const double cue =
            1.0 - 0.45 * std::clamp((z - dmin) / (dmax - dmin), 0.0, 1.0);
        cv::Vec3b& px_bgr = image_->at<cv::Vec3b>(panel_.y + y, panel_.x + x);
        for (int ch = 0; ch < 3; ++ch) {
          const double v = 255.0 * std::clamp(shade[ch] * cue, 0.0, 1.0);
          px_bgr[ch] =
              cv::saturate_cast<uchar>(alpha * v + (1 - alpha) * px_bgr[ch]);
        }
      }
    }
  }

  cv::Mat* image_;
  cv::Rect panel_;
  cv::Mat_<double> depth_;
};

// The final grasp, a colour per section.
void AddFinalArm(const planner::ArmModel& arm, const planner::PlanResult& r,
                 std::vector<Colored>* items) {
  if (r.knots.empty()) return;
  const cv::Vec3d section_colors[] = {
      {0.2, 0.6, 0.1}, {0.7, 0.6, 0.1}, {0.8, 0.3, 0.5}, {0.1, 0.7, 0.9}};
  for (int k = 0; k < arm.num_sections(); ++k) {
    items->push_back(
        {ArmMesh(arm, r.knots.back().C, k), section_colors[k % 4]});
  }
}

Eigen::AlignedBox3d BoundsOf(const std::vector<Colored>& items) {
  Eigen::AlignedBox3d box;
  for (const Colored& item : items) {
    for (const auto& v : item.mesh.vertices) box.extend(v);
  }
  box.extend(box.min() - Eigen::Vector3d::Constant(0.02));
  box.extend(box.max() + Eigen::Vector3d::Constant(0.02));
  return box;
}

// Draws one panel: the items z-buffered (opaque first), the obstacles as
// outline edges, the contacts as dots, and the title.
void DrawPanel(cv::Mat* image, const cv::Rect& panel, const View& view,
               const Eigen::AlignedBox3d& box,
               const std::vector<Colored>& items,
               const std::vector<planner::Obstacle>& obstacles,
               const std::vector<planner::Contact>& contacts,
               const char* title) {
  Raster raster(image, panel);
  double dmin = INFINITY, dmax = -INFINITY;
  for (int corner = 0; corner < 8; ++corner) {
    const double d =
        view.Project(box.corner(
                         static_cast<Eigen::AlignedBox3d::CornerType>(corner)))
            .z();
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  // Opaque first so that translucent arms blend over them.
  for (const Colored& item : items) {
    if (item.alpha >= 1.0) raster.Fill(view, item, dmin, dmax);
  }
  for (const Colored& item : items) {
    if (item.alpha < 1.0) raster.Fill(view, item, dmin, dmax);
  }
  // Obstacles as their outline edges (no triangle diagonals), so they never
  // hide the grasp; drawn into this panel only.
  cv::Mat roi = (*image)(panel);
  for (const planner::Obstacle& obstacle : obstacles) {
    const TriangleMesh m = planner::ObstacleMesh(obstacle);
    for (const Eigen::Vector3i& t : m.triangles) {
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3d& a = m.vertices[t[e]];
        const Eigen::Vector3d& b = m.vertices[t[(e + 1) % 3]];
        // An edge is an outline edge unless it splits a planar quad: skip
        // edges not parallel to a box axis (box diagonals).
        if (obstacle.shape == planner::Obstacle::Shape::kBox) {
          const Eigen::Vector3d d_O =
              obstacle.X_WO.linear().transpose() * (b - a).normalized();
          if (d_O.cwiseAbs().maxCoeff() < 0.999) continue;
        }
        const Eigen::Vector3d pa = view.Project(a);
        const Eigen::Vector3d pb = view.Project(b);
        cv::line(roi, cv::Point2d(pa.x(), pa.y()), cv::Point2d(pb.x(), pb.y()),
                 cv::Scalar(150, 120, 90), 1, cv::LINE_AA);
      }
    }
  }
  for (const planner::Contact& c : contacts) {
    const Eigen::Vector3d p = view.Project(c.point_W);
    cv::circle(*image, cv::Point2d(panel.x + p.x(), p.y()), 4,
               cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
  }
  cv::putText(*image, title, cv::Point(panel.x + 10, 22),
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 40), 1,
              cv::LINE_AA);
}

// A perceived mesh split by what was observed: a triangle is observed
// when its three vertices are (the planner's contact rule); observed ones
// in the target's colour, unseen ones in light blue.
std::vector<Colored> SplitByObserved(const TriangleMesh& mesh_W) {
  Colored observed{TriangleMesh(), {0.25, 0.35, 0.85}};  // Target colour.
  Colored unseen{TriangleMesh(), {0.85, 0.6, 0.35}};     // Light blue.
  observed.mesh.vertices = unseen.mesh.vertices = mesh_W.vertices;
  for (const Eigen::Vector3i& t : mesh_W.triangles) {
    const bool seen = mesh_W.visible.size() == mesh_W.vertices.size() &&
                      mesh_W.visible[t[0]] && mesh_W.visible[t[1]] &&
                      mesh_W.visible[t[2]];
    (seen ? observed : unseen).mesh.triangles.push_back(t);
  }
  return {observed, unseen};
}

void WriteCaptioned(cv::Mat* image, const std::string& name,
                    const planner::PlanResult& result,
                    const std::string& path) {
  char caption[256];
  std::snprintf(caption, sizeof(caption),
                "%s: %s, %d knots, path %.3f m, epsilon %.4f, %zu contacts",
                name.c_str(), planner::PlanStatusName(result.status),
                result.metrics.knots, result.metrics.path_length_m,
                result.metrics.epsilon, result.contacts.size());
  cv::putText(*image, caption, cv::Point(10, kPanel + 28),
              cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  if (!cv::imwrite(path, *image)) {
    throw std::runtime_error(path + ": cannot write the PNG");
  }
}

}  // namespace

void WritePlanImage(const planner::Scene& scene,
                    const planner::PlanResult& result,
                    const std::string& path) {
  cv::Mat image(kPanel + 40, 2 * kPanel, CV_8UC3, cv::Scalar(250, 250, 250));
  // A task scene's target is the mesh perception fused: what it observed
  // and what it has not seen yet (solid for the planner) tell apart.
  const bool perceived = scene.target.unknown.has_value();
  std::vector<Colored> items;
  if (perceived) {
    items = SplitByObserved(scene.target.mesh_W);
  } else {
    items.push_back({scene.target.mesh_W, {0.25, 0.35, 0.85}});  // Red-brown.
  }

  const std::vector<planner::PlannedKnot>& knots = result.knots;
  if (!knots.empty()) {
    items.push_back(
        {ArmMesh(scene.arm, knots.front().C), {0.6, 0.6, 0.6}, 0.6});
    const int shown = std::min<int>(4, std::max<int>(0, knots.size() - 2));
    for (int s = 1; s <= shown; ++s) {
      const size_t k = s * (knots.size() - 1) / (shown + 1);
      items.push_back({ArmMesh(scene.arm, knots[k].C), {0.7, 0.55, 0.3}, 0.3});
    }
    AddFinalArm(scene.arm, result, &items);
  }
  const Eigen::AlignedBox3d box = BoundsOf(items);
  const char* titles[] = {
      perceived ? "from above: observed (red), unseen (blue)" : "from above",
      "from the open front"};
  const View views[] = {
      MakeView(-M_PI / 2, M_PI / 2 - 1e-3, box, {kPanel / 2.0, kPanel / 2.0}),
      MakeView(-M_PI / 2 - 0.6, 0.55, box, {kPanel / 2.0, kPanel / 2.0})};
  for (int v = 0; v < 2; ++v) {
    DrawPanel(&image, cv::Rect(v * kPanel, 0, kPanel, kPanel), views[v], box,
              items, scene.obstacles, result.contacts, titles[v]);
  }
  WriteCaptioned(&image, scene.name, result, path);
}

void WriteFusedPlanImage(const planner::Scene& world,
                         const planner::TriangleMesh& fused_W,
                         const planner::PlanResult& result,
                         const std::string& path) {
  cv::Mat image(kPanel + 40, 2 * kPanel, CV_8UC3, cv::Scalar(250, 250, 250));
  std::vector<Colored> left = SplitByObserved(fused_W);
  std::vector<Colored> right = {{world.target.mesh_W, {0.25, 0.35, 0.85}}};
  AddFinalArm(world.arm, result, &left);
  AddFinalArm(world.arm, result, &right);
  std::vector<Colored> all = left;
  all.insert(all.end(), right.begin(), right.end());
  const Eigen::AlignedBox3d box = BoundsOf(all);
  const View view =
      MakeView(-M_PI / 2 - 0.6, 0.55, box, {kPanel / 2.0, kPanel / 2.0});
  DrawPanel(&image, cv::Rect(0, 0, kPanel, kPanel), view, box, left,
            world.obstacles, result.contacts,
            "fused: observed (red), unseen (blue)");
  DrawPanel(&image, cv::Rect(kPanel, 0, kPanel, kPanel), view, box, right,
            world.obstacles, result.contacts, "true world");
  WriteCaptioned(&image, world.name, result, path);
}

}  // namespace tendril::viz
