#include "tendril/planner/force_closure.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <utility>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace tendril::planner {
namespace {

ForceClosureStats& MutableStats() {
  thread_local ForceClosureStats stats;
  return stats;
}

// This thread's CPU time, seconds.
double ThreadCpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Two unit tangents completing n into an orthonormal basis.
void Tangents(const Eigen::Vector3d& n, Eigen::Vector3d* u,
              Eigen::Vector3d* v) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9
                                     ? Eigen::Vector3d::UnitX()
                                     : Eigen::Vector3d::UnitY();
  *u = n.cross(helper).normalized();
  *v = n.cross(*u);
}

// Where Qhull writes its messages: /dev/null, opened once for the process
// (stdio locks it, so threads may share it; Qhull only writes on errors).
FILE* QhullSink() {
  static FILE* const sink = std::fopen("/dev/null", "w");
  return sink;
}

// True when the test can weigh these contacts; else why not in *why.
bool ValidInput(const std::vector<GraspContact>& contacts,
                const ForceClosureRequest& request,
                std::string* why = nullptr) {
  auto fail = [&](const char* text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (contacts.empty()) return fail("no contacts");
  if (!(request.radius > 0.0) || !std::isfinite(request.radius) ||
      !(request.friction >= 0.0) || !std::isfinite(request.friction)) {
    return fail("radius must be positive and friction non-negative");
  }
  for (const GraspContact& c : contacts) {
    if (!c.p_W.allFinite() || !c.n_W.allFinite() || c.n_W.norm() < 1e-12) {
      return fail("a contact has a non-finite point or a zero normal");
    }
  }
  return true;
}

// The rank of the wrench set W, singular values above 1e-9 of the largest
// (or of 1).
int RankOf(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const auto& sv = svd.singularValues();
  const double floor = 1e-9 * std::max(1.0, sv(0));
  return static_cast<int>((sv.array() > floor).count());
}

// Runs Qhull on the columns of W; returns the smallest facet distance from
// the origin (negative when the origin is outside), or nullopt on failure.
bool HullMargin(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W,
                const char* options, double* margin,
                std::vector<Eigen::Matrix<double, 6, 1>>* near_normals,
                std::vector<std::array<int, 6>>* near_vertices,
                std::string* error) {
  ForceClosureStats& stats = MutableStats();
  ++stats.hulls;
  // Adds the run's CPU time however it returns.
  struct AddTime {
    ForceClosureStats* stats;
    double cpu0;
    ~AddTime() { stats->hull_cpu_s += ThreadCpu() - cpu0; }
  } add_time{&stats, ThreadCpu()};
  std::vector<coordT> points(W.data(), W.data() + W.size());
  FILE* const sink = QhullSink();
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink);
  const int exit_code =
      qh_new_qhull(qh, 6, static_cast<int>(W.cols()), points.data(), False,
                   const_cast<char*>(options), nullptr, sink);
  bool ok = exit_code == 0;
  if (ok) {
    double worst = INFINITY;
    // The kNearFacets facets of smallest −offset, as (−offset, facet).
    constexpr int kNear = ForceClosureResult::kNearFacets;
    std::vector<std::pair<double, facetT*>> near;
    near.reserve(kNear + 1);
    facetT* facet;
    FORALLfacets {
      // Interior points satisfy normal·x + offset ≤ 0; the origin's distance
      // to this facet's hyperplane is −offset (unit normals).
      const double d = -facet->offset;
      worst = std::min(worst, d);
      if (static_cast<int>(near.size()) < kNear || d < near.back().first) {
        auto at =
            std::upper_bound(near.begin(), near.end(), d,
                             [](double x, const std::pair<double, facetT*>& e) {
                               return x < e.first;
                             });
        near.insert(at, {d, facet});
        if (static_cast<int>(near.size()) > kNear) near.pop_back();
      }
    }
    *margin = worst;
    near_normals->clear();
    near_vertices->clear();
    for (const auto& [d, f] : near) {
      Eigen::Matrix<double, 6, 1> n;
      for (int k = 0; k < 6; ++k) n[k] = f->normal[k];
      near_normals->push_back(n);
      // Triangulated (Qt) or joggled (QJ) facets are simplices: 6 vertices.
      // Any other count is recorded as -1s (no hyperplane to carry over).
      std::array<int, 6> ids;
      ids.fill(-1);
      if (qh_setsize(qh, f->vertices) == 6) {
        int k = 0;
        vertexT *vertex, **vertexp;
        FOREACHvertex_(f->vertices) ids[k++] = qh_pointid(qh, vertex->point);
      }
      near_vertices->push_back(ids);
    }
  } else {
    *error = "Qhull failed (code " + std::to_string(exit_code) + ")";
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return ok;
}

// The last few tests of this thread, keyed by the exact bits of their input
// (contacts and request): the planner weighs the same contacts again and
// again (the knot it moved to, the grasp it tests for closure after a
// round), and a test costs a 6-D hull of 8 wrenches per contact (about 3 ms
// for 4 contacts). Bitwise keys make a hit return exactly what the test
// would compute (it is deterministic), so the cache changes no answer.
class ResultCache {
 public:
  // The key of a test: every double of its input, in order.
  static std::vector<double> Key(const std::vector<GraspContact>& contacts,
                                 const ForceClosureRequest& request) {
    std::vector<double> key;
    key.reserve(6 * contacts.size() + 7);
    key.push_back(request.friction);
    key.push_back(static_cast<double>(request.cone_edges));
    for (int k = 0; k < 3; ++k) key.push_back(request.centroid_W[k]);
    key.push_back(request.radius);
    key.push_back(request.epsilon_tolerance);
    for (const GraspContact& c : contacts) {
      for (int k = 0; k < 3; ++k) key.push_back(c.p_W[k]);
      for (int k = 0; k < 3; ++k) key.push_back(c.n_W[k]);
    }
    return key;
  }

  // The stored result of `key`, or nullptr.
  const ForceClosureResult* Find(const std::vector<double>& key) const {
    for (const Entry& e : entries_) {
      if (e.key.size() == key.size() &&
          std::memcmp(e.key.data(), key.data(), key.size() * sizeof(double)) ==
              0) {
        return &e.result;
      }
    }
    return nullptr;
  }

  // Stores `result` under `key`, replacing the oldest entry when full.
  void Insert(std::vector<double> key, const ForceClosureResult& result) {
    if (entries_.size() < kCapacity) {
      entries_.push_back({std::move(key), result});
      return;
    }
    entries_[next_] = {std::move(key), result};
    next_ = (next_ + 1) % kCapacity;
  }

 private:
  static constexpr std::size_t kCapacity = 32;
  struct Entry {
    std::vector<double> key;
    ForceClosureResult result;
  };
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

}  // namespace

Eigen::Matrix<double, 6, Eigen::Dynamic> PrimitiveWrenches(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request) {
  const int edges = std::max(request.cone_edges, 3);
  Eigen::Matrix<double, 6, Eigen::Dynamic> W(6, contacts.size() * edges);
  int col = 0;
  for (const GraspContact& c : contacts) {
    const Eigen::Vector3d n = c.n_W.normalized();
    Eigen::Vector3d u, v;
    Tangents(n, &u, &v);
    const Eigen::Vector3d r = c.p_W - request.centroid_W;
    for (int j = 0; j < edges; ++j) {
      const double a = 2.0 * M_PI * j / edges;
      // The arm pushes into the target: −n plus friction in the tangent plane.
      const Eigen::Vector3d f =
          -n + request.friction * (std::cos(a) * u + std::sin(a) * v);
      W.col(col).head<3>() = f;
      W.col(col).tail<3>() = r.cross(f) / request.radius;
      ++col;
    }
  }
  return W;
}

ForceClosureResult EvaluateForceClosure(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request) {
  ++MutableStats().tests;
  if (contacts.empty()) return EvaluateForceClosureUncached(contacts, request);
  thread_local ResultCache cache;
  std::vector<double> key = ResultCache::Key(contacts, request);
  if (const ForceClosureResult* hit = cache.Find(key)) {
    ++MutableStats().cached;
    return *hit;
  }
  ForceClosureResult result = EvaluateForceClosureUncached(contacts, request);
  cache.Insert(std::move(key), result);
  return result;
}

namespace {

// MarginUpperBound's work: the smallest support over the wrenches of
// `contacts` among the unit `normals` and, for each vertex set in
// `vertices` (may be null), both unit normals of the hyperplane through
// the wrenches of those indices.
MarginBound SupportBound(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request,
    const std::vector<Eigen::Matrix<double, 6, 1>>& normals,
    const std::vector<std::array<int, 6>>* vertices) {
  MarginBound bound;
  if (normals.empty() || contacts.empty() || !(request.radius > 0.0) ||
      !std::isfinite(request.radius)) {
    return bound;
  }
  for (const GraspContact& c : contacts) {
    if (!c.p_W.allFinite() || !c.n_W.allFinite() || c.n_W.norm() < 1e-12) {
      return bound;
    }
  }
  const Eigen::Matrix<double, 6, Eigen::Dynamic> W =
      PrimitiveWrenches(contacts, request);
  double upper = INFINITY;  // Least support over the directions.
  double facet = INFINITY;  // Least offset of a facet of the moved hull.
  for (const Eigen::Matrix<double, 6, 1>& n : normals) {
    upper = std::min(upper, (n.transpose() * W).maxCoeff());
  }
  if (vertices != nullptr) {
    const int cols = static_cast<int>(W.cols());
    for (const std::array<int, 6>& ids : *vertices) {
      if (*std::min_element(ids.begin(), ids.end()) < 0 ||
          *std::max_element(ids.begin(), ids.end()) >= cols) {
        continue;
      }
      // The hyperplane's normal spans the kernel of the 5 edge vectors.
      Eigen::Matrix<double, 5, 6> edges;
      for (int k = 1; k < 6; ++k) {
        edges.row(k - 1) = (W.col(ids[k]) - W.col(ids[0])).transpose();
      }
      const Eigen::FullPivLU<Eigen::Matrix<double, 5, 6>> lu(edges);
      if (lu.rank() != 5) continue;
      Eigen::Matrix<double, 6, 1> u = lu.kernel().col(0);
      const double norm = u.norm();
      if (!(norm > 0.0) || !std::isfinite(norm)) continue;
      u /= norm;
      // Any unit direction bounds the margin; take both senses.
      const Eigen::Matrix<double, 1, Eigen::Dynamic> s = u.transpose() * W;
      const double top = s.maxCoeff(), bottom = s.minCoeff();
      upper = std::min(upper, std::min(top, -bottom));
      // A sense in which no wrench lies beyond the six (up to rounding)
      // makes the hyperplane a facet of the moved hull, and the margin, the
      // least facet offset, is at most its offset even with the origin
      // outside (where a mere direction bounds nothing below 0).
      double lo = INFINITY, hi = -INFINITY;
      for (int id : ids) {
        lo = std::min(lo, s[id]);
        hi = std::max(hi, s[id]);
      }
      constexpr double kOnFacet = 1e-10;
      if (top - lo <= kOnFacet) facet = std::min(facet, top);
      if (hi - bottom <= kOnFacet) facet = std::min(facet, -bottom);
    }
  }
  // Rounding of Qhull's offsets (and its joggle, QJ) against this product.
  constexpr double kSlack = 1e-7;
  upper += kSlack;
  facet += kSlack;
  bound.may_close = upper > request.epsilon_tolerance;
  bound.margin_upper =
      std::min(std::max(upper, request.epsilon_tolerance), facet);
  return bound;
}

}  // namespace

MarginBound MarginUpperBound(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request,
    const std::vector<Eigen::Matrix<double, 6, 1>>& normals) {
  return SupportBound(contacts, request, normals, nullptr);
}

MarginBound NearbyMarginUpperBound(const std::vector<GraspContact>& contacts,
                                   const ForceClosureRequest& request,
                                   const ForceClosureResult& nearby) {
  return SupportBound(contacts, request, nearby.near_facet_normals,
                      &nearby.near_facet_vertices);
}

const ForceClosureStats& ForceClosureThreadStats() { return MutableStats(); }

int WrenchRank(const std::vector<GraspContact>& contacts,
               const ForceClosureRequest& request) {
  if (!ValidInput(contacts, request)) return 0;
  return RankOf(PrimitiveWrenches(contacts, request));
}

ForceClosureResult EvaluateForceClosureUncached(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request) {
  ForceClosureResult result;
  if (!ValidInput(contacts, request, &result.message)) return result;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> W =
      PrimitiveWrenches(contacts, request);
  result.num_wrenches = static_cast<int>(W.cols());

  // The origin can be strictly inside only a full-dimensional hull.
  result.wrench_rank = RankOf(W);
  if (result.wrench_rank < 6) {
    result.message = "the contact wrenches span only " +
                     std::to_string(result.wrench_rank) + " of 6 dimensions";
    return result;
  }

  double margin = 0.0;
  std::string error;
  std::vector<Eigen::Matrix<double, 6, 1>> normals;
  std::vector<std::array<int, 6>> vertices;
  if (!HullMargin(W, "qhull Qt Q0", &margin, &normals, &vertices, &error) &&
      !HullMargin(W, "qhull QJ", &margin, &normals, &vertices, &error)) {
    result.message = error;
    return result;
  }
  result.margin = margin;
  result.near_facet_normals = std::move(normals);
  result.near_facet_vertices = std::move(vertices);
  if (margin > request.epsilon_tolerance) {
    result.force_closure = true;
    result.epsilon = margin;
  } else {
    result.message = "the origin is not strictly inside the wrench hull";
  }
  return result;
}

}  // namespace tendril::planner
