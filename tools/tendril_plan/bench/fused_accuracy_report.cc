// Why a fused plan's observed vertices miss the true surface: replays the
// frames of a `tendril-plan TASK --simulate WORLD --out RESULT.json` run
// (the slide-in, then the tip camera at every knot, with the same noise
// sequence), fuses them as tendril-plan does, and reports for the observed
// vertices farther than 3 mm from the true target (the issue-9 acceptance)
// against the others: the side they lie on, their observation counts, and,
// over the frames that updated their two voxels, the range, the incidence
// of the ray on the true surface, how near a silhouette the pixel lay and
// the measured depth's error. A measuring aid for docs/perception.md, not
// a test.
//
// usage: fused_accuracy_report TASK.yaml WORLD.yaml RESULT.json
//          [--tsdf-behind V] [--dump BAD.csv]
// environment: FAR_POINT=x,y,z (every update of the voxels of the observed
// vertex nearest it), STOP_KNOT=N (fuse up to knot N only), PROBE=x,y,z
// (fused vertices and voxel states round the true surface nearest it),
// VOXEL_AT=x,y,z (every frame that updated the voxel holding it).
// SLIDE_IN=D,STEP as tendril-plan's --slide-in.
// Assumes tendril-plan's defaults (0.3 m slide-in every 1 cm, default
// noise, seed 1); its inside/outside test assumes a convex target.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tendril/geometry/segment_distance.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/perception/depth_noise_model.h"
#include "tendril/perception/fused_mesh_accuracy.h"
#include "tendril/perception/fusion_perception.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril_plan/fusion_observer.h"
#include "tendril_plan/plan_runner.h"

namespace {

using namespace tendril;
using perception::fusion::PixelLabel;

struct Frame {
  perception::SensorFrame sensor;
  std::vector<float> true_depth;
  std::vector<std::uint8_t> labels;  // As fused (last_labels).
  // Per pixel: its ray starts inside the true target (the tip presses
  // into it), so the renderer saw the target's inner faces.
  std::vector<std::uint8_t> from_inside;
  double tip_clearance = 0;        // Camera origin to the true target, metres.
  bool no_return_cleared = false;  // Its NaN pixels cleared as clutter.
};

// Closest point of the true mesh, its triangle's outward normal.
struct Closest {
  double dist = 1e9;
  Eigen::Vector3d point, normal;
};

Closest Nearest(const planner::TriangleMesh& m, const Eigen::Vector3d& c,
                const Eigen::Vector3d& p) {
  Closest best;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[t[0]], &b = m.vertices[t[1]],
                          &d = m.vertices[t[2]];
    const Eigen::Vector3d q = planner::PointTriangleClosest(p, a, b, d);
    const double dist = (p - q).norm();
    if (dist < best.dist) {
      best.dist = dist;
      best.point = q;
      Eigen::Vector3d n = (b - a).cross(d - a).normalized();
      if (n.dot((a + b + d) / 3 - c) < 0) n = -n;
      best.normal = n;
    }
  }
  return best;
}

// Convex target: inside when behind every face plane (outward normals).
bool Inside(const planner::TriangleMesh& m, const Eigen::Vector3d& c,
            const Eigen::Vector3d& p) {
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[t[0]], &b = m.vertices[t[1]],
                          &d = m.vertices[t[2]];
    Eigen::Vector3d n = (b - a).cross(d - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    if (n.dot((a + b + d) / 3 - c) < 0) n = -n;
    if (n.dot(p - a) > 0) return false;
  }
  return true;
}

struct Stats {
  std::vector<double> v;
  void Add(double x) { v.push_back(x); }
  double Median() {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
  double Mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  }
  double FractionAbove(double t) const {
    int n = 0;
    for (double x : v) n += x > t;
    return v.empty() ? NAN : double(n) / v.size();
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: fused_accuracy_report TASK.yaml WORLD.yaml "
                 "RESULT.json [--tsdf-behind V] [--dump BAD.csv]\n");
    return 2;
  }
  perception::FusionPerceptionOptions fo;
  fo.no_return_clears = true;
  std::string dump;
  for (int a = 4; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--tsdf-behind")) {
      fo.tsdf.behind_voxels = std::stod(argv[a + 1]);
    } else if (!std::strcmp(argv[a], "--dump")) {
      dump = argv[a + 1];
    }
  }
  const planner::Scene task = planner::LoadScene(argv[1]);
  const planner::Scene world = planner::LoadScene(argv[2]);
  std::vector<planner::Configuration> knots;
  {
    std::ifstream in(argv[3]);
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& k : j.at("knots")) {
      planner::Configuration C;
      for (const auto& s : k.at("sections")) {
        C.push_back({s.at("length"), s.at("curvature"), s.at("phi")});
      }
      knots.push_back(C);
    }
  }
  planner::Scene render_scene = world;
  render_scene.camera = task.camera;
  perception::TipCameraRenderer renderer(render_scene);
  perception::DepthNoiseModel noise{perception::DepthNoiseOptions{}};
  perception::FusionPerception fusion(fo);
  fusion.Reset(task);
  const planner::TriangleMesh& truth = world.target.mesh_W;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d tbox;
  for (const auto& v : truth.vertices) {
    centroid += v / truth.num_vertices();
    tbox.extend(v);
  }

  // The frames as tendril-plan fuses them (plan_runner.cc's RunFused).
  std::vector<std::pair<planner::Configuration, double>> poses;
  {
    const tools::PlanRunRequest defaults;
    double step = defaults.insertion_step;
    double from = defaults.insertion_distance;
    // SLIDE_IN=D,STEP (environment): tendril-plan --slide-in D,STEP.
    if (const char* e = std::getenv("SLIDE_IN")) {
      std::sscanf(e, "%lf,%lf", &from, &step);
    }
    const double distance = tools::SlideInDistance(task, from, step);
    const int steps = int(distance / step);
    for (int k = steps; k >= 0; --k) poses.push_back({task.initial, k * step});
    // STOP_KNOT=N (environment): fuse only up to knot N.
    size_t last = knots.size() - 1;
    if (const char* e = std::getenv("STOP_KNOT")) {
      last = std::min(last, size_t(std::atoi(e)));
    }
    for (size_t k = 1; k <= last; ++k) poses.push_back({knots[k], 0.0});
  }
  std::vector<Frame> frames;
  frames.reserve(poses.size());
  std::int64_t stamp = 0;
  for (const auto& [C, ins] : poses) {
    perception::CameraFrame c = renderer.Render(C, ins);
    Frame fr;
    fr.true_depth = c.depth;
    noise.Apply(&c.depth);
    const Eigen::Isometry3d X_WC_true = c.X_WC;
    fr.sensor = tools::ToSensorFrame(std::move(c), renderer.intrinsics(),
                                     &noise, C, stamp);
    const perception::SensorFrame& f = fr.sensor;
    stamp += 33'000'000;
    {
      fr.from_inside.assign(size_t(f.width) * f.height, 0);
      const Eigen::Vector3d o = X_WC_true.translation();
      fr.tip_clearance = Nearest(truth, centroid, o).dist;
      const double tnear = 1.001 * task.arm.sections.back().radius;
      if (fr.tip_clearance < tnear) {
        for (int v = 0; v < f.height; ++v) {
          for (int u = 0; u < f.width; ++u) {
            const Eigen::Vector3d d_C((u + 0.5 - f.cx) / f.fx,
                                      (v + 0.5 - f.cy) / f.fy, 1.0);
            const Eigen::Vector3d start =
                o + tnear * (X_WC_true.linear() * d_C.normalized());
            fr.from_inside[size_t(v) * f.width + u] =
                Inside(truth, centroid, start);
          }
        }
      }
    }
    const int before_nr = fusion.no_return_frames();
    fusion.OnFrame(f);
    fr.no_return_cleared = fusion.no_return_frames() > before_nr;
    for (auto l : fusion.last_labels()) fr.labels.push_back(std::uint8_t(l));
    frames.push_back(std::move(fr));
  }
  const planner::TriangleMesh& mesh = fusion.mesh();
  const auto acc = perception::MeasureFusedMeshAccuracy(mesh, truth);
  const auto acc_live =
      perception::MeasureFusedMeshAccuracy(mesh, truth, 0.003, true);
  std::printf(
      "frames %zu (knots %zu); observed %d, %.2f %% within 3 mm; live %d, "
      "%.2f %%\n",
      frames.size(), knots.size(), acc.observed, 100 * acc.fraction(),
      acc_live.observed, 100 * acc_live.fraction());
  std::printf("true target bounds [%.3f %.3f %.3f] - [%.3f %.3f %.3f]\n",
              tbox.min().x(), tbox.min().y(), tbox.min().z(), tbox.max().x(),
              tbox.max().y(), tbox.max().z());

  const perception::fusion::TsdfVolume& tsdf = fusion.tsdf();
  const double vs = tsdf.voxel_size();
  const Eigen::Vector3d origin =
      tsdf.Center(0, 0, 0) - 0.5 * vs * Eigen::Vector3d::Ones();
  std::vector<char> live(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles) live[t[0]] = live[t[1]] = live[t[2]] = 1;
  const auto& obs = fusion.observations();

  struct VertexInfo {
    int index;
    double dist;
    bool inside;
    Eigen::Vector3i va, vb;  // Its edge's voxels.
    // Over frames that updated either voxel:
    int updates = 0;
    Stats range, cosine, silhouette_px, depth_err, sdf_err;
    int hidden_by_other = 0;  // Updates whose pixel hit another part.
    int from_inside = 0;      // Updates from rays that started inside.
  };
  std::vector<VertexInfo> info;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.visible[v]) continue;
    VertexInfo vi;
    vi.index = int(v);
    const Eigen::Vector3d& p = mesh.vertices[v];
    vi.dist = Nearest(truth, centroid, p).dist;
    vi.inside = Inside(truth, centroid, p);
    const Eigen::Vector3d g =
        (p - origin) / vs - Eigen::Vector3d::Constant(0.5);
    // The edge axis is the one whose coordinate is not an integer.
    int axis = 0;
    double best = -1;
    for (int a = 0; a < 3; ++a) {
      const double frac = std::abs(g[a] - std::round(g[a]));
      if (frac > best) best = frac, axis = a;
    }
    for (int a = 0; a < 3; ++a) {
      vi.va[a] = vi.vb[a] = int(std::lround(g[a]));
    }
    vi.va[axis] = int(std::floor(g[axis]));
    vi.vb[axis] = vi.va[axis] + 1;
    info.push_back(vi);
  }

  // Per frame, per watched voxel: did it update; with what.
  const float trunc = float(tsdf.truncation());
  const float behind = float(fo.tsdf.behind_voxels * vs);
  for (const Frame& fr : frames) {
    const perception::fusion::PinholeCamera cam =
        perception::CameraOf(fr.sensor);
    const Eigen::Isometry3d X_CW = cam.X_WC.inverse();
    for (VertexInfo& vi : info) {
      bool updated = false;
      int pix = -1;
      double z = 0;
      for (const Eigen::Vector3i& g : {vi.va, vi.vb}) {
        const Eigen::Vector3d p_C = X_CW * tsdf.Center(g.x(), g.y(), g.z());
        const int px = cam.PixelOf(p_C);
        if (px < 0) continue;
        const auto lab = PixelLabel(fr.labels[px]);
        if (lab != PixelLabel::kTarget) continue;
        const double sdf = fr.sensor.depth[px] - p_C.z();
        if (sdf < -behind || sdf > trunc) continue;
        updated = true;
        pix = px;
        z = p_C.z();
      }
      if (!updated) continue;
      ++vi.updates;
      vi.from_inside += fr.from_inside[pix];
      const double d = fr.sensor.depth[pix];
      const double dt = fr.true_depth[pix];
      vi.range.Add(d);
      vi.depth_err.Add(d - dt);
      const int u = pix % cam.width, w = pix / cam.width;
      const Eigen::Vector3d hit_W = cam.X_WC * cam.BackProject(u, w, dt);
      const Closest c = Nearest(truth, centroid, hit_W);
      const Eigen::Vector3d ray =
          (cam.X_WC.linear() * cam.BackProject(u, w, 1.0)).normalized();
      vi.cosine.Add(std::abs(ray.dot(c.normal)));
      // Does the ray hit the surface next to the vertex, or another part?
      if ((hit_W - mesh.vertices[vi.index]).norm() > 0.008) {
        ++vi.hidden_by_other;
      }
      // Pixels to the nearest silhouette (a label change or a depth jump
      // over the truncation), up to 5.
      int sil = 6;
      for (int r = 1; r <= 5 && sil > 5; ++r) {
        for (int dv = -r; dv <= r && sil > 5; ++dv) {
          for (int du = -r; du <= r; ++du) {
            if (std::max(std::abs(du), std::abs(dv)) != r) continue;
            const int uu = u + du, ww = w + dv;
            if (uu < 0 || ww < 0 || uu >= cam.width || ww >= cam.height) {
              continue;
            }
            const size_t q = size_t(ww) * cam.width + uu;
            if (fr.labels[q] != fr.labels[pix] ||
                !(std::abs(fr.true_depth[q] - dt) < trunc)) {
              sil = r;
              break;
            }
          }
        }
      }
      vi.silhouette_px.Add(sil);
      vi.sdf_err.Add(z);
    }
  }

  // --point X,Y,Z (environment FAR_POINT): every update of the voxels of
  // the observed vertex nearest to it, frame by frame.
  // Prints voxel g (its centre, which side of the true target and how far,
  // its TSDF state) after `indent`; returns its centre.
  auto describe_voxel = [&](const Eigen::Vector3i& g, const char* indent) {
    const Eigen::Vector3d c = tsdf.Center(g.x(), g.y(), g.z());
    const auto& vx = tsdf.voxel(g.x(), g.y(), g.z());
    std::printf(
        "%svoxel (%d %d %d) at (%.4f %.4f %.4f): %s the true target by %.2f "
        "mm; sdf %.3f w %.2f obs %u state %d\n",
        indent, g.x(), g.y(), g.z(), c.x(), c.y(), c.z(),
        Inside(truth, centroid, c) ? "inside" : "outside",
        Nearest(truth, centroid, c).dist * 1000, vx.sdf, vx.weight,
        vx.observations, int(vx.state));
    return c;
  };
  if (const char* env = std::getenv("FAR_POINT")) {
    Eigen::Vector3d q;
    std::sscanf(env, "%lf,%lf,%lf", &q.x(), &q.y(), &q.z());
    const VertexInfo* best = nullptr;
    for (const VertexInfo& vi : info) {
      if (!best || (mesh.vertices[vi.index] - q).norm() <
                       (mesh.vertices[best->index] - q).norm()) {
        best = &vi;
      }
    }
    const Eigen::Vector3d& p = mesh.vertices[best->index];
    std::printf("vertex %d at (%.4f %.4f %.4f), %.2f mm %s, obs %u\n",
                best->index, p.x(), p.y(), p.z(), best->dist * 1000,
                best->inside ? "inside" : "outside", obs[best->index]);
    for (const Eigen::Vector3i& g : {best->va, best->vb}) {
      const Eigen::Vector3d c = describe_voxel(g, "  ");
      for (size_t fi = 0; fi < frames.size(); ++fi) {
        const Frame& fr = frames[fi];
        const perception::fusion::PinholeCamera cam =
            perception::CameraOf(fr.sensor);
        const Eigen::Vector3d p_C = cam.X_WC.inverse() * c;
        const int px = cam.PixelOf(p_C);
        if (px < 0) continue;
        const auto lab = PixelLabel(fr.labels[px]);
        if (lab == PixelLabel::kInvalid) continue;
        const double sdf = fr.sensor.depth[px] - p_C.z();
        const bool upd =
            lab == PixelLabel::kTarget ? sdf >= -behind : sdf > trunc;
        if (!upd) continue;
        const int u = px % cam.width, w = px / cam.width;
        const double uf = cam.fx * p_C.x() / p_C.z() + cam.cx;
        const double vf = cam.fy * p_C.y() / p_C.z() + cam.cy;
        std::printf(
            "    frame %zu (%s) px (%d %d) at (%.2f %.2f) label %d z %.4f d "
            "%.4f true %.4f sdf %.2f mm; 3x3 depth:",
            fi, fi + knots.size() >= frames.size() + 1 ? "knot" : "slide", u, w,
            uf, vf, int(lab), p_C.z(), fr.sensor.depth[px], fr.true_depth[px],
            sdf * 1000);
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int uu = std::clamp(u + du, 0, cam.width - 1);
            const int ww = std::clamp(w + dv, 0, cam.height - 1);
            const size_t qq = size_t(ww) * cam.width + uu;
            std::printf(" %.4f/%d", fr.true_depth[qq], int(fr.labels[qq]));
          }
        }
        const Eigen::Vector3d hit =
            cam.X_WC * cam.BackProject(u, w, fr.true_depth[px]);
        const Eigen::Vector3d cam_W = cam.X_WC.translation();
        std::printf(
            " | cam (%.3f %.3f %.3f) %.2f mm from the target, ray from "
            "%s, hit (%.4f %.4f %.4f)\n",
            cam_W.x(), cam_W.y(), cam_W.z(), fr.tip_clearance * 1000,
            fr.from_inside[px] ? "INSIDE" : "outside", hit.x(), hit.y(),
            hit.z());
      }
    }
  }

  // PROBE=x,y,z (environment): the fused vertices within 1 cm of a point
  // and the states of the voxels round it.
  if (const char* env = std::getenv("PROBE")) {
    Eigen::Vector3d q;
    std::sscanf(env, "%lf,%lf,%lf", &q.x(), &q.y(), &q.z());
    const Closest on = Nearest(truth, centroid, q);
    std::printf(
        "probe (%.4f %.4f %.4f): %.2f mm from the true target; probing its "
        "nearest true point (%.4f %.4f %.4f)\n",
        q.x(), q.y(), q.z(), on.dist * 1000, on.point.x(), on.point.y(),
        on.point.z());
    q = on.point;
    int near = 0, near_obs = 0;
    double best = 1e9;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (!live[v]) continue;
      const double d = (mesh.vertices[v] - q).norm();
      if (d > 0.01) continue;
      ++near;
      near_obs += mesh.visible[v] != 0;
      best = std::min(best, d);
    }
    std::printf(
        "  live fused vertices within 1 cm: %d (%d observed), nearest "
        "%.2f mm\n",
        near, near_obs, best * 1000);
    const Eigen::Vector3d g = (q - origin) / vs;
    const Eigen::Vector3i c(int(g.x()), int(g.y()), int(g.z()));
    int counts[4] = {0, 0, 0, 0};
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const Eigen::Vector3i i = c + Eigen::Vector3i(dx, dy, dz);
          if ((i.array() < 0).any() ||
              (i.array() >= tsdf.dims().array()).any()) {
            continue;
          }
          ++counts[int(tsdf.voxel(i.x(), i.y(), i.z()).state)];
        }
    std::printf(
        "  voxels within 2 of it: unseen %d, empty %d, near %d, "
        "outside %d\n",
        counts[0], counts[1], counts[2], counts[3]);
  }

  // VOXEL_AT=x,y,z (environment): every frame that updated the voxel
  // holding the point, with the pixel's label and depth.
  if (const char* env = std::getenv("VOXEL_AT")) {
    Eigen::Vector3d q;
    std::sscanf(env, "%lf,%lf,%lf", &q.x(), &q.y(), &q.z());
    const Eigen::Vector3d g = (q - origin) / vs;
    const Eigen::Vector3i i(int(g.x()), int(g.y()), int(g.z()));
    const Eigen::Vector3d c = describe_voxel(i, "");
    for (size_t fi = 0; fi < frames.size(); ++fi) {
      const Frame& fr = frames[fi];
      const perception::fusion::PinholeCamera cam =
          perception::CameraOf(fr.sensor);
      const Eigen::Vector3d p_C = cam.X_WC.inverse() * c;
      const int px = cam.PixelOf(p_C);
      if (px < 0) continue;
      auto lab = PixelLabel(fr.labels[px]);
      double d = fr.sensor.depth[px];
      bool nr = false;
      if (std::isnan(d) && fr.no_return_cleared) {
        lab = PixelLabel::kOther;
        d = task.camera.range_max;
        nr = true;
      }
      if (lab == PixelLabel::kInvalid) continue;
      const double sdf = d - p_C.z();
      const bool upd =
          lab == PixelLabel::kTarget ? sdf >= -behind : sdf > trunc;
      if (!upd) continue;
      std::printf(
          "  frame %zu px %d label %s depth %.4f (true %.4f) z %.4f sdf %.1f "
          "mm\n",
          fi, px,
          nr                           ? "no-return"
          : lab == PixelLabel::kTarget ? "target"
                                       : "other",
          d, fr.true_depth[px], p_C.z(), sdf * 1000);
    }
  }

  // Summaries: bad (> 3 mm) against good.
  auto summarize = [&](const char* name, auto pred) {
    int n = 0, inside = 0, live_n = 0;
    int any_inside = 0;
    Stats obs_s, upd, range, cosine, sil, derr, other, dist;
    for (VertexInfo& vi : info) {
      if (!pred(vi)) continue;
      ++n;
      any_inside += vi.from_inside > 0;
      inside += vi.inside;
      live_n += live[vi.index];
      obs_s.Add(obs[vi.index]);
      upd.Add(vi.updates);
      dist.Add(vi.dist * 1000);
      range.Add(vi.range.Median());
      cosine.Add(vi.cosine.Mean());
      sil.Add(vi.silhouette_px.Median());
      Stats e = vi.depth_err;
      for (double& x : e.v) x = std::abs(x);
      derr.Add(e.Mean() * 1000);
      other.Add(vi.updates ? double(vi.hidden_by_other) / vi.updates : 0);
    }
    std::printf(
        "%-10s n %6d (live %6d) inside the true target %5.1f %% | dist "
        "median %.2f mm | obs median %.0f (<=2: %.1f %%) | updating frames "
        "median %.0f | range median %.3f m | |cos| incidence mean %.2f "
        "(median over vertices) | silhouette px median %.0f | |depth err| "
        "%.2f mm | updates from a hit > 8 mm away %.2f\n",
        name, n, live_n, n ? 100.0 * inside / n : 0.0, dist.Median(),
        obs_s.Median(), 100 * (1 - obs_s.FractionAbove(2)), upd.Median(),
        range.Median(), cosine.Median(), sil.Median(), derr.Median(),
        other.Median());
    std::printf("%-10s updated from inside the target: %d (%.1f %%)\n", name,
                any_inside, n ? 100.0 * any_inside / n : 0.0);
  };
  {
    int frames_in = 0, px_in = 0;
    for (const Frame& fr : frames) {
      int k = 0;
      for (size_t i = 0; i < fr.from_inside.size(); ++i) {
        k += fr.from_inside[i] && fr.labels[i] != 0;
      }
      frames_in += k > 0;
      px_in += k;
      if (k > 0) {
        std::printf(
            "  frame %td: tip %.2f mm from the true target, %d "
            "labelled pixels from inside\n",
            &fr - frames.data(), fr.tip_clearance * 1000, k);
      }
    }
    std::printf(
        "frames whose rays start inside the true target: %d of %zu (%d "
        "labelled pixels)\n",
        frames_in, frames.size(), px_in);
  }
  summarize("bad", [](const VertexInfo& v) { return v.dist > 0.003; });
  summarize("good", [](const VertexInfo& v) { return v.dist <= 0.003; });
  summarize("bad-out",
            [](const VertexInfo& v) { return v.dist > 0.003 && !v.inside; });
  summarize("bad-in",
            [](const VertexInfo& v) { return v.dist > 0.003 && v.inside; });
  // Where the bad ones lie: by height band and radial position.
  std::map<int, std::pair<int, int>> by_z;  // 1 cm bands: bad, all.
  std::map<int, std::pair<int, int>> by_obs;
  for (const VertexInfo& vi : info) {
    const Eigen::Vector3d& p = mesh.vertices[vi.index];
    auto& z = by_z[int(std::floor((p.z() - tbox.min().z()) / 0.01))];
    z.second++;
    z.first += vi.dist > 0.003;
    const int o = obs[vi.index];
    auto& b = by_obs[o <= 3    ? o
                     : o <= 6  ? 6
                     : o <= 12 ? 12
                     : o <= 25 ? 25
                               : 99];
    b.second++;
    b.first += vi.dist > 0.003;
  }
  std::printf("by height above the target's bottom (cm: bad/all):");
  for (auto& [k, c] : by_z) std::printf(" %d:%d/%d", k, c.first, c.second);
  std::printf("\nby observation count (<=: bad/all):");
  for (auto& [k, c] : by_obs) std::printf(" %d:%d/%d", k, c.first, c.second);
  std::printf("\n");
  if (!dump.empty()) {
    std::FILE* f = std::fopen(dump.c_str(), "w");
    std::fprintf(f,
                 "x,y,z,dist_mm,inside,live,obs,updates,range,cos,sil,"
                 "sdf_a,w_a,obs_a,sdf_b,w_b,obs_b\n");
    for (VertexInfo& vi : info) {
      if (vi.dist <= 0.003) continue;
      const Eigen::Vector3d& p = mesh.vertices[vi.index];
      const auto& a = tsdf.voxel(vi.va.x(), vi.va.y(), vi.va.z());
      const auto& b = tsdf.voxel(vi.vb.x(), vi.vb.y(), vi.vb.z());
      std::fprintf(f,
                   "%.4f,%.4f,%.4f,%.2f,%d,%d,%u,%d,%.3f,%.2f,%.0f,%.2f,%.1f,"
                   "%u,%.2f,%.1f,%u\n",
                   p.x(), p.y(), p.z(), vi.dist * 1000, vi.inside,
                   live[vi.index], obs[vi.index], vi.updates, vi.range.Median(),
                   vi.cosine.Mean(), vi.silhouette_px.Median(), a.sdf, a.weight,
                   a.observations, b.sdf, b.weight, b.observations);
    }
    std::fclose(f);
  }
  return 0;
}
