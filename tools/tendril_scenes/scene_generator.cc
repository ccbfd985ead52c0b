#include "tendril_scenes/scene_generator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/geometry/segment_distance.h"
#include "tendril/model/io/mesh_loader.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril_scenes/mesh_shapes.h"

namespace tendril::tools::scenes {
namespace {

using planner::TriangleMesh;
namespace fs = std::filesystem;

constexpr double kWall = 0.02;  // Wall and roof thickness.

// One arm of the generator: radii shrink toward the tip, s_max = 2.5 s_min,
// κ_max · w ≈ 0.35 (teapot_u's 4-section arm is the middle one).
struct ArmSpec {
  std::vector<double> radius, s_min, kappa_max;
  double s_max(int i) const { return std::round(2.5e6 * s_min[i]) / 1e6; }
  int n() const { return static_cast<int>(radius.size()); }
  double reach() const {
    double r = 0.0;
    for (int i = 0; i < n(); ++i) r += s_max(i);
    return r;
  }
  double contracted() const {
    double r = 0.0;
    for (double s : s_min) r += s;
    return r;
  }
};

ArmSpec MakeArm(int sections) {
  switch (sections) {
    case 3:
      return {{0.020, 0.016, 0.012}, {0.110, 0.100, 0.090}, {17.5, 22.0, 29.0}};
    case 5:
      return {{0.020, 0.017, 0.014, 0.012, 0.010},
              {0.090, 0.080, 0.070, 0.065, 0.060},
              {17.5, 20.0, 25.0, 29.0, 35.0}};
    default:
      return {{0.020, 0.017, 0.014, 0.011},
              {0.100, 0.090, 0.080, 0.070},
              {17.5, 20.0, 25.0, 32.0}};
  }
}

// The Debian assimp-testmodels solids (paths under the data path).
struct Asset {
  const char* object;
  const char* path;
  int mesh_index;  // 0: whole file.
};
constexpr Asset kAssets[] = {
    {"sphere", "Collada/sphere.dae", 0},
    {"wuson", "STL/Wuson.stl", 0},
    {"teapot", "Collada/teapot_instancenodes.DAE", 1},
    {"duck", "Collada/duck.dae", 0},
};
constexpr const char* kGenerated[] = {"box", "cylinder", "bottle", "ellipsoid",
                                      "polyhedron"};
constexpr int kNumObjects = 9;

// A box or a vertical-axis cylinder in the local frame L (the scene before
// its random yaw), and its gap to the arm.
struct Block {
  std::string name;
  bool cylinder = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // Box full extents.
  double radius = 0.0, length = 0.0;               // Cylinder.
};

Block BoxFromBounds(const std::string& name, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) {
  Block b;
  b.name = name;
  b.center = 0.5 * (lo + hi);
  b.size = hi - lo;
  return b;
}

// The straight C0 in L: along +y at (x, ·, h) from y_b.
struct ArmLine {
  double x = 0.0, h = 0.0, y_b = 0.0;
  std::vector<double> y0, y1, w;
  Eigen::Vector3d P(int i, bool end) const {
    return {x, end ? y1[i] : y0[i], h};
  }
  double y_tip() const { return y1.back(); }
};

ArmLine MakeLine(const ArmSpec& arm, double x, double h, double y_b) {
  ArmLine a;
  a.x = x;
  a.h = h;
  a.y_b = y_b;
  double y = y_b;
  for (int i = 0; i < arm.n(); ++i) {
    a.y0.push_back(y);
    y += arm.s_min[i];
    a.y1.push_back(y);
    a.w.push_back(arm.radius[i]);
  }
  return a;
}

double BlockArmGap(const Block& b, const ArmLine& a) {
  double best = 1e9;
  for (size_t i = 0; i < a.w.size(); ++i) {
    const Eigen::Vector3d p0 = a.P(i, false) - b.center;
    const Eigen::Vector3d p1 = a.P(i, true) - b.center;
    const double d =
        b.cylinder
            ? planner::SegmentCylinderClosest(p0, p1, b.radius, 0.5 * b.length)
                  .distance
            : planner::SegmentBoxClosest(p0, p1, 0.5 * b.size).distance;
    best = std::min(best, d - a.w[i]);
  }
  return best;
}

// Triangles of the target near the arm's plane, with bounding balls.
struct NearTriangles {
  std::vector<Eigen::Vector3d> a, b, c, m;
  std::vector<double> r;
  NearTriangles(const TriangleMesh& mesh, double h, double band) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d& p = mesh.vertices[t[0]];
      const Eigen::Vector3d& q = mesh.vertices[t[1]];
      const Eigen::Vector3d& s = mesh.vertices[t[2]];
      const double zlo = std::min({p.z(), q.z(), s.z()});
      const double zhi = std::max({p.z(), q.z(), s.z()});
      if (zlo > h + band || zhi < h - band) continue;
      a.push_back(p);
      b.push_back(q);
      c.push_back(s);
      const Eigen::Vector3d ctr = (p + q + s) / 3.0;
      m.push_back(ctr);
      r.push_back(
          std::max({(p - ctr).norm(), (q - ctr).norm(), (s - ctr).norm()}));
    }
  }
};

double PointSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& s0,
                    const Eigen::Vector3d& s1) {
  const Eigen::Vector3d d = s1 - s0;
  const double t = std::clamp((p - s0).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (s0 + t * d - p).norm();
}

// The arm solid's gap to the triangles (capped at `cap`).
double TargetGap(const std::vector<const NearTriangles*>& meshes,
                 const ArmLine& a, double cap) {
  double best = cap;
  for (const NearTriangles* t : meshes) {
    for (size_t i = 0; i < a.w.size(); ++i) {
      const Eigen::Vector3d s0 = a.P(i, false), s1 = a.P(i, true);
      for (size_t k = 0; k < t->a.size(); ++k) {
        if (PointSegment(t->m[k], s0, s1) - t->r[k] - a.w[i] >= best) continue;
        const double d =
            planner::SegmentTriangleClosest(s0, s1, t->a[k], t->b[k], t->c[k])
                .distance;
        best = std::min(best, d - a.w[i]);
      }
    }
  }
  return best;
}

Eigen::Matrix3d RandomRotation(std::mt19937_64* rng) {
  // A uniform quaternion from four Box–Muller normals.
  double g[4];
  for (int k = 0; k < 4; k += 2) {
    const double u1 = std::max(Uniform01(rng), 1e-300);
    const double u2 = Uniform01(rng);
    const double r = std::sqrt(-2.0 * std::log(u1));
    g[k] = r * std::cos(2.0 * M_PI * u2);
    g[k + 1] = r * std::sin(2.0 * M_PI * u2);
  }
  Eigen::Quaterniond q(g[0], g[1], g[2], g[3]);
  q.normalize();
  return q.toRotationMatrix();
}

void Transform(TriangleMesh* m, const Eigen::Matrix3d& R,
               const Eigen::Vector3d& t, double s) {
  for (Eigen::Vector3d& v : m->vertices) v = s * (R * v) + t;
}

Eigen::AlignedBox3d Bounds(const TriangleMesh& m) {
  Eigen::AlignedBox3d box;
  box.setEmpty();
  for (const auto& v : m.vertices) box.extend(v);
  return box;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": cannot write the file");
}

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + ShortestDouble(v.x()) + ", " + ShortestDouble(v.y()) + ", " +
         ShortestDouble(v.z()) + "]";
}

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The source meshes of the objects, loaded once per GenerateScenes call.
class ObjectLibrary {
 public:
  const TriangleMesh& Asset(int k) {
    auto it = cache_.find(k);
    if (it != cache_.end()) return it->second;
    planner::MeshRequest req;
    req.path = kAssets[k].path;
    if (kAssets[k].mesh_index > 0) req.mesh_index = kAssets[k].mesh_index;
    try {
      return cache_.emplace(k, planner::LoadMesh(req)).first->second;
    } catch (const std::exception& e) {
      throw std::runtime_error(
          std::string("tendril-scenes needs the assimp-testmodels solids: ") +
          e.what());
    }
  }

 private:
  std::map<int, TriangleMesh> cache_;
};

// The coarse and fine meshes of object `kind` in canonical size (about 1).
void MakeObject(int kind, std::mt19937_64* rng, ObjectLibrary* lib,
                TriangleMesh* coarse, TriangleMesh* fine, std::string* name) {
  constexpr int kFine = 10000;
  if (kind >= 5) {
    const int a = kind - 5;
    *name = kAssets[a].object;
    *coarse = lib->Asset(a);
    *fine = SubdivideToAtLeast(*coarse, kFine);
    return;
  }
  *name = kGenerated[kind];
  switch (kind) {
    case 0: {
      const Eigen::Vector3d size(1.0, UniformIn(rng, 0.4, 1.0),
                                 UniformIn(rng, 0.3, 1.0));
      *coarse = MakeBox(size);
      *fine = SubdivideToAtLeast(*coarse, kFine);
      return;
    }
    case 1: {
      const double len = UniformIn(rng, 0.6, 2.0);
      *coarse = MakeCylinder(0.5, len, 12, 1);
      *fine = MakeCylinder(0.5, len, 180, 28);
      return;
    }
    case 2: {
      const double height = UniformIn(rng, 2.0, 3.2);
      *coarse = MakeBottle(0.5, height, 12, 8);
      *fine = MakeBottle(0.5, height, 128, 48);
      return;
    }
    case 3: {
      const Eigen::Vector3d r(0.5, UniformIn(rng, 0.3, 0.5),
                              UniformIn(rng, 0.25, 0.5));
      *coarse = MakeEllipsoid(r, 12, 6);
      *fine = MakeEllipsoid(r, 120, 60);
      return;
    }
    default: {
      const Eigen::Vector3d r(0.5, UniformIn(rng, 0.3, 0.5),
                              UniformIn(rng, 0.3, 0.5));
      *coarse = MakeConvexPolyhedron(r, 8 + UniformIndex(rng, 23), rng);
      *fine = SubdivideToAtLeast(*coarse, kFine);
      return;
    }
  }
}

// Everything one candidate draws, in L.
struct Candidate {
  ArmSpec arm;
  ClutterFamily family = ClutterFamily::kTable;
  std::string object;
  TriangleMesh coarse, fine;
  ArmLine line;
  double girth = 0.0, target_gap = 0.0, yaw = 0.0;
  std::vector<Block> blocks;
  std::string slot;
  double slot_gap = 0.0;
  std::vector<std::string> passage;
  double passage_min = 0.0;
};

// Draws one candidate; false when the draw cannot hold the design rules.
// The arm is placed against the coarse mesh, the fine one, or both (pairs).
enum class Placement { kCoarse, kFine, kBoth };

bool Draw(std::mt19937_64* rng, ClutterFamily family, int sections,
          Placement placement, ObjectLibrary* lib, Candidate* c,
          std::string* why) {
  c->arm = MakeArm(sections);
  c->family = family;
  const ArmSpec& arm = c->arm;
  const double w1 = arm.radius[0], wn = arm.radius.back();
  const int kind = UniformIndex(rng, kNumObjects);
  MakeObject(kind, rng, lib, &c->coarse, &c->fine, &c->object);

  // Canonical size: centred, longest side 1, randomly turned, on z = 0.
  {
    const Eigen::AlignedBox3d b = Bounds(c->coarse);
    const double s = 1.0 / b.sizes().maxCoeff();
    const Eigen::Vector3d t = -s * b.center();
    Transform(&c->coarse, Eigen::Matrix3d::Identity(), t, s);
    Transform(&c->fine, Eigen::Matrix3d::Identity(), t, s);
    const Eigen::Matrix3d R = RandomRotation(rng);
    Transform(&c->coarse, R, Eigen::Vector3d::Zero(), 1.0);
    Transform(&c->fine, R, Eigen::Vector3d::Zero(), 1.0);
    Eigen::AlignedBox3d u = Bounds(c->coarse);
    u.extend(Bounds(c->fine));
    const Eigen::Vector3d shift(-u.center().x(), -u.center().y(), -u.min().z());
    Transform(&c->coarse, Eigen::Matrix3d::Identity(), shift, 1.0);
    Transform(&c->fine, Eigen::Matrix3d::Identity(), shift, 1.0);
  }
  const double H0 =
      std::max(Bounds(c->coarse).max().z(), Bounds(c->fine).max().z());

  // Girth 0.22–0.76 of the reach (the fine mesh's may be a few % larger).
  const double girth = UniformIn(rng, 0.22, 0.76) * arm.reach();
  auto scale_at = [&](double f) {
    const Slice s = SliceAt(c->coarse, f * H0);
    return s.girth > 0.0 ? girth / s.girth : 0.0;
  };
  double f = UniformIn(rng, 0.2, 0.6);
  if (family == ClutterFamily::kTable) {
    // The arm 3–40 mm above the table: solve h = s(f) f H0 for f.
    const double h_want = w1 + UniformIn(rng, 0.003, 0.040);
    for (int it = 0; it < 8; ++it) {
      const double s = scale_at(f);
      if (s <= 0.0) break;
      f = std::clamp(h_want / (s * H0), 0.03, 0.9);
    }
  }
  const double scale = scale_at(f);
  if (scale <= 0.0) {
    *why = "the arm's plane misses the object";
    return false;
  }
  Transform(&c->coarse, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
            scale);
  Transform(&c->fine, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
            scale);
  const double h = scale * f * H0;
  const double H = scale * H0;
  c->girth = girth;
  if (h - w1 < 0.003 || (family == ClutterFamily::kTable && h - w1 > 0.040)) {
    *why = "the arm's height leaves no 3-40 mm above the table";
    return false;
  }
  Eigen::AlignedBox3d ob = Bounds(c->coarse);
  ob.extend(Bounds(c->fine));
  const double ox0 = ob.min().x(), ox1 = ob.max().x();
  const double oy0 = ob.min().y(), oy1 = ob.max().y();
  const Slice slice = SliceAt(c->coarse, h);
  const double pass = 2.0 * w1;  // Room for the base section to pass.
  auto gap = [rng](double hi = 0.040) { return UniformIn(rng, 0.003, hi); };

  // The base: in front of the object (bin: in front of its low front wall),
  // and from there set back by up to as far as leaves the tip, which probes
  // and carries the camera, just past the object's far half (teapot_u's
  // start: the paper's stick beside the object, probing with its tip). So
  // the object lies anywhere from beside the base section to beside the tip.
  const double L0 = arm.contracted();
  const double y_tip_min =
      0.5 * (slice.y_min + slice.y_max) + 0.25 * (slice.y_max - slice.y_min);
  double y_front_inner = 0.0, y_b = 0.0;
  if (family == ClutterFamily::kBin) {
    y_front_inner = oy0 - pass - gap();
    y_b = y_front_inner - kWall - UniformIn(rng, 0.005, 0.03);
  } else {
    y_b = oy0 - UniformIn(rng, 0.0, 0.04);
  }
  const double y_b_back = std::min(y_b, y_tip_min - L0);
  y_b = UniformIn(rng, y_b_back, y_b);
  if (y_b + L0 < y_tip_min) {
    *why = "C0 does not reach past the object's middle";
    return false;
  }

  // The arm's lateral place: gap to the target 4–20 mm, from outside in.
  const NearTriangles nc(c->coarse, h, 0.08), nf(c->fine, h, 0.08);
  std::vector<const NearTriangles*> near;
  if (placement != Placement::kFine) near.push_back(&nc);
  if (placement != Placement::kCoarse) near.push_back(&nf);
  const double want = UniformIn(rng, 0.004, 0.020);
  double x_out = ox1 + w1 + 0.06, x_in = x_out;
  const double x_stop = 0.5 * (slice.x_min + slice.x_max);
  while (true) {
    x_in -= 0.003;
    if (x_in < x_stop) {
      *why = "no lateral place found";
      return false;
    }
    if (TargetGap(near, MakeLine(arm, x_in, h, y_b), 1.0) < want) break;
    x_out = x_in;
  }
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (x_in + x_out);
    (TargetGap(near, MakeLine(arm, mid, h, y_b), 1.0) < want ? x_in : x_out) =
        mid;
  }
  c->line = MakeLine(arm, x_out, h, y_b);
  c->target_gap = TargetGap(near, c->line, 1.0);
  const ArmLine& a = c->line;
  const double xa = a.x, yt = a.y_tip();

  // Clutter, in L.
  std::vector<Block>& blocks = c->blocks;
  c->passage_min = pass + 0.003;
  const double top = std::max(H, h + w1);
  const double x_right = xa + w1 + gap();  // Slot wall's inner face.
  const double x_left = ox0 - pass - gap();
  const double y_back = std::max(oy1 + pass + gap(), yt + wn + gap());
  const double y_lo = y_b - 0.06, y_hi = std::max(oy1, yt) + 0.12;
  const double x_lo = std::min(ox0, xa) - 0.20, x_hi = xa + 0.20;
  blocks.push_back(BoxFromBounds("table", {x_lo, y_lo, -0.04},
                                 {x_hi, std::max(y_hi, y_back + 0.1), 0.0}));
  auto right_wall = [&](double y0, double y1, double z1) {
    blocks.push_back(BoxFromBounds("wall_right", {x_right, y0, 0.0},
                                   {x_right + kWall, y1, z1}));
    c->slot = "wall_right";
  };
  auto left_wall = [&](double y0, double y1, double z1) {
    blocks.push_back(BoxFromBounds("wall_left", {x_left - kWall, y0, 0.0},
                                   {x_left, y1, z1}));
    c->passage.push_back("wall_left");
  };
  auto back_wall = [&](double x0, double x1, double z1) {
    blocks.push_back(BoxFromBounds("back_wall", {x0, y_back, 0.0},
                                   {x1, y_back + kWall, z1}));
    c->passage.push_back("back_wall");
  };
  const double wall_h = top + UniformIn(rng, 0.02, 0.08);
  switch (family) {
    case ClutterFamily::kTable:
      c->slot = "table";
      break;
    case ClutterFamily::kCorner:
      right_wall(y_b - 0.02, y_back + kWall, wall_h);
      back_wall(x_lo + 0.05, x_right + kWall, wall_h);
      break;
    case ClutterFamily::kUChannel:
    case ClutterFamily::kShelfNiche: {
      double z1 = wall_h;
      if (family == ClutterFamily::kShelfNiche) {
        z1 = top + gap();
        blocks.push_back(
            BoxFromBounds("roof", {x_left - kWall, y_b - 0.02, z1},
                          {x_right + kWall, y_back + kWall, z1 + kWall}));
      }
      right_wall(y_b - 0.02, y_back, z1);
      left_wall(oy0 - 0.05, y_back, z1);
      back_wall(x_left - kWall, x_right + kWall, z1);
      break;
    }
    case ClutterFamily::kBin: {
      const double z_front = h - w1 - gap();
      if (z_front < 0.008) {
        *why = "the arm runs too low for a bin's front wall";
        return false;
      }
      const double z1 = std::max(UniformIn(rng, 0.5, 1.0) * H, h + w1 + 0.01);
      blocks.push_back(BoxFromBounds(
          "wall_front", {x_left - kWall, y_front_inner - kWall, 0.0},
          {x_right + kWall, y_front_inner, z_front}));
      right_wall(y_front_inner - kWall, y_back, z1);
      left_wall(y_front_inner - kWall, y_back, z1);
      back_wall(x_left - kWall, x_right + kWall, z1);
      break;
    }
    case ClutterFamily::kPosts: {
      const int posts = 2 + UniformIndex(rng, 2);
      const double hp = top + 0.06;
      auto post = [&](const std::string& name, double x, double y, double r) {
        Block b;
        b.name = name;
        b.cylinder = true;
        b.radius = r;
        b.length = hp;
        b.center = {x, y, 0.5 * hp};
        blocks.push_back(b);
      };
      // Beside the arm: 3–30 mm from the widest section near it.
      const double r1 = UniformIn(rng, 0.012, 0.035);
      const double yp = std::clamp(0.5 * (oy0 + oy1), y_b + 0.03, yt - 0.03);
      double wmax = 0.0;
      for (int i = 0; i < arm.n(); ++i) {
        if (a.y1[i] > yp - r1 - 0.05 && a.y0[i] < yp + r1 + 0.05) {
          wmax = std::max(wmax, a.w[i]);
        }
      }
      post("post_1", xa + wmax + gap(0.030) + r1, yp, r1);
      c->slot = "post_1";
      const double r2 = UniformIn(rng, 0.012, 0.035);
      post("post_2", x_left - r2,
           0.5 * (oy0 + oy1) + UniformIn(rng, -0.3, 0.3) * (oy1 - oy0), r2);
      c->passage.push_back("post_2");
      if (posts == 3) {
        const double r3 = UniformIn(rng, 0.012, 0.035);
        post("post_3",
             0.5 * (ox0 + ox1) + UniformIn(rng, -0.3, 0.3) * (ox1 - ox0),
             y_back + r3, r3);
        c->passage.push_back("post_3");
      }
      break;
    }
    case ClutterFamily::kRandomBoxes: {
      auto size = [&]() {
        return Eigen::Vector3d(UniformIn(rng, 0.03, 0.10),
                               UniformIn(rng, 0.04, 0.15),
                               UniformIn(rng, h + w1 + 0.01, top + 0.05));
      };
      // The slot box beside the arm, then 2–5 more round the target.
      Eigen::Vector3d s = size();
      double yc = UniformIn(rng, y_b + 0.5 * s.y(), yt - 0.5 * s.y());
      blocks.push_back(
          BoxFromBounds("box_1", {x_right, yc - 0.5 * s.y(), 0.0},
                        {x_right + s.x(), yc + 0.5 * s.y(), s.z()}));
      c->slot = "box_1";
      const int more = 2 + UniformIndex(rng, 4);
      for (int k = 0; k < more; ++k) {
        s = size();
        const std::string name = "box_" + std::to_string(k + 2);
        const int side = UniformIndex(rng, 3);
        Eigen::Vector3d lo, hi;
        if (side == 0) {  // Beside the target, away from the arm.
          const double x1 = ox0 - pass - gap();
          yc = UniformIn(rng, oy0, oy1);
          lo = {x1 - s.x(), yc - 0.5 * s.y(), 0.0};
          hi = {x1, yc + 0.5 * s.y(), s.z()};
        } else if (side == 1) {  // Behind target and tip.
          const double y0 = std::max(oy1 + pass, yt + wn) + gap();
          const double xc = UniformIn(rng, ox0, xa);
          lo = {xc - 0.5 * s.x(), y0, 0.0};
          hi = {xc + 0.5 * s.x(), y0 + s.y(), s.z()};
        } else {  // In front of the target, clear of the arm's side.
          const double y1 = oy0 - pass - gap();
          const double x1 = std::min(xa - w1 - gap(), ox1);
          lo = {x1 - s.x(), y1 - s.y(), 0.0};
          hi = {x1, y1, s.z()};
        }
        blocks.push_back(BoxFromBounds(name, lo, hi));
        c->passage.push_back(name);
      }
      break;
    }
  }
  for (const Block& b : blocks) {
    if (b.name == c->slot) c->slot_gap = BlockArmGap(b, a);
    if (BlockArmGap(b, a) < 0.003) {
      *why = b.name + " comes within 3 mm of C0";
      return false;
    }
  }
  if (c->slot_gap < 0.003 || c->slot_gap > 0.040) {
    *why = "the slot gap is outside 3-40 mm";
    return false;
  }
  c->yaw = UniformIn(rng, -M_PI, M_PI);
  return true;
}

// What SceneYaml writes: a plain scene, a world scene (colours added) or a
// task scene (the target unknown: region and colour range).
struct YamlKind {
  enum { kPlain, kWorld, kTask } kind = kPlain;
  Eigen::AlignedBox3d region;  // kTask: the target's region in W.
  planner::HsvRange hsv;       // kTask: its colour range.
};

constexpr const char* kTargetRgb = "[0.8, 0.25, 0.1]";
constexpr const char* kObstacleRgb = "[0.6, 0.6, 0.6]";

std::string SceneYaml(const Candidate& c, const std::string& name,
                      const std::string& mesh_file, const std::string& res,
                      int triangles, double target_gap,
                      const YamlKind& kind = {}) {
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(c.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::string yaw = ShortestDouble(c.yaw);
  const double base_yaw = std::remainder(M_PI + c.yaw, 2.0 * M_PI);
  std::ostringstream y;
  y << "# Generated by tendril-scenes: " << ClutterFamilyName(c.family) << ", "
    << c.object << " (" << res << ", " << triangles << " triangles), "
    << c.arm.n() << "-section arm.\n"
    << "# Girth " << ShortestDouble(c.girth) << " m of reach "
    << ShortestDouble(c.arm.reach()) << " m; C0 gap to the target "
    << ShortestDouble(target_gap) << " m, slot (" << c.slot << ") "
    << ShortestDouble(c.slot_gap) << " m.\n"
    << "format: tendril-scene/1\nname: " << name << "\n\narm:\n  base:\n"
    << "    position: "
    << Vec(Rz * Eigen::Vector3d(c.line.x, c.line.y_b, c.line.h))
    << "\n    rpy: [" << ShortestDouble(M_PI / 2) << ", 0, "
    << ShortestDouble(base_yaw) << "]\n  sections:\n";
  for (int i = 0; i < c.arm.n(); ++i) {
    y << "    - {radius: " << ShortestDouble(c.arm.radius[i]) << ", length: ["
      << ShortestDouble(c.arm.s_min[i]) << ", "
      << ShortestDouble(c.arm.s_max(i))
      << "], curvature_max: " << ShortestDouble(c.arm.kappa_max[i]) << "}\n";
  }
  y << "  initial:\n";
  for (int i = 0; i < c.arm.n(); ++i) {
    y << "    - {length: " << ShortestDouble(c.arm.s_min[i])
      << ", curvature: 0.0, phi: 0.0}\n";
  }
  y << "\ntarget:\n  name: " << c.object << "\n";
  if (kind.kind == YamlKind::kTask) {
    const planner::HsvRange& h = kind.hsv;
    y << "  # Unknown: the world target's bounds grown on every side.\n"
      << "  unknown:\n    region:\n      center: " << Vec(kind.region.center())
      << "\n      size: " << Vec(kind.region.sizes()) << "\n    color:  # rgb "
      << kTargetRgb << " in OpenCV HSV\n"
      << "      hue: [" << h.hue_min << ", " << h.hue_max << "]\n"
      << "      saturation: [" << h.saturation_min << ", " << h.saturation_max
      << "]\n      value: [" << h.value_min << ", " << h.value_max << "]\n";
  } else {
    y << "  mesh: " << mesh_file
      << "\n  pose: {position: [0, 0, 0], rpy: [0, 0, " << yaw << "]}\n";
    if (kind.kind == YamlKind::kWorld) y << "  color: " << kTargetRgb << "\n";
  }
  y << "\nobstacles:\n";
  for (const Block& b : c.blocks) {
    y << "  - name: " << b.name << "\n";
    if (b.cylinder) {
      y << "    cylinder: {radius: " << ShortestDouble(b.radius)
        << ", length: " << ShortestDouble(b.length) << "}\n";
    } else {
      y << "    box: " << Vec(b.size) << "\n";
    }
    y << "    pose: {position: " << Vec(Rz * b.center) << ", rpy: [0, 0, "
      << yaw << "]}\n";
    if (kind.kind == YamlKind::kWorld)
      y << "    color: " << kObstacleRgb << "\n";
  }
  y << "\ncontact:\n  distance: 0.004\n  friction: 0.5\n"
    << "  penetration_tolerance: 0.001\n\nplanner:\n  strategy: nearest\n"
    << "  seed: 1\n  step: {length: 0.005, curvature: 0.25, phi: 0.05}\n"
    << "  repair_tries: 8\n\ncamera:\n  width: 160\n  height: 120\n"
    << "  fov_y: 1.0\n  range: [0.02, 1.5]\n";
  return y.str();
}

// Writes one scene of the candidate and checks it with the library; returns
// the loader's or checker's complaint, empty when it passed.
std::string WriteAndCheck(const Candidate& c, const std::string& dir,
                          const std::string& name, bool fine,
                          const SceneGenRequest& request, GeneratedScene* out) {
  const TriangleMesh& mesh = fine ? c.fine : c.coarse;
  const std::string res = fine ? "fine" : "coarse";
  const std::string mesh_file = name + "_target.obj";
  // Measured against the mesh written (a pair's arm was placed against the
  // nearer of the two).
  const NearTriangles near(mesh, c.line.h, 0.08);
  const double target_gap = TargetGap({&near}, c.line, 1.0);
  WriteFile((fs::path(dir) / mesh_file).string(), MeshObjText(mesh, "target"));
  const bool pair = request.world_task;
  const std::string yaml_path =
      (fs::path(dir) / (name + (pair ? ".world.yaml" : ".yaml"))).string();
  YamlKind kind;
  if (pair) kind.kind = YamlKind::kWorld;
  WriteFile(yaml_path, SceneYaml(c, name + (pair ? "_world" : ""), mesh_file,
                                 res, mesh.num_triangles(), target_gap, kind));
  std::string task_path;
  try {
    const planner::Scene scene = planner::LoadScene(yaml_path);
    const planner::FeasibilityChecker checker(scene);
    if (!checker.IsFeasible(scene.initial)) return "C0 is infeasible";
    if (pair) {
      // The task scene: the target's region from the world target as the
      // loader placed it in W, and the colour range; read back to check.
      kind.kind = YamlKind::kTask;
      const Eigen::AlignedBox3d b = Bounds(scene.target.mesh_W);
      const Eigen::Vector3d m =
          Eigen::Vector3d::Constant(request.region_margin);
      kind.region = Eigen::AlignedBox3d(b.min() - m, b.max() + m);
      kind.hsv = request.target_hsv;
      task_path = (fs::path(dir) / (name + ".task.yaml")).string();
      WriteFile(task_path, SceneYaml(c, name + "_task", mesh_file, res,
                                     mesh.num_triangles(), target_gap, kind));
      const planner::Scene task = planner::LoadScene(task_path);
      if (!task.target.unknown || !task.target.unknown->region_W.contains(b)) {
        return "the task scene's region does not hold the target";
      }
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  out->name = name;
  out->yaml_path = yaml_path;
  out->task_yaml_path = task_path;
  out->mesh_path = (fs::path(dir) / mesh_file).string();
  out->family = c.family;
  out->object = c.object;
  out->resolution = res;
  out->arm_sections = c.arm.n();
  out->target_triangles = mesh.num_triangles();
  out->reach = c.arm.reach();
  out->girth = c.girth;
  out->arm_height = c.line.h;
  out->target_gap = target_gap;
  out->slot_obstacle = c.slot;
  out->slot_gap = c.slot_gap;
  out->passage_obstacles = c.passage;
  out->passage_min_gap = c.passage_min;
  out->arm_gaps.clear();
  for (const Block& b : c.blocks) {
    out->arm_gaps.push_back({b.name, BlockArmGap(b, c.line)});
  }
  return "";
}

}  // namespace

const std::vector<ClutterFamily>& AllClutterFamilies() {
  static const std::vector<ClutterFamily> all = {
      ClutterFamily::kTable,      ClutterFamily::kCorner,
      ClutterFamily::kUChannel,   ClutterFamily::kPosts,
      ClutterFamily::kShelfNiche, ClutterFamily::kBin,
      ClutterFamily::kRandomBoxes};
  return all;
}

const char* ClutterFamilyName(ClutterFamily family) {
  switch (family) {
    case ClutterFamily::kTable:
      return "table";
    case ClutterFamily::kCorner:
      return "corner";
    case ClutterFamily::kUChannel:
      return "u_channel";
    case ClutterFamily::kPosts:
      return "posts";
    case ClutterFamily::kShelfNiche:
      return "shelf_niche";
    case ClutterFamily::kBin:
      return "bin";
    case ClutterFamily::kRandomBoxes:
      return "random_boxes";
  }
  return "?";
}

std::optional<ClutterFamily> ParseClutterFamily(const std::string& name) {
  for (ClutterFamily f : AllClutterFamilies()) {
    if (name == ClutterFamilyName(f)) return f;
  }
  return std::nullopt;
}

Slice SliceAt(const TriangleMesh& mesh, double z) {
  std::vector<Eigen::Vector2d> pts;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d& p = mesh.vertices[t[j]];
      const Eigen::Vector3d& q = mesh.vertices[t[(j + 1) % 3]];
      if (p.z() == z) pts.emplace_back(p.x(), p.y());
      if ((p.z() - z) * (q.z() - z) < 0.0) {
        const double u = (z - p.z()) / (q.z() - p.z());
        const Eigen::Vector3d x = p + u * (q - p);
        pts.emplace_back(x.x(), x.y());
      }
    }
  }
  Slice s;
  if (pts.size() < 3) return s;
  // Andrew's monotone chain.
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lo = k + 1; i > 0; --i) {
    while (k >= lo && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  s.x_min = s.y_min = 1e300;
  s.x_max = s.y_max = -1e300;
  for (size_t i = 0; i < hull.size(); ++i) {
    s.girth += (hull[(i + 1) % hull.size()] - hull[i]).norm();
    s.x_min = std::min(s.x_min, hull[i].x());
    s.x_max = std::max(s.x_max, hull[i].x());
    s.y_min = std::min(s.y_min, hull[i].y());
    s.y_max = std::max(s.y_max, hull[i].y());
  }
  return s;
}

std::vector<GeneratedScene> GenerateScenes(const SceneGenRequest& request) {
  if (request.count < 1) {
    throw std::invalid_argument("tendril-scenes: --count must be >= 1");
  }
  if (request.first < 0 || request.first > 1000000) {
    throw std::invalid_argument("tendril-scenes: --first must be 0..1000000");
  }
  if (request.arm_sections &&
      (*request.arm_sections < 3 || *request.arm_sections > 5)) {
    throw std::invalid_argument(
        "tendril-scenes: --arm-sections takes 3, 4 or 5");
  }
  if (request.out_dir.empty()) {
    throw std::invalid_argument("tendril-scenes: --out needs a folder");
  }
  if (request.world_task) {
    const planner::HsvRange& h = request.target_hsv;
    auto in = [](int v, int hi) { return v >= 0 && v <= hi; };
    if (!(request.region_margin > 0.0) ||
        !std::isfinite(request.region_margin)) {
      throw std::invalid_argument(
          "tendril-scenes: the task region's margin must be > 0");
    }
    if (!in(h.hue_min, 179) || !in(h.hue_max, 179) ||
        !in(h.saturation_min, 255) || !in(h.saturation_max, 255) ||
        !in(h.value_min, 255) || !in(h.value_max, 255) ||
        h.saturation_min > h.saturation_max || h.value_min > h.value_max) {
      throw std::invalid_argument(
          "tendril-scenes: the task colour range is outside OpenCV HSV "
          "(H 0-179, S and V 0-255, min <= max but for hue)");
    }
  }
  std::error_code ec;
  fs::create_directories(request.out_dir, ec);
  if (ec) {
    throw std::runtime_error(request.out_dir +
                             ": cannot create the folder: " + ec.message());
  }
  ObjectLibrary lib;
  const auto& families = AllClutterFamilies();
  std::vector<GeneratedScene> out;
  for (int k = request.first; k < request.first + request.count; ++k) {
    std::mt19937_64 rng(SplitMix(request.seed * 0x100000001b3ULL + k));
    const ClutterFamily family =
        request.family.value_or(families[k % families.size()]);
    char base[32];
    std::snprintf(base, sizeof(base), "s%04d_%s", k, ClutterFamilyName(family));
    bool done = false;
    std::string why;
    for (int attempt = 1; attempt <= request.max_attempts && !done; ++attempt) {
      const double pick = Uniform01(&rng);
      const int sections = request.arm_sections.value_or(
          pick < 0.25 ? 3 : (pick < 0.75 ? 4 : 5));
      const bool fine = Uniform01(&rng) < 0.5;
      Candidate c;
      const Placement placement = request.pairs ? Placement::kBoth
                                  : fine        ? Placement::kFine
                                                : Placement::kCoarse;
      if (!Draw(&rng, family, sections, placement, &lib, &c, &why)) continue;
      if (request.pairs) {
        GeneratedScene a, b;
        why = WriteAndCheck(c, request.out_dir, std::string(base) + "_coarse",
                            false, request, &a);
        if (why.empty()) {
          why = WriteAndCheck(c, request.out_dir, std::string(base) + "_fine",
                              true, request, &b);
        }
        if (!why.empty()) continue;
        a.attempts = b.attempts = attempt;
        a.pair_key = b.pair_key = base;
        out.push_back(a);
        out.push_back(b);
      } else {
        GeneratedScene g;
        why = WriteAndCheck(c, request.out_dir, base, fine, request, &g);
        if (!why.empty()) continue;
        g.attempts = attempt;
        out.push_back(g);
      }
      done = true;
    }
    if (!done) {
      throw std::runtime_error(
          "tendril-scenes: scene " + std::string(base) + " failed " +
          std::to_string(request.max_attempts) + " draws; last: " + why);
    }
  }
  return out;
}

}  // namespace tendril::tools::scenes
