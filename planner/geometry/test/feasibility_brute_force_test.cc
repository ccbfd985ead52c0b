// Cross-checks FeasibilityChecker against an independent brute force on
// teapot_u: backbones sampled every 0.2 mm, exact point distances to every
// triangle, box, cylinder and to the other sections' samples.
//
// Bounds used (ε = the engine's resolution, δ = the sample spacing): a
// sampled gap is never below the true gap and at most δ/2 above it (δ for
// two sampled sections). So
//   engine "free"       ⇒ sampled gap ≥ 0                 (engine is exact)
//   engine "infeasible" ⇒ sampled gap < ε + δ/2           (engine within ε)
//   contact gaps:         sampled − δ/2 ≤ engine ≤ sampled + ε.

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"
#include "tendril/test_support/test_meshes.h"

namespace tendril::planner {
namespace {

using brute::BruteMesh;
using brute::BruteObstacle;
using brute::PointGroups;

constexpr double kSpacing = 2e-4;        // Reference samples.
constexpr double kCoarseSpacing = 1e-3;  // For finding near-contact configs.
constexpr double kRound = 1e-9;          // Rounding slack.
constexpr double kCap = 0.03;  // Gaps above this are not needed exactly.

std::string ScenePath() {
  return std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/teapot_u.yaml";
}

std::string ToString(const Configuration& C) {
  std::ostringstream out;
  out.precision(17);
  for (const SectionConfig& q : C) {
    out << "{" << q.length << ", " << q.curvature << ", " << q.phi << "} ";
  }
  return out.str();
}

Configuration RandomConfiguration(const ArmModel& arm, std::mt19937_64& rng) {
  Configuration C;
  for (const SectionLimits& lim : arm.sections) {
    SectionConfig q;
    q.length = std::uniform_real_distribution<double>(lim.length_min,
                                                      lim.length_max)(rng);
    q.curvature = std::uniform_real_distribution<double>(
        0.0, std::min(lim.curvature_max, 6.2 / q.length))(rng);
    q.phi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
    C.push_back(q);
  }
  return C;
}

// Sampled gaps (distance − threshold radius) of one configuration.
struct Reference {
  std::vector<double> target_body, target_tip;     // [k], minus w_k.
  std::vector<std::vector<double>> obstacle_body;  // [k][o], minus w_k.
  std::vector<std::vector<double>> obstacle_tip;   // [k][o].
  std::vector<std::vector<double>> self;           // [k][j], minus (w_k + w_j).

  double target(int k) const { return std::min(target_body[k], target_tip[k]); }
};

class BruteForce {
 public:
  BruteForce(const Scene& scene, const FeasibilityChecker& checker)
      : scene_(scene), checker_(checker), target_(scene.target.mesh_W) {
    for (const Obstacle& o : scene.obstacles) obstacles_.emplace_back(o);
  }

  const BruteMesh& target() const { return target_; }
  const BruteObstacle& obstacle(int o) const { return obstacles_[o]; }

  Reference Compute(const Configuration& C, double spacing) const {
    const ArmFrames frames = ComputeFrames(scene_.arm, C);
    const int n = scene_.arm.num_sections();
    Reference ref;
    std::vector<PointGroups> whole;
    for (int k = 0; k < n; ++k) {
      const double w = scene_.arm.sections[k].radius;
      const double s = C[k].length;
      const double tip_start = s - checker_.TipZoneLength(k, s);
      const PointGroups tip(
          brute::SampleArc(frames, C, k, tip_start, s, spacing));
      const bool has_body = tip_start > 0.0;
      const PointGroups body(
          has_body ? brute::SampleArc(frames, C, k, 0.0, tip_start, spacing)
                   : std::vector<Eigen::Vector3d>());
      const double cap = w + kCap;
      ref.target_tip.push_back(target_.MinDistance(tip, cap) - w);
      ref.target_body.push_back(has_body ? target_.MinDistance(body, cap) - w
                                         : brute::kInf);
      ref.obstacle_body.emplace_back();
      ref.obstacle_tip.emplace_back();
      for (const BruteObstacle& o : obstacles_) {
        ref.obstacle_tip.back().push_back(o.MinDistance(tip, cap) - w);
        ref.obstacle_body.back().push_back(
            has_body ? o.MinDistance(body, cap) - w : brute::kInf);
      }
      whole.emplace_back(brute::SampleArc(frames, C, k, 0.0, s, spacing));
    }
    ref.self.assign(n, std::vector<double>(n, brute::kInf));
    for (int i = 0; i < n; ++i) {
      for (int j = i + 2; j < n; ++j) {
        const double R =
            scene_.arm.sections[i].radius + scene_.arm.sections[j].radius;
        ref.self[i][j] = ref.self[j][i] =
            brute::MinDistance(whole[i], whole[j], R + kCap) - R;
      }
    }
    return ref;
  }

 private:
  const Scene& scene_;
  const FeasibilityChecker& checker_;
  BruteMesh target_;
  std::vector<BruteObstacle> obstacles_;
};

double MinTarget(const Reference& r) {
  double g = brute::kInf;
  for (size_t k = 0; k < r.target_body.size(); ++k)
    g = std::min(g, r.target(k));
  return g;
}
double MinObstacle(const Reference& r) {
  double g = brute::kInf;
  for (size_t k = 0; k < r.obstacle_body.size(); ++k) {
    for (size_t o = 0; o < r.obstacle_body[k].size(); ++o) {
      g = std::min({g, r.obstacle_body[k][o], r.obstacle_tip[k][o]});
    }
  }
  return g;
}
double MinSelf(const Reference& r) {
  double g = brute::kInf;
  for (const auto& row : r.self) {
    for (double v : row) g = std::min(g, v);
  }
  return g;
}

// Statistics of a run, printed at the end.
struct Stats {
  int configs = 0, feasible = 0, with_contacts = 0;
  int near_target = 0, near_obstacle = 0, near_self = 0;  // |gap| < 1 mm.
  double max_contact_error = 0.0;                         // engine − sampled.
  double min_contact_error = 0.0;
};

// Checks every answer of the engine on C against the reference; returns the
// number of disagreements.
int Compare(const Scene& scene, const FeasibilityChecker& checker,
            const BruteForce& brute_force, const Configuration& C, Stats* stats,
            bool check_locations = true) {
  const double eps = checker.options().resolution;
  const double hit = eps + 0.5 * kSpacing + kRound;  // Sampled gap bound.
  const double hit_self = eps + kSpacing + kRound;
  const double tol = scene.contact.penetration_tolerance;
  const double d_contact = scene.contact.distance;
  const Reference ref = brute_force.Compute(C, kSpacing);
  FeasibilityRequest request;
  request.compute_contacts = true;
  const FeasibilityResult result = checker.Check(C, request);
  const ArmFrames frames = ComputeFrames(scene.arm, C);
  const int n = scene.arm.num_sections();
  int failures = 0;
  auto expect = [&](bool ok, const std::string& what, int k) {
    if (!ok) {
      ++failures;
      ADD_FAILURE() << what << " (section " << k + 1
                    << ") at C = " << ToString(C);
    }
  };

  ++stats->configs;
  if (result.feasible) ++stats->feasible;
  if (!result.contacts.empty()) ++stats->with_contacts;
  if (std::abs(MinTarget(ref) + tol) < 1e-3 ||
      std::abs(MinTarget(ref) - d_contact) < 1e-3) {
    ++stats->near_target;
  }
  if (std::abs(MinObstacle(ref)) < 1e-3) ++stats->near_obstacle;
  if (std::abs(MinSelf(ref)) < 1e-3) ++stats->near_self;

  bool all_feasible = true;
  for (int k = 0; k < n; ++k) {
    const SectionFeasibility& sf = result.sections[k];
    expect(sf.checked, "section not checked", k);
    all_feasible = all_feasible && sf.feasible();
    // Obstacles, per obstacle and per zone.
    bool some_body = false, some_tip = false;
    for (int o = 0; o < static_cast<int>(scene.obstacles.size()); ++o) {
      const double gb = ref.obstacle_body[k][o];
      const double gt = ref.obstacle_tip[k][o];
      const bool listed = std::find(sf.obstacles.begin(), sf.obstacles.end(),
                                    o) != sf.obstacles.end();
      const std::string name = scene.obstacles[o].name;
      if (listed) {
        expect(std::min(gb, gt) < hit,
               "engine: collides with " + name + ", sampled gap " +
                   std::to_string(std::min(gb, gt)),
               k);
      } else {
        expect(std::min(gb, gt) >= -kRound,
               "engine: free of " + name + ", sampled gap " +
                   std::to_string(std::min(gb, gt)),
               k);
      }
      some_body = some_body || (listed && gb < hit);
      some_tip = some_tip || (listed && gt < hit);
      if (!sf.obstacle.at_body) {
        expect(gb >= -kRound, "engine: body free of " + name, k);
      }
      if (!sf.obstacle.at_tip) {
        expect(gt >= -kRound, "engine: tip free of " + name, k);
      }
    }
    if (sf.obstacle.at_body) expect(some_body, "obstacle at body unfounded", k);
    if (sf.obstacle.at_tip) expect(some_tip, "obstacle at tip unfounded", k);
    expect(sf.obstacle.found() == !sf.obstacles.empty(),
           "obstacle list and zones disagree", k);

    // The reported offending points: offending up to ε, in the named zone.
    const double w = scene.arm.sections[k].radius;
    const double tip_start =
        C[k].length - checker.TipZoneLength(k, C[k].length);
    auto in_zone = [&](const SectionIssue& issue) {
      return issue.at_body ? issue.arc_length <= tip_start + 1e-12
                           : issue.arc_length >= tip_start - 1e-12;
    };
    if (sf.obstacle.found()) {
      expect(in_zone(sf.obstacle), "obstacle issue point in the wrong zone", k);
      expect((BackbonePoint(frames, C, k, sf.obstacle.arc_length) -
              sf.obstacle.point_W)
                     .norm() < 1e-9,
             "obstacle issue point off the backbone", k);
      double nearest = brute::kInf;
      for (int o : sf.obstacles) {
        nearest = std::min(
            nearest, brute_force.obstacle(o).Distance(sf.obstacle.point_W));
      }
      if (check_locations) {
        expect(nearest - w < eps + kRound,
               "obstacle issue point not offending: gap " +
                   std::to_string(nearest - w),
               k);
      }
    }
    if (sf.penetration.found()) {
      expect(in_zone(sf.penetration), "penetration point in the wrong zone", k);
      expect(brute_force.target().Distance(sf.penetration.point_W) - w + tol <
                 eps + kRound,
             "penetration point not offending", k);
    }

    // Penetration, per zone.
    const double pb = ref.target_body[k] + tol;
    const double pt = ref.target_tip[k] + tol;
    if (sf.penetration.at_body) {
      expect(pb < hit,
             "engine: penetrates at body, sampled " + std::to_string(pb), k);
    } else {
      expect(pb >= -kRound,
             "engine: body does not penetrate, sampled " + std::to_string(pb),
             k);
    }
    if (sf.penetration.at_tip) {
      expect(pt < hit,
             "engine: penetrates at tip, sampled " + std::to_string(pt), k);
    } else {
      expect(pt >= -kRound,
             "engine: tip does not penetrate, sampled " + std::to_string(pt),
             k);
    }

    // Self-collision.
    for (int j = 0; j < n; ++j) {
      if (std::abs(j - k) < 2) continue;
      const bool listed =
          std::find(sf.self_collisions.begin(), sf.self_collisions.end(), j) !=
          sf.self_collisions.end();
      if (listed) {
        expect(ref.self[k][j] < hit_self,
               "engine: self-collision with " + std::to_string(j + 1) +
                   ", sampled " + std::to_string(ref.self[k][j]),
               k);
      } else {
        expect(ref.self[k][j] >= -kRound,
               "engine: no self-collision with " + std::to_string(j + 1) +
                   ", sampled " + std::to_string(ref.self[k][j]),
               k);
      }
    }

    // Contacts.
    const double g = ref.target(k);
    double engine_min = brute::kInf;
    int count = 0;
    for (const Contact& c : result.contacts) {
      if (c.section != k) continue;
      ++count;
      engine_min = std::min(engine_min, c.gap);
      expect(c.gap < d_contact, "contact gap not below d_contact", k);
      expect(c.gap >= g - 0.5 * kSpacing - kRound,
             "contact gap below the true gap", k);
      expect(brute_force.target().Distance(c.point_W) < 1e-9,
             "contact point off the target", k);
      expect((BackbonePoint(frames, C, k, c.arc_length) - c.backbone_point_W)
                     .norm() < 1e-9,
             "contact backbone point off the backbone", k);
      const double dist = (c.backbone_point_W - c.point_W).norm();
      expect(std::abs(dist - w - c.gap) < 1e-12, "contact gap inconsistent", k);
      expect(std::abs(c.normal_W.norm() - 1.0) < 1e-9, "normal not unit", k);
      if (dist > 1e-9) {
        expect((c.normal_W - (c.backbone_point_W - c.point_W) / dist).norm() <
                   1e-9,
               "normal not toward the backbone", k);
      }
    }
    if (g < d_contact - hit) {
      expect(count > 0,
             "sampled contact (gap " + std::to_string(g) + ") missing", k);
      if (count > 0) {
        expect(engine_min <= g + eps + kRound &&
                   engine_min >= g - 0.5 * kSpacing - kRound,
               "contact gap " + std::to_string(engine_min) + " vs sampled " +
                   std::to_string(g),
               k);
        stats->max_contact_error =
            std::max(stats->max_contact_error, engine_min - g);
        stats->min_contact_error =
            std::min(stats->min_contact_error, engine_min - g);
      }
    }
    if (g >= d_contact + 0.5 * kSpacing + kRound) {
      expect(count == 0, "contact reported at sampled gap " + std::to_string(g),
             k);
    }
    // "A few" contacts: at most one per cluster length plus a handful of
    // separate stretches.
    expect(
        count <= 4 + static_cast<int>(C[k].length /
                                      checker.options().contact_cluster_length),
        "too many contacts: " + std::to_string(count), k);
  }
  expect(result.feasible == all_feasible, "verdict vs sections", 0);
  expect(checker.IsFeasible(C) == result.feasible, "IsFeasible vs Check", 0);
  return failures;
}

// Bisects u on the line A→B (g(A) > x > g(B)) until g is within 0.3 mm of x.
template <typename G>
Configuration NearCrossing(const Configuration& A, const Configuration& B,
                           double x, const G& g) {
  double lo = 0.0, hi = 1.0;
  Configuration mid = A;
  for (int iter = 0; iter < 30; ++iter) {
    const double u = 0.5 * (lo + hi);
    mid = Interpolate(A, B, u);
    const double v = g(mid);
    if (std::abs(v - x) < 3e-4) break;
    (v > x ? lo : hi) = u;
  }
  return mid;
}

class FeasibilityBruteForceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = LoadScene(ScenePath());
    checker_ = std::make_unique<FeasibilityChecker>(scene_);
    brute_ = std::make_unique<BruteForce>(scene_, *checker_);
  }
  void Report(const char* name, const Stats& s) {
    std::printf(
        "[%s] %d configurations: %d feasible, %d with contacts; sampled "
        "gaps within 1 mm of a threshold: target %d, obstacle %d, self %d; "
        "engine − sampled contact gap in [%.2e, %.2e] m\n",
        name, s.configs, s.feasible, s.with_contacts, s.near_target,
        s.near_obstacle, s.near_self, s.min_contact_error, s.max_contact_error);
  }

  Scene scene_;
  std::unique_ptr<FeasibilityChecker> checker_;
  std::unique_ptr<BruteForce> brute_;
};

TEST_F(FeasibilityBruteForceTest, UniformRandomConfigurations) {
  std::mt19937_64 rng(20240611);
  Stats stats;
  int failures = 0;
  for (int i = 0; i < 1000 && failures < 20; ++i) {
    failures += Compare(scene_, *checker_, *brute_,
                        RandomConfiguration(scene_.arm, rng), &stats);
  }
  Report("uniform", stats);
  EXPECT_EQ(stats.configs, 1000);
}

// Near-contact configurations: pairs (A, B) of random configurations on
// either side of a threshold, bisected until the sampled gap is near a
// random level around it.
TEST_F(FeasibilityBruteForceTest, NearContactConfigurations) {
  std::mt19937_64 rng(77);
  struct Pooled {
    Configuration C;
    Reference ref;
  };
  std::vector<Pooled> pool;
  for (int i = 0; i < 4000; ++i) {
    Configuration C = RandomConfiguration(scene_.arm, rng);
    pool.push_back({C, brute_->Compute(C, kCoarseSpacing)});
  }
  auto pick = [&](auto pred) {
    std::vector<int> ids;
    for (int i = 0; i < static_cast<int>(pool.size()); ++i) {
      if (pred(pool[i].ref)) ids.push_back(i);
    }
    return ids;
  };
  struct Family {
    const char* name;
    double (*gap)(const Reference&);
    double above, below;  // Pool thresholds for A and B.
    double x_lo, x_hi;    // Target level range.
    int count;
  };
  const double tol = scene_.contact.penetration_tolerance;
  const double dc = scene_.contact.distance;
  const Family families[] = {
      {"target", &MinTarget, 0.008, -0.004, -tol - 1.5e-3, dc + 1.5e-3, 800},
      {"obstacle", &MinObstacle, 0.005, -0.003, -1e-3, 1e-3, 300},
      {"self", &MinSelf, 0.005, -0.003, -1e-3, 1e-3, 200},
  };
  // Ends that are otherwise clean (clear of the other two kinds of
  // infeasibility) make most bisected configurations wholly feasible or
  // infeasible for the family's reason only.
  auto others_clear = [&](const Family& f, const Reference& r) {
    const double kClear = 2e-3;
    return (f.gap == &MinTarget || MinTarget(r) > -tol + kClear) &&
           (f.gap == &MinObstacle || MinObstacle(r) > kClear) &&
           (f.gap == &MinSelf || MinSelf(r) > kClear);
  };
  int failures = 0;
  int total = 0;
  for (const Family& f : families) {
    const std::vector<int> above = pick([&](const Reference& r) {
      return f.gap(r) > f.above && others_clear(f, r);
    });
    const std::vector<int> below = pick([&](const Reference& r) {
      return f.gap(r) < f.below && others_clear(f, r);
    });
    ASSERT_GE(above.size(), 5u) << f.name;
    ASSERT_GE(below.size(), 5u) << f.name;
    Stats stats;
    for (int i = 0; i < f.count && failures < 20; ++i) {
      const Configuration& A = pool[above[std::uniform_int_distribution<size_t>(
                                        0, above.size() - 1)(rng)]]
                                   .C;
      const Configuration& B = pool[below[std::uniform_int_distribution<size_t>(
                                        0, below.size() - 1)(rng)]]
                                   .C;
      const double x =
          std::uniform_real_distribution<double>(f.x_lo, f.x_hi)(rng);
      const Configuration C =
          NearCrossing(A, B, x, [&](const Configuration& Q) {
            return f.gap(brute_->Compute(Q, kCoarseSpacing));
          });
      failures += Compare(scene_, *checker_, *brute_, C, &stats);
    }
    Report(f.name, stats);
    total += stats.configs;
  }
  EXPECT_EQ(total, 1300);
}

// teapot_u plus a cylinder post and a mesh rock (an icosphere) placed where
// the arm reaches them, checked with the built-in primitive tests and with
// FCL's (use_fcl_for_primitives), at random configurations near them.
TEST(FeasibilityBruteForceExtraShapesTest, CylinderAndMeshObstacles) {
  Scene scene = LoadScene(ScenePath());
  const int first_extra = static_cast<int>(scene.obstacles.size());
  Obstacle post;
  post.name = "post";
  post.shape = Obstacle::Shape::kCylinder;
  post.cylinder_radius = 0.015;
  post.cylinder_length = 0.12;
  post.X_WO = Eigen::Translation3d(0.02, 0.0, 0.09) *
              Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, 0.3, 0).normalized());
  scene.obstacles.push_back(post);
  Obstacle rock;
  rock.name = "rock";
  rock.shape = Obstacle::Shape::kMesh;
  rock.mesh_W = test::IcoSphere(Eigen::Vector3d(0.12, 0.05, 0.13), 0.03, 2);
  scene.obstacles.push_back(rock);
  // The post runs through the teapot; irrelevant to these obstacle checks.
  auto extra_gap = [&](const Reference& r) {
    double g = brute::kInf;
    for (size_t k = 0; k < r.obstacle_body.size(); ++k) {
      for (size_t o = first_extra; o < r.obstacle_body[k].size(); ++o) {
        g = std::min({g, r.obstacle_body[k][o], r.obstacle_tip[k][o]});
      }
    }
    return g;
  };
  for (const bool use_fcl : {false, true}) {
    FeasibilityOptions options;
    options.use_fcl_for_primitives = use_fcl;
    const FeasibilityChecker checker(scene, options);
    const BruteForce brute_force(scene, checker);
    std::mt19937_64 rng(use_fcl ? 5 : 4);
    std::vector<Configuration> above, below;
    for (int i = 0; i < 3000; ++i) {
      Configuration C = RandomConfiguration(scene.arm, rng);
      const double g = extra_gap(brute_force.Compute(C, kCoarseSpacing));
      if (g > 0.005) above.push_back(C);
      if (g < -0.003) below.push_back(C);
    }
    ASSERT_GE(above.size(), 5u);
    ASSERT_GE(below.size(), 5u);
    Stats stats;
    int failures = 0;
    const int count = use_fcl ? 100 : 250;
    for (int i = 0; i < count && failures < 20; ++i) {
      const Configuration& A = above[rng() % above.size()];
      const Configuration& B = below[rng() % below.size()];
      const double x = std::uniform_real_distribution<double>(-1e-3, 1e-3)(rng);
      const Configuration C =
          NearCrossing(A, B, x, [&](const Configuration& Q) {
            return extra_gap(brute_force.Compute(Q, kCoarseSpacing));
          });
      // FCL does not say where a capsule hits, so its locations are coarse.
      failures += Compare(scene, checker, brute_force, C, &stats, !use_fcl);
    }
    std::printf("[%s] %d configurations near the post and the rock\n",
                use_fcl ? "fcl primitives" : "built-in primitives",
                stats.configs);
    EXPECT_EQ(stats.configs, count);
  }
}

}  // namespace
}  // namespace tendril::planner
