#include "tendril/geometry/feasibility_checker.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "arc_cover.h"
#include "mesh_bvh.h"
#include "tendril/geometry/segment_distance.h"
#include "tendril/model/configuration.h"
#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

Eigen::AlignedBox3d TransformedBox(const Eigen::Isometry3d& X_WO,
                                   const Eigen::Vector3d& lo_O,
                                   const Eigen::Vector3d& hi_O) {
  Eigen::AlignedBox3d box;
  box.setEmpty();
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? hi_O.x() : lo_O.x(),
                            (corner & 2) ? hi_O.y() : lo_O.y(),
                            (corner & 4) ? hi_O.z() : lo_O.z());
    box.extend(X_WO * p);
  }
  return box;
}

bool BoxesOverlap(const Eigen::AlignedBox3d& a, double inflate,
                  const Eigen::AlignedBox3d& b) {
  return (a.min().array() - inflate <= b.max().array()).all() &&
         (b.min().array() <= a.max().array() + inflate).all();
}

// Whether the capsule (or sphere, for a point) of radius r around [p0, p1]
// meets the geometry, according to fcl::collide.
bool FclCapsuleHits(const fcl::CollisionGeometryd& geometry,
                    const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p0_W,
                    const Eigen::Vector3d& p1_W, double r) {
  const fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::Transform3d X_WC = fcl::Transform3d::Identity();
  const Eigen::Vector3d axis = p1_W - p0_W;
  const double len = axis.norm();
  if (len < 1e-12) {
    const fcl::Sphered sphere(r);
    X_WC.translation() = p0_W;
    return fcl::collide(&sphere, X_WC, &geometry, X_WO, request, result) > 0;
  }
  const fcl::Capsuled capsule(r, len);
  X_WC.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis)
          .toRotationMatrix();
  X_WC.translation() = 0.5 * (p0_W + p1_W);
  return fcl::collide(&capsule, X_WC, &geometry, X_WO, request, result) > 0;
}

// How fast (d/du, at their largest over the motion A → B) section j's
// variables change, and the speed of backbone points that it causes: the
// terms MotionSpeedBound and MotionStepLength share.
struct SectionRates {
  double s = 0.0;         // max(s_A, s_B).
  double ds = 0.0;        // |Δs|.
  double dk = 0.0;        // |Δκ|.
  double dphi = 0.0;      // |Δφ| (wrapped).
  double tip_turn = 0.0;  // |Δκ| s + κ |Δs|: the turning rate at p_j.

  SectionRates(const Configuration& A, const Configuration& B, int j)
      : s(std::max(A[j].length, B[j].length)),
        ds(std::abs(B[j].length - A[j].length)),
        dk(std::abs(B[j].curvature - A[j].curvature)),
        dphi(std::abs(WrapAngle(B[j].phi - A[j].phi))),
        tip_turn(dk * s + std::max(A[j].curvature, B[j].curvature) * ds) {}

  // The speed bound of the points downstream, given the lever arm about
  // p_{j−1} (for φ) and about p_j (for the tip's turn).
  double Speed(double lever_phi, double lever_tip) const {
    return dphi * lever_phi + ds + 0.5 * s * s * dk + tip_turn * lever_tip;
  }
};

// Records an offending point at arc length `arc_length` (ArcLengthAt of
// the deciding hit) of the cover's section.
void RecordIssue(const ArcCover& cover, double arc_length, bool body,
                 SectionIssue* issue) {
  // The body location wins: the body case's repair subsumes the tip's.
  if (body || !issue->at_body) {
    issue->arc_length = arc_length;
    issue->point_W = cover.PointAt(arc_length);
  }
  (body ? issue->at_body : issue->at_tip) = true;
}

// A test's outcome in a SectionMemo: not run yet, no hit, or a hit.
enum class MemoHit : signed char { kUnknown, kMiss, kHit };

// What the tests of one section found, for one configuration prefix
// C[0..k] (all that section k's solid depends on) and one checker state:
// each test's outcome once it has run, so that a later check with the same
// prefix (a move of a later section, a step of one section) reads it
// instead of running it again. Every test is a function of the section's
// solid and the checker's geometry alone (the cover's lazily split pieces
// are the same pieces whichever query split them first), so a read outcome
// is the one the test would compute.
struct SectionMemo {
  std::uint64_t checker_state = 0;  // 0: empty.
  std::uint64_t hash = 0;           // Of checker_state and key.
  std::vector<double> key;  // (length, curvature, phi) of sections 0..k.
  // Per obstacle, the body and tip zones' hits and their arc lengths.
  std::vector<MemoHit> obstacle_body, obstacle_tip;
  std::vector<double> obstacle_body_t, obstacle_tip_t;
  MemoHit penetration_body = MemoHit::kUnknown;
  MemoHit penetration_tip = MemoHit::kUnknown;
  double penetration_body_t = 0.0, penetration_tip_t = 0.0;
  // pair[j], j ≤ k − 2: whether sections j and k collide (−1: unknown).
  std::vector<signed char> pair;
  bool contacts_known = false;
  std::vector<Contact> contacts;
  double gap_range = 0.0;  // 0: no gap measured yet.
  double gap = 0.0;
};

// Memos kept per section (the oldest replaced first). A knot's candidate
// tries make a few dozen configurations per section, and the tip section's
// failed tries repeat the base's from one knot to the next: a small memo
// misses those.
constexpr int kMemosPerSection = 256;

// One section's memos and where each prefix's is.
struct MemoTable {
  std::vector<SectionMemo> slots;
  std::unordered_map<std::uint64_t, int> index;  // Hash → slot.
  int next = 0;  // The slot to replace next once all are used.
};

}  // namespace

struct FeasibilityWorkspace::Buffers {
  // Per section its memos, and this check's one.
  std::vector<MemoTable> memos;
  std::vector<SectionMemo*> memo_of_section;
  std::vector<ArcCover> covers;
  std::vector<Eigen::AlignedBox3d> section_bounds;
  std::vector<signed char> pair_state;
  MeshBvhScratch mesh_scratch;
  std::vector<int> piece_stack;
  std::vector<std::pair<int, int>> pair_stack;
  std::vector<MeshBvh::NearRecord> near_records;
};

FeasibilityWorkspace::FeasibilityWorkspace()
    : buffers_(std::make_unique<Buffers>()) {}
FeasibilityWorkspace::~FeasibilityWorkspace() = default;
FeasibilityWorkspace::FeasibilityWorkspace(const FeasibilityWorkspace&)
    : FeasibilityWorkspace() {}
FeasibilityWorkspace& FeasibilityWorkspace::operator=(
    const FeasibilityWorkspace&) {
  return *this;
}
FeasibilityWorkspace::FeasibilityWorkspace(FeasibilityWorkspace&&) noexcept =
    default;
FeasibilityWorkspace& FeasibilityWorkspace::operator=(
    FeasibilityWorkspace&&) noexcept = default;

void FeasibilityChecker::SetContactTriangles(const TriangleMesh& target) {
  contact_triangles_ = nullptr;
  if (options_.contacts_on_visible_only &&
      target.visible.size() == target.vertices.size()) {
    auto observed = std::make_shared<std::vector<std::uint8_t>>();
    observed->reserve(target.triangles.size());
    for (const Eigen::Vector3i& t : target.triangles) {
      observed->push_back(target.visible[t[0]] && target.visible[t[1]] &&
                          target.visible[t[2]]);
    }
    contact_triangles_ = std::move(observed);
  }
}

void FeasibilityChecker::NewState() {
  static std::atomic<std::uint64_t> next{1};
  state_id_ = next.fetch_add(1);
}

void FeasibilityChecker::ReplaceTarget(const TriangleMesh& mesh_W,
                                       double cell_size) {
  MeshBvh::UpdateRequest request;
  request.cell_size = cell_size;
  target_ = std::make_shared<const MeshBvh>(mesh_W, target_.get(), request);
  SetContactTriangles(mesh_W);
  NewState();
}

int FeasibilityChecker::num_target_cells_kept() const {
  return target_->num_reused_cells();
}

int FeasibilityChecker::num_target_cells() const {
  return target_->num_cells();
}

int FeasibilityChecker::num_target_triangles() const {
  return target_->num_triangles();
}

FeasibilityChecker::FeasibilityChecker(const Scene& scene,
                                       const FeasibilityOptions& options)
    : arm_(scene.arm), contact_(scene.contact), options_(options) {
  if (!(options.resolution > 0.0 && options.resolution <= 5e-4)) {
    throw std::invalid_argument(
        "FeasibilityChecker: resolution must be in (0, 0.0005] m");
  }
  if (!(options.tip_zone_radii >= 0.0 && options.tip_zone_fraction >= 0.0 &&
        options.tip_zone_fraction <= 1.0)) {
    throw std::invalid_argument("FeasibilityChecker: bad tip zone options");
  }
  if (!(options.contact_piece_length > 0.0 &&
        options.contact_cluster_length > 0.0)) {
    throw std::invalid_argument(
        "FeasibilityChecker: contact piece and cluster lengths must be > 0");
  }
  if (!(contact_.penetration_tolerance >= 0.0 && contact_.distance >= 0.0)) {
    throw std::invalid_argument(
        "FeasibilityChecker: contact distance and penetration tolerance must "
        "be ≥ 0");
  }
  for (int k = 0; k < arm_.num_sections(); ++k) {
    if (!(arm_.sections[k].radius > contact_.penetration_tolerance)) {
      throw std::invalid_argument(
          "FeasibilityChecker: section " + std::to_string(k + 1) +
          "'s radius must exceed the penetration tolerance");
    }
  }
  target_ = std::make_shared<const MeshBvh>(scene.target.mesh_W);
  SetContactTriangles(scene.target.mesh_W);
  for (const Obstacle& o : scene.obstacles) {
    ObstacleEntry e;
    e.name = o.name;
    switch (o.shape) {
      case Obstacle::Shape::kBox:
        if (!(o.box_size.minCoeff() > 0.0)) {
          throw std::invalid_argument("FeasibilityChecker: box '" + o.name +
                                      "' needs positive extents");
        }
        e.kind = ObstacleEntry::Kind::kBox;
        e.X_WO = o.X_WO;
        e.half_extents = 0.5 * o.box_size;
        e.geometry = std::make_shared<fcl::Boxd>(o.box_size);
        e.bounds_W = TransformedBox(e.X_WO, -e.half_extents, e.half_extents);
        break;
      case Obstacle::Shape::kCylinder: {
        if (!(o.cylinder_radius > 0.0 && o.cylinder_length > 0.0)) {
          throw std::invalid_argument("FeasibilityChecker: cylinder '" +
                                      o.name + "' needs positive sizes");
        }
        e.kind = ObstacleEntry::Kind::kCylinder;
        e.X_WO = o.X_WO;
        e.radius = o.cylinder_radius;
        e.half_length = 0.5 * o.cylinder_length;
        e.geometry =
            std::make_shared<fcl::Cylinderd>(e.radius, o.cylinder_length);
        const Eigen::Vector3d half(e.radius, e.radius, e.half_length);
        e.bounds_W = TransformedBox(e.X_WO, -half, half);
        break;
      }
      case Obstacle::Shape::kMesh:
        if (o.mesh_W.triangles.empty()) {
          throw std::invalid_argument("FeasibilityChecker: mesh obstacle '" +
                                      o.name + "' has no triangles");
        }
        // mesh_W is already in W.
        e.kind = ObstacleEntry::Kind::kMesh;
        e.X_WO = Eigen::Isometry3d::Identity();
        e.mesh = std::make_shared<const MeshBvh>(o.mesh_W);
        e.bounds_W = e.mesh->bounds_W();  // No FCL geometry: MeshBvh tests it.
        break;
    }
    if (options_.use_fcl_for_primitives &&
        e.kind != ObstacleEntry::Kind::kMesh) {
      e.kind = ObstacleEntry::Kind::kFcl;
    }
    e.X_OW = e.X_WO.inverse();
    if (e.geometry != nullptr) e.geometry->computeLocalAABB();
    obstacles_.push_back(std::move(e));
  }
  num_scene_obstacles_ = static_cast<int>(obstacles_.size());
  NewState();
}

int FeasibilityChecker::AddObstacle(
    const std::string& name, std::shared_ptr<fcl::CollisionGeometryd> geometry,
    const Eigen::Isometry3d& X_WO) {
  if (geometry == nullptr) {
    throw std::invalid_argument("FeasibilityChecker::AddObstacle: '" + name +
                                "' has no geometry");
  }
  geometry->computeLocalAABB();
  ObstacleEntry e;
  e.name = name;
  e.kind = ObstacleEntry::Kind::kFcl;
  e.X_WO = X_WO;
  e.X_OW = X_WO.inverse();
  e.bounds_W = TransformedBox(X_WO, geometry->aabb_local.min_,
                              geometry->aabb_local.max_);
  e.geometry = std::move(geometry);
  obstacles_.push_back(std::move(e));
  NewState();
  return static_cast<int>(obstacles_.size()) - 1;
}

void FeasibilityChecker::ReplaceObstacle(
    int index, std::shared_ptr<fcl::CollisionGeometryd> geometry,
    const Eigen::Isometry3d& X_WO) {
  ObstacleEntry& e = obstacles_.at(index);
  if (geometry == nullptr) {
    throw std::invalid_argument("FeasibilityChecker::ReplaceObstacle: '" +
                                e.name + "' needs a geometry");
  }
  if (e.kind != ObstacleEntry::Kind::kFcl || index < num_scene_obstacles_) {
    throw std::invalid_argument("FeasibilityChecker::ReplaceObstacle: '" +
                                e.name + "' is one of the scene's obstacles");
  }
  geometry->computeLocalAABB();
  e.X_WO = X_WO;
  e.X_OW = X_WO.inverse();
  e.bounds_W = TransformedBox(X_WO, geometry->aabb_local.min_,
                              geometry->aabb_local.max_);
  e.geometry = std::move(geometry);
  NewState();
}

namespace {

// The box of a cover's top pieces' ends grown by their sagitta: it holds
// the backbone and every chord of its pieces.
Eigen::AlignedBox3d CoverBounds(const ArcCover& cover) {
  Eigen::AlignedBox3d box;
  box.setEmpty();
  for (int top : cover.all_tops()) {
    const ArcCover::Piece& p = cover.piece(top);
    box.extend((p.p0_W.cwiseMin(p.p1_W).array() - p.sagitta).matrix());
    box.extend((p.p0_W.cwiseMax(p.p1_W).array() + p.sagitta).matrix());
  }
  return box;
}

}  // namespace

void FeasibilityChecker::ValidateConfiguration(const Configuration& C,
                                               const char* who) const {
  const int n = arm_.num_sections();
  if (static_cast<int>(C.size()) != n) {
    throw std::invalid_argument(std::string(who) + ": configuration has " +
                                std::to_string(C.size()) +
                                " sections, the arm has " + std::to_string(n));
  }
  for (int k = 0; k < n; ++k) {
    if (!(C[k].length >= 0.0 && C[k].curvature >= 0.0 &&
          std::isfinite(C[k].length) && std::isfinite(C[k].curvature) &&
          std::isfinite(C[k].phi))) {
      throw std::invalid_argument(
          std::string(who) + ": section " + std::to_string(k + 1) +
          " needs a finite length ≥ 0, curvature ≥ 0 and phi");
    }
  }
}

std::vector<Eigen::AlignedBox3d> FeasibilityChecker::SolidBounds(
    const Configuration& C) const {
  ValidateConfiguration(C, "FeasibilityChecker::SolidBounds");
  const int n = arm_.num_sections();
  // SectionsCollide reports a pair only when two chords of its covers come
  // within w_a + w_b + the leaf size; chords lie in the box of the top
  // pieces' ends grown by their sagitta (their sub-arcs' end points lie on
  // the arc, within it). So each box grows by w_k + leaf.
  const double leaf = 0.5 * options_.resolution;
  const ArmFrames frames = ComputeFrames(arm_, C);
  std::vector<Eigen::AlignedBox3d> boxes(n);
  ArcCover cover;
  for (int k = 0; k < n; ++k) {
    cover.Reset(frames.X_WS[k], C[k].curvature, C[k].length,
                TipZoneLength(k, C[k].length));
    Eigen::AlignedBox3d& box = boxes[k];
    box = CoverBounds(cover);
    const double grow = arm_.sections[k].radius + leaf;
    box.min().array() -= grow;
    box.max().array() += grow;
  }
  return boxes;
}

double FeasibilityChecker::TipZoneLength(int section, double length) const {
  const double w = arm_.sections.at(section).radius;
  return std::min(length, std::max(options_.tip_zone_radii * w,
                                   options_.tip_zone_fraction * length));
}

FeasibilityResult FeasibilityChecker::Check(
    const Configuration& C, const FeasibilityRequest& request) const {
  return Check(C, request, &own_workspace_);
}

FeasibilityResult FeasibilityChecker::Check(
    const Configuration& C, const FeasibilityRequest& request,
    FeasibilityWorkspace* workspace) const {
  FeasibilityResult result;
  CheckImpl(C, request, &result, workspace->buffers_.get());
  return result;
}

bool FeasibilityChecker::IsFeasible(const Configuration& C) const {
  return IsFeasible(C, &own_workspace_);
}

bool FeasibilityChecker::IsFeasible(const Configuration& C,
                                    FeasibilityWorkspace* workspace) const {
  FeasibilityRequest request;
  request.verdict_only = true;
  return CheckImpl(C, request, nullptr, workspace->buffers_.get());
}

PieceHit FeasibilityChecker::FindObstacleHit(const ObstacleEntry& o,
                                             ArcCover* cover,
                                             const std::vector<int>& tops,
                                             double radius, Buffers* ws) const {
  if (tops.empty()) return {};
  const double leaf = 0.5 * options_.resolution;
  if (o.kind == ObstacleEntry::Kind::kMesh) {
    return o.mesh->FindWithin(cover, tops, radius, leaf, &ws->mesh_scratch);
  }
  std::vector<int>& stack = ws->piece_stack;
  stack.assign(tops.rbegin(), tops.rend());
  while (!stack.empty()) {
    const int pi = stack.back();
    stack.pop_back();
    const ArcCover::Piece& piece = cover->piece(pi);
    const double h = piece.sagitta;
    bool hit_outer = false;
    bool hit_inner = false;
    double fraction = 0.5;  // FCL does not say where.
    switch (o.kind) {
      case ObstacleEntry::Kind::kBox: {
        const Eigen::Vector3d p0_O = o.X_OW * piece.p0_W;
        const ClosestPoints cp =
            SegmentBoxClosest(p0_O, o.X_OW * piece.p1_W, o.half_extents);
        hit_outer = cp.distance < radius + h;
        hit_inner = cp.distance < radius - h;
        fraction = piece.ChordFraction(o.X_WO * cp.p);
        break;
      }
      case ObstacleEntry::Kind::kCylinder: {
        const ClosestPoints cp =
            SegmentCylinderClosest(o.X_OW * piece.p0_W, o.X_OW * piece.p1_W,
                                   o.radius, o.half_length, radius - h);
        hit_outer = cp.distance < radius + h;
        hit_inner = cp.distance < radius - h;
        fraction = piece.ChordFraction(o.X_WO * cp.p);
        break;
      }
      default:
        hit_outer = FclCapsuleHits(*o.geometry, o.X_WO, piece.p0_W, piece.p1_W,
                                   radius + h);
        hit_inner = hit_outer && radius - h > 0.0 &&
                    FclCapsuleHits(*o.geometry, o.X_WO, piece.p0_W, piece.p1_W,
                                   radius - h);
        break;
    }
    if (!hit_outer) continue;
    if (hit_inner || h <= leaf) return {pi, fraction};
    const int c = cover->Split(pi);
    stack.push_back(c + 1);
    stack.push_back(c);
  }
  return {};
}

bool FeasibilityChecker::SectionsCollide(int i, int j, Buffers* ws) const {
  ArcCover& A = ws->covers[i];
  ArcCover& B = ws->covers[j];
  const double R = arm_.sections[i].radius + arm_.sections[j].radius;
  const double leaf = 0.5 * options_.resolution;
  auto& stack = ws->pair_stack;
  stack.clear();
  for (int a : A.all_tops()) {
    for (int b : B.all_tops()) stack.emplace_back(a, b);
  }
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    const ArcCover::Piece& pa = A.piece(a);
    const ArcCover::Piece& pb = B.piece(b);
    const double ha = pa.sagitta;
    const double hb = pb.sagitta;
    const double H = ha + hb;
    const Eigen::Vector3d ma = 0.5 * (pa.p0_W + pa.p1_W);
    const Eigen::Vector3d mb = 0.5 * (pb.p0_W + pb.p1_W);
    const double reach = pa.bounding_radius + pb.bounding_radius + R;
    if ((ma - mb).squaredNorm() >= reach * reach) continue;
    const double d =
        SegmentSegmentClosest(pa.p0_W, pa.p1_W, pb.p0_W, pb.p1_W).distance;
    if (d >= R + H) continue;
    if (d < R - H || H <= leaf) return true;
    if (ha >= hb) {
      const int c = A.Split(a);
      stack.emplace_back(c + 1, b);
      stack.emplace_back(c, b);
    } else {
      const int c = B.Split(b);
      stack.emplace_back(a, c + 1);
      stack.emplace_back(a, c);
    }
  }
  return false;
}

void FeasibilityChecker::CollectContacts(int section,
                                         std::vector<Contact>* contacts,
                                         Buffers* ws) const {
  ArcCover& cover = ws->covers[section];
  const double w = arm_.sections[section].radius;
  auto& records = ws->near_records;
  records.clear();
  target_->CollectNear(&cover, cover.all_tops(), w + contact_.distance,
                       0.5 * options_.resolution, options_.contact_piece_length,
                       &ws->mesh_scratch, &records);
  if (contact_triangles_ != nullptr) {
    const std::vector<std::uint8_t>& ok = *contact_triangles_;
    records.erase(std::remove_if(records.begin(), records.end(),
                                 [&](const MeshBvh::NearRecord& r) {
                                   return !ok[r.triangle];
                                 }),
                  records.end());
  }
  if (records.empty()) return;
  std::sort(records.begin(), records.end(),
            [&](const MeshBvh::NearRecord& x, const MeshBvh::NearRecord& y) {
              return cover.piece(x.piece).t0 < cover.piece(y.piece).t0;
            });
  auto emit = [&](const MeshBvh::NearRecord& rec) {
    // Alternate nearest-point projections between the arc and the triangle;
    // each step can only shorten the pair's distance.
    Eigen::Vector3d q = rec.q_W;
    double t = 0.0;
    Eigen::Vector3d c;
    for (int iter = 0; iter < 2; ++iter) {
      t = cover.ClosestArcLength(q);
      c = cover.PointAt(t);
      q = target_->ClosestPointOnTriangle(rec.triangle, c);
    }
    t = cover.ClosestArcLength(q);
    c = cover.PointAt(t);
    const double dist = (c - q).norm();
    const double gap = dist - w;
    if (!(gap < contact_.distance)) return;
    Contact contact;
    contact.section = section;
    contact.arc_length = t;
    contact.point_W = q;
    contact.backbone_point_W = c;
    contact.gap = gap;
    if (dist > 1e-12) {
      contact.normal_W = (c - q) / dist;
    } else {
      // The backbone touches the surface: fall back on the face normal,
      // turned toward the chord's side.
      contact.normal_W = target_->TriangleNormal(rec.triangle);
      if (contact.normal_W.dot(rec.p_W - q) < 0.0) contact.normal_W *= -1.0;
    }
    contacts->push_back(contact);
  };
  const int count = static_cast<int>(records.size());
  int i = 0;
  while (i < count) {
    const double chunk_t0 = cover.piece(records[i].piece).t0;
    int best = i;
    int j = i + 1;
    while (j < count &&
           cover.piece(records[j].piece).t0 ==
               cover.piece(records[j - 1].piece).t1 &&
           cover.piece(records[j].piece).t1 - chunk_t0 <=
               options_.contact_cluster_length + 1e-9) {
      if (records[j].distance < records[best].distance) best = j;
      ++j;
    }
    emit(records[best]);
    i = j;
  }
}

double FeasibilityChecker::TargetGap(int section, double range,
                                     Buffers* ws) const {
  ArcCover& cover = ws->covers[section];
  const double w = arm_.sections[section].radius;
  // Bisection on "some backbone point within w + g": the same early-exit
  // query as the feasibility test, to 1/64 of the range (a gap to steer by,
  // so pieces need only 0.25 mm of sagitta).
  constexpr double kSagitta = 2.5e-4;
  auto within = [&](double g) {
    return target_
        ->FindWithin(&cover, cover.all_tops(), w + g, kSagitta,
                     &ws->mesh_scratch)
        .found();
  };
  if (!within(range)) return INFINITY;
  double lo = -contact_.penetration_tolerance, hi = range;
  for (int it = 0; it < 6; ++it) {
    const double mid = 0.5 * (lo + hi);
    (within(mid) ? hi : lo) = mid;
  }
  return hi;
}

bool FeasibilityChecker::CheckImpl(const Configuration& C,
                                   const FeasibilityRequest& request,
                                   FeasibilityResult* result,
                                   Buffers* ws) const {
  ValidateConfiguration(C, "FeasibilityChecker");
  const int n = arm_.num_sections();
  if (request.counts_as_check) ++num_checks_.value;
  ws->covers.resize(n);
  ws->section_bounds.resize(n);
  const ArmFrames frames = ComputeFrames(arm_, C);
  for (int k = 0; k < n; ++k) {
    ArcCover& cover = ws->covers[k];
    cover.Reset(frames.X_WS[k], C[k].curvature, C[k].length,
                TipZoneLength(k, C[k].length));
    ws->section_bounds[k] = CoverBounds(cover);
  }
  ws->pair_state.assign(n * n, -1);
  FindMemos(C, ws);
  if (result != nullptr) {
    result->feasible = true;
    result->first_infeasible_section = -1;
    result->sections.assign(n, SectionFeasibility());
    result->contacts.clear();
    result->target_gaps.assign(request.gap_range > 0.0 ? n : 0, INFINITY);
  }
  const double leaf = 0.5 * options_.resolution;
  bool feasible = true;
  SectionFeasibility scratch_section;
  const int last =
      request.last_section >= 0 ? std::min(request.last_section, n - 1) : n - 1;
  for (int k = 0; k <= last; ++k) {
    ArcCover& cover = ws->covers[k];
    const double w = arm_.sections[k].radius;
    SectionFeasibility& sf =
        result != nullptr ? result->sections[k] : scratch_section;
    sf.checked = true;
    auto stop_now = [&]() {
      if (result != nullptr) {
        result->feasible = false;
        result->first_infeasible_section = k;
      }
      return false;
    };

    SectionMemo& memo = *ws->memo_of_section[k];
    // A test's outcome from the memo, or run (`test` gives its hit) and
    // kept; true on a hit, with its arc length in *t.
    auto memoized = [&cover](MemoHit* state, double* t, auto&& test) {
      if (*state == MemoHit::kUnknown) {
        const PieceHit hit = test();
        *state = hit.found() ? MemoHit::kHit : MemoHit::kMiss;
        if (hit.found()) *t = cover.ArcLengthAt(hit);
      }
      return *state == MemoHit::kHit;
    };

    for (int oi = 0; oi < num_obstacles(); ++oi) {
      const ObstacleEntry& o = obstacles_[oi];
      if (!BoxesOverlap(ws->section_bounds[k], w, o.bounds_W)) continue;
      const bool body = memoized(
          &memo.obstacle_body[oi], &memo.obstacle_body_t[oi],
          [&] { return FindObstacleHit(o, &cover, cover.body_tops(), w, ws); });
      if (body) {
        RecordIssue(cover, memo.obstacle_body_t[oi], true, &sf.obstacle);
      }
      if (body && request.verdict_only) {
        sf.obstacles.push_back(oi);
        return stop_now();
      }
      const bool tip = memoized(
          &memo.obstacle_tip[oi], &memo.obstacle_tip_t[oi],
          [&] { return FindObstacleHit(o, &cover, cover.tip_tops(), w, ws); });
      if (tip) RecordIssue(cover, memo.obstacle_tip_t[oi], false, &sf.obstacle);
      if (body || tip) {
        sf.obstacles.push_back(oi);
        if (request.verdict_only) return stop_now();
      }
    }

    const double r_pen = w - contact_.penetration_tolerance;
    if (!cover.body_tops().empty()) {
      const bool body =
          memoized(&memo.penetration_body, &memo.penetration_body_t, [&] {
            return target_->FindWithin(&cover, cover.body_tops(), r_pen, leaf,
                                       &ws->mesh_scratch);
          });
      if (body) {
        RecordIssue(cover, memo.penetration_body_t, true, &sf.penetration);
        if (request.verdict_only) return stop_now();
      }
    }
    const bool tip =
        memoized(&memo.penetration_tip, &memo.penetration_tip_t, [&] {
          return target_->FindWithin(&cover, cover.tip_tops(), r_pen, leaf,
                                     &ws->mesh_scratch);
        });
    if (tip) {
      RecordIssue(cover, memo.penetration_tip_t, false, &sf.penetration);
      if (request.verdict_only) return stop_now();
    }

    for (int j = 0; j < n; ++j) {
      if (std::abs(j - k) < 2) continue;
      signed char& state = ws->pair_state[std::min(j, k) * n + std::max(j, k)];
      if (state < 0) {
        // Pairs are settled at the lower section's turn (every earlier turn
        // ran its whole loop), so here j > k: the pair's solids depend on
        // C[0..j], section j's memo keeps it.
        signed char& kept =
            ws->memo_of_section[std::max(j, k)]->pair[std::min(j, k)];
        if (kept < 0) kept = SectionsCollide(k, j, ws) ? 1 : 0;
        state = kept;
      }
      if (state == 1) {
        sf.self_collisions.push_back(j);
        if (request.verdict_only) return stop_now();
      }
    }

    if (!request.details_only_when_feasible) {
      SectionDetails(k, request, result, ws);
    }
    if (!sf.feasible()) {
      feasible = false;
      if (result != nullptr) {
        result->feasible = false;
        if (result->first_infeasible_section < 0) {
          result->first_infeasible_section = k;
        }
      }
      if (request.stop_at_first_infeasible_section) break;
    }
  }
  if (request.details_only_when_feasible && feasible) {
    // Section k's cover is not touched after its own turn above (its pairs
    // with every other section were settled then), so its contacts and gap
    // are those the turn would have found.
    for (int k = 0; k <= last; ++k) SectionDetails(k, request, result, ws);
  }
  return feasible;
}

void FeasibilityChecker::SectionDetails(int k,
                                        const FeasibilityRequest& request,
                                        FeasibilityResult* result,
                                        Buffers* ws) const {
  if (result == nullptr) return;
  SectionMemo& memo = *ws->memo_of_section[k];
  if (request.compute_contacts) {
    if (!memo.contacts_known) {
      memo.contacts.clear();
      CollectContacts(k, &memo.contacts, ws);
      memo.contacts_known = true;
    }
    result->contacts.insert(result->contacts.end(), memo.contacts.begin(),
                            memo.contacts.end());
  }
  if (request.gap_range > 0.0) {
    if (memo.gap_range != request.gap_range) {
      memo.gap = TargetGap(k, request.gap_range, ws);
      memo.gap_range = request.gap_range;
    }
    result->target_gaps[k] = memo.gap;
  }
}

void FeasibilityChecker::FindMemos(const Configuration& C, Buffers* ws) const {
  const int n = arm_.num_sections();
  ws->memos.resize(n);
  ws->memo_of_section.resize(n);
  std::uint64_t hash = state_id_ * 0x9E3779B97F4A7C15ull;
  auto mix = [&hash](double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    hash = (hash ^ bits) * 0xBF58476D1CE4E5B9ull;
    hash ^= hash >> 31;
  };
  for (int k = 0; k < n; ++k) {
    mix(C[k].length);
    mix(C[k].curvature);
    mix(C[k].phi);
    // Bit for bit (−0.0 and 0.0 differ, a NaN is never a prefix).
    auto same_prefix = [&](const SectionMemo& m) {
      if (m.checker_state != state_id_) return false;
      for (int j = 0; j <= k; ++j) {
        if (std::memcmp(&m.key[3 * j], &C[j].length, sizeof(double)) != 0 ||
            std::memcmp(&m.key[3 * j + 1], &C[j].curvature, sizeof(double)) !=
                0 ||
            std::memcmp(&m.key[3 * j + 2], &C[j].phi, sizeof(double)) != 0) {
          return false;
        }
      }
      return true;
    };
    MemoTable& table = ws->memos[k];
    const auto it = table.index.find(hash);
    if (it != table.index.end() && same_prefix(table.slots[it->second])) {
      ws->memo_of_section[k] = &table.slots[it->second];
      continue;
    }
    // A new memo in the next slot (the oldest once all are used).
    int slot;
    if (static_cast<int>(table.slots.size()) < kMemosPerSection) {
      table.slots.reserve(kMemosPerSection);
      slot = static_cast<int>(table.slots.size());
      table.slots.emplace_back();
    } else {
      slot = table.next;
      table.next = (table.next + 1) % kMemosPerSection;
      const auto old = table.index.find(table.slots[slot].hash);
      if (old != table.index.end() && old->second == slot) {
        table.index.erase(old);
      }
    }
    table.index[hash] = slot;  // A colliding prefix's memo is forgotten.
    SectionMemo& m = table.slots[slot];
    m.checker_state = state_id_;
    m.hash = hash;
    m.key.resize(3 * (k + 1));
    for (int j = 0; j <= k; ++j) {
      m.key[3 * j] = C[j].length;
      m.key[3 * j + 1] = C[j].curvature;
      m.key[3 * j + 2] = C[j].phi;
    }
    const int num_o = num_obstacles();
    m.obstacle_body.assign(num_o, MemoHit::kUnknown);
    m.obstacle_tip.assign(num_o, MemoHit::kUnknown);
    m.obstacle_body_t.assign(num_o, 0.0);
    m.obstacle_tip_t.assign(num_o, 0.0);
    m.penetration_body = m.penetration_tip = MemoHit::kUnknown;
    m.pair.assign(std::max(0, k - 1), -1);
    m.contacts_known = false;
    m.contacts.clear();
    m.gap_range = 0.0;
    ws->memo_of_section[k] = &m;
  }
}

double FeasibilityChecker::MotionSpeedBound(const Configuration& A,
                                            const Configuration& B) const {
  const int n = arm_.num_sections();
  if (static_cast<int>(A.size()) != n || static_cast<int>(B.size()) != n) {
    throw std::invalid_argument(
        "FeasibilityChecker::MotionSpeedBound: wrong number of sections");
  }
  // Λ_j: the longest arc from section j's base to the arm's tip on the line
  // (lengths are linear in u, so the larger end bounds them).
  std::vector<double> reach(n + 1, 0.0);
  for (int j = n - 1; j >= 0; --j) {
    reach[j] = reach[j + 1] + std::max(A[j].length, B[j].length);
  }
  // Each factor of the frame chain moves downstream points by at most its
  // translation speed plus its turning speed times the lever arm, and a lever
  // arm is never longer than the arc behind it. Per section j (d/du):
  //   Rz(φ_j): turns by |Δφ| about an axis through p_{j−1}: |Δφ| Λ_j;
  //   r(κ, σs) inside the section: |∂r/∂κ| ≤ s²/2, |∂r/∂t| = 1;
  //   Ry(κs) at the tip: turns by |Δκ s + κ Δs| about p_j: · Λ_{j+1}.
  double v = 0.0;
  for (int j = 0; j < n; ++j) {
    v += SectionRates(A, B, j).Speed(reach[j], reach[j + 1]);
  }
  return v;
}

namespace {

// An upper bound on the distance from o to any point of section k's arc.
double FarthestBound(const ArmFrames& frames, const Configuration& C, int k,
                     const Eigen::Vector3d& o) {
  const double s = C[k].length;
  const double kappa = C[k].curvature;
  const double ends =
      std::max((frames.base(k) - o).norm(), (frames.tip(k) - o).norm());
  const double theta = kappa * s;
  if (theta <= M_PI) {
    // Each arc point is within the sagitta of a chord point, and the chord's
    // farthest point from o is an end.
    const double half = std::sin(0.25 * theta);
    return ends + (kappa > 0.0 ? 2.0 * half * half / kappa : 0.0);
  }
  const std::optional<SectionCircle> circle =
      ComputeSectionCircle(frames, C, k);
  return std::min((circle->center_W - o).norm() + circle->radius,
                  (frames.base(k) - o).norm() + s);
}

}  // namespace

double FeasibilityChecker::MotionStepLength(const Configuration& A,
                                            const Configuration& B, double u,
                                            double max_displacement) const {
  const int n = arm_.num_sections();
  const double v_max = MotionSpeedBound(A, B);
  if (!(v_max > 0.0)) return std::numeric_limits<double>::infinity();
  const Configuration Q = Interpolate(A, B, u);
  const ArmFrames frames = ComputeFrames(arm_, Q);
  // lever_phi[j]: farthest point of sections ≥ j from p_{j−1};
  // lever_tip[j]: farthest point of sections > j from p_j.
  std::vector<double> lever_phi(n, 0.0), lever_tip(n, 0.0);
  for (int j = 0; j < n; ++j) {
    for (int m = j; m < n; ++m) {
      lever_phi[j] =
          std::max(lever_phi[j], FarthestBound(frames, Q, m, frames.base(j)));
      if (m > j) {
        lever_tip[j] =
            std::max(lever_tip[j], FarthestBound(frames, Q, m, frames.tip(j)));
      }
    }
  }
  // Speed at u + τ ≤ a + b τ: each lever arm grows by at most 2 v_max τ
  // (both its ends move at most v_max), the rest is as in MotionSpeedBound.
  double a = 0.0, turn = 0.0;
  for (int j = 0; j < n; ++j) {
    const SectionRates r(A, B, j);
    a += r.Speed(lever_phi[j], lever_tip[j]);
    turn += r.dphi + r.tip_turn;
  }
  const double b = 2.0 * v_max * turn;
  // The path length over [u, u + Δ] is ≤ aΔ + bΔ²/2; make it ≤ δ.
  if (b <= 0.0)
    return a > 0.0 ? max_displacement / a
                   : std::numeric_limits<double>::infinity();
  return (std::sqrt(a * a + 2.0 * b * max_displacement) - a) / b;
}

MotionResult FeasibilityChecker::CheckMotion(
    const Configuration& A, const Configuration& B,
    const MotionRequest& request) const {
  return CheckMotion(A, B, request, &own_workspace_);
}

MotionResult FeasibilityChecker::CheckMotion(
    const Configuration& A, const Configuration& B,
    const MotionRequest& request, FeasibilityWorkspace* workspace) const {
  if (!(request.max_displacement > 0.0)) {
    throw std::invalid_argument(
        "FeasibilityChecker::CheckMotion: max_displacement must be > 0");
  }
  MotionResult out;
  auto check = [&](double u) {
    ++out.num_samples;
    if (IsFeasible(Interpolate(A, B, u), workspace)) {
      out.last_feasible_u = u;
      return true;
    }
    out.feasible = false;
    out.first_infeasible_u = u;
    return false;
  };
  if (request.check_start && !check(0.0)) return out;
  double u = 0.0;
  while (u < 1.0) {
    const double step = MotionStepLength(A, B, u, request.max_displacement);
    u = step >= 1.0 - u ? 1.0 : u + step;
    if (++out.num_intervals > 1000000) {
      throw std::invalid_argument(
          "FeasibilityChecker::CheckMotion: the motion needs more than 1e6 "
          "samples");
    }
    if (!check(u)) return out;
  }
  return out;
}

}  // namespace tendril::planner
