#include "tendril/planner/force_closure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace tendril::planner {
namespace {

// A contact on a sphere of radius R about the origin, outward normal radial.
GraspContact OnSphere(const Eigen::Vector3d& direction, double R = 0.1) {
  const Eigen::Vector3d n = direction.normalized();
  return {R * n, n};
}

ForceClosureRequest Request(double mu, double radius = 0.1) {
  ForceClosureRequest request;
  request.friction = mu;
  request.radius = radius;
  return request;
}

// h(d) = max_j d·w_j; the largest origin-centred inscribed ball has radius
// min over unit d of h(d), so every sampled direction bounds ε from above.
double MinSupportOverRandomDirections(const std::vector<GraspContact>& contacts,
                                      const ForceClosureRequest& request,
                                      int samples) {
  const auto W = PrimitiveWrenches(contacts, request);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  double best = INFINITY;
  for (int s = 0; s < samples; ++s) {
    Eigen::Matrix<double, 6, 1> d;
    for (int k = 0; k < 6; ++k) d(k) = g(rng);
    d.normalize();
    best = std::min(best, (d.transpose() * W).maxCoeff());
  }
  return best;
}

TEST(ForceClosureTest, NoContacts) {
  const auto r = EvaluateForceClosure({}, Request(0.5));
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.epsilon, 0.0);
  EXPECT_EQ(r.message, "no contacts");
}

TEST(ForceClosureTest, AllContactsOnOneSide) {
  std::vector<GraspContact> contacts;
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * k / 6;
    contacts.push_back(OnSphere({0.3 * std::cos(a), 0.3 * std::sin(a), 1.0}));
  }
  const auto r = EvaluateForceClosure(contacts, Request(0.5));
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.epsilon, 0.0);
  EXPECT_EQ(r.wrench_rank, 6);  // Full rank, yet the origin is outside.
  // How far from closing: negative, and no deeper than a separating
  // direction shows (some d has every primitive wrench's d·w below zero).
  EXPECT_LT(r.margin, 0.0);
  EXPECT_LT(MinSupportOverRandomDirections(contacts, Request(0.5), 20000), 0.0);
}

TEST(ForceClosureTest, AntipodalPairCannotResistTorqueAboutItsAxis) {
  const std::vector<GraspContact> pair = {OnSphere({0, 0, 1}),
                                          OnSphere({0, 0, -1})};
  auto r = EvaluateForceClosure(pair, Request(0.5));
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.wrench_rank, 5);
  r = EvaluateForceClosure(pair, Request(0.0));
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.wrench_rank, 1);
}

TEST(ForceClosureTest, ThreeCoplanarContactsWithFriction) {
  std::vector<GraspContact> contacts;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    contacts.push_back(OnSphere({std::cos(a), std::sin(a), 0}));
  }
  const auto with = EvaluateForceClosure(contacts, Request(0.5));
  EXPECT_TRUE(with.force_closure) << with.message;
  EXPECT_GT(with.epsilon, 0.0);
  EXPECT_EQ(with.margin, with.epsilon);  // Inside, the margin is ε.
  EXPECT_LE(
      with.epsilon,
      MinSupportOverRandomDirections(contacts, Request(0.5), 20000) + 1e-12);
  const auto without = EvaluateForceClosure(contacts, Request(0.0));
  EXPECT_FALSE(without.force_closure);
  // Radial forces through the centre: planar, and without any torque.
  EXPECT_EQ(without.wrench_rank, 2);
}

TEST(ForceClosureTest, RingAroundACylinder) {
  // Radial normals in the plane z = 0.02 of a cylinder of radius 0.05.
  std::vector<GraspContact> ring;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    ring.push_back({0.05 * n + Eigen::Vector3d(0, 0, 0.02), n});
  }
  const auto with = EvaluateForceClosure(ring, Request(0.5, 0.06));
  EXPECT_TRUE(with.force_closure) << with.message;
  const double bound =
      MinSupportOverRandomDirections(ring, Request(0.5, 0.06), 20000);
  EXPECT_LE(with.epsilon, bound + 1e-12);
  EXPECT_GT(with.epsilon, 0.3 * bound);  // Sampling finds near-minimal h(d).
  // Frictionless, nothing resists a push along the axis.
  EXPECT_FALSE(EvaluateForceClosure(ring, Request(0.0, 0.06)).force_closure);
}

TEST(ForceClosureTest, MoreFrictionNeverLowersQuality) {
  std::vector<GraspContact> contacts;
  for (int k = 0; k < 4; ++k) {
    const double a = 2 * M_PI * k / 4 + 0.3;
    contacts.push_back(OnSphere({std::cos(a), std::sin(a), 0.4 * (k % 2)}));
  }
  double last = 0.0;
  for (double mu : {0.3, 0.5, 0.8, 1.2}) {
    const auto r = EvaluateForceClosure(contacts, Request(mu));
    ASSERT_TRUE(r.force_closure) << "mu " << mu << ": " << r.message;
    EXPECT_GE(r.epsilon, last - 1e-12);
    last = r.epsilon;
  }
}

TEST(ForceClosureTest, BadInputIsRejectedNotCrashed) {
  std::vector<GraspContact> contacts = {OnSphere({1, 0, 0})};
  contacts[0].n_W = Eigen::Vector3d::Zero();
  EXPECT_FALSE(EvaluateForceClosure(contacts, Request(0.5)).force_closure);
  contacts[0] = {Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::UnitX()};
  EXPECT_FALSE(EvaluateForceClosure(contacts, Request(0.5)).force_closure);
  EXPECT_FALSE(EvaluateForceClosure({OnSphere({1, 0, 0})}, Request(0.5, -1.0))
                   .force_closure);
}

// Field for field, bit for bit.
void ExpectSameResult(const ForceClosureResult& a,
                      const ForceClosureResult& b) {
  EXPECT_EQ(a.force_closure, b.force_closure);
  EXPECT_EQ(a.epsilon, b.epsilon);
  EXPECT_EQ(a.num_wrenches, b.num_wrenches);
  EXPECT_EQ(a.wrench_rank, b.wrench_rank);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.near_facet_normals, b.near_facet_normals);
  EXPECT_EQ(a.near_facet_vertices, b.near_facet_vertices);
}

TEST(ForceClosureTest, StoredResultsEqualTheTestItself) {
  // Random grasps of 1-5 contacts, each asked several times in a shuffled
  // order, with a request that changes now and then and sets that differ
  // from a stored one in one bit of one coordinate: every answer is the
  // uncached test's, field for field.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> count(1, 5);
  std::vector<std::vector<GraspContact>> sets;
  for (int s = 0; s < 24; ++s) {
    std::vector<GraspContact> contacts;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
    }
    sets.push_back(contacts);
    // The same set with one coordinate moved by one ulp.
    contacts[0].p_W.x() = std::nextafter(contacts[0].p_W.x(), INFINITY);
    sets.push_back(contacts);
  }
  std::uniform_int_distribution<int> pick(0, static_cast<int>(sets.size()) - 1);
  int closed = 0;
  for (int q = 0; q < 200; ++q) {
    const std::vector<GraspContact>& contacts = sets[pick(rng)];
    const ForceClosureRequest request = Request(q % 7 == 0 ? 0.3 : 0.5);
    const ForceClosureResult cached = EvaluateForceClosure(contacts, request);
    const ForceClosureResult direct =
        EvaluateForceClosureUncached(contacts, request);
    SCOPED_TRACE("query " + std::to_string(q));
    ExpectSameResult(cached, direct);
    closed += cached.force_closure ? 1 : 0;
  }
  // The sets include both answers.
  EXPECT_GT(closed, 10);
  EXPECT_LT(closed, 190);
}

TEST(ForceClosureTest, ThreadStatsCountTestsStoredAnswersAndHulls) {
  // A grasp no earlier test asked (its own seed): the first test runs a
  // hull (two when the exact one fails and the joggled one retries), the
  // same question again is a stored answer, and both are tests.
  std::mt19937_64 rng(991);
  std::normal_distribution<double> g;
  std::vector<GraspContact> contacts;
  for (int k = 0; k < 4; ++k) {
    contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
  }
  const ForceClosureRequest request = Request(0.5);
  const ForceClosureStats before = ForceClosureThreadStats();
  const ForceClosureResult first = EvaluateForceClosure(contacts, request);
  const ForceClosureStats mid = ForceClosureThreadStats();
  EvaluateForceClosure(contacts, request);
  const ForceClosureStats after = ForceClosureThreadStats();
  ASSERT_EQ(first.wrench_rank, 6);
  EXPECT_EQ(mid.tests - before.tests, 1);
  EXPECT_EQ(mid.cached - before.cached, 0);
  EXPECT_GE(mid.hulls - before.hulls, 1);
  EXPECT_LE(mid.hulls - before.hulls, 2);
  EXPECT_GT(mid.hull_cpu_s, before.hull_cpu_s);
  EXPECT_EQ(after.tests - mid.tests, 1);
  EXPECT_EQ(after.cached - mid.cached, 1);
  EXPECT_EQ(after.hulls, mid.hulls);
  EXPECT_EQ(after.hull_cpu_s, mid.hull_cpu_s);
}

TEST(ForceClosureTest, WrenchRankIsTheTestsRank) {
  // 1–5 random contacts (rank 3 up to 6), and input the test rejects.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> count(1, 5);
  std::vector<int> seen(7, 0);
  for (int s = 0; s < 60; ++s) {
    std::vector<GraspContact> contacts;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
    }
    const ForceClosureRequest request = Request(s % 5 == 0 ? 0.0 : 0.5);
    const int rank = WrenchRank(contacts, request);
    EXPECT_EQ(rank, EvaluateForceClosureUncached(contacts, request).wrench_rank)
        << "set " << s;
    ++seen[rank];
  }
  EXPECT_GT(seen[6], 0);
  EXPECT_GT(seen[3] + seen[4] + seen[5], 0);
  GraspContact bad = OnSphere({1, 0, 0});
  bad.n_W.setZero();
  EXPECT_EQ(WrenchRank({bad}, Request(0.5)), 0);
  EXPECT_EQ(WrenchRank({}, Request(0.5)), 0);
}

TEST(ForceClosureTest, NearFacetNormalsAreUnitAndNearestFirst) {
  // A ring of 6 contacts round a cylinder: closed, with a hull.
  std::vector<GraspContact> ring;
  for (int k = 0; k < 6; ++k) {
    const double a = 2.0 * M_PI * k / 6;
    ring.push_back(OnSphere({std::cos(a), std::sin(a), 0.3 * (k % 2) - 0.15}));
  }
  const ForceClosureRequest request = Request(0.5);
  const ForceClosureResult r = EvaluateForceClosureUncached(ring, request);
  ASSERT_TRUE(r.force_closure) << r.message;
  ASSERT_EQ(static_cast<int>(r.near_facet_normals.size()),
            ForceClosureResult::kNearFacets);
  // Each normal's support over the wrenches is its facet's distance from the
  // origin: the first is ε, the others no nearer.
  const auto W = PrimitiveWrenches(ring, request);
  double previous = -INFINITY;
  for (const auto& n : r.near_facet_normals) {
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    const double h = (n.transpose() * W).maxCoeff();
    EXPECT_GE(h, previous - 1e-9);  // Qhull's offsets vs this product.
    previous = h;
  }
  EXPECT_NEAR((r.near_facet_normals.front().transpose() * W).maxCoeff(),
              r.epsilon, 1e-9);
  // No hull, no normals.
  EXPECT_TRUE(EvaluateForceClosureUncached({ring[0]}, request)
                  .near_facet_normals.empty());
}

TEST(ForceClosureTest, MarginUpperBoundHoldsForNearbyGrasps) {
  // Random grasps of 3-6 contacts on a sphere that are closed with a small
  // ε, each moved by 1 mm to 10 cm (one Tighten move is a few mm): the
  // bound from the
  // original's facets is never below the moved grasp's margin as Qhull
  // computes it, and a grasp it proves open is open.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> count(3, 6);
  const ForceClosureRequest request = Request(0.5);
  int tried = 0, proved_open = 0, opened = 0, closed_after = 0, tight = 0;
  for (int s = 0; tried < 60 && s < 20000; ++s) {
    std::vector<GraspContact> contacts;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
    }
    const ForceClosureResult base =
        EvaluateForceClosureUncached(contacts, request);
    // Grasps near the edge of closure, as those Tighten goes on with.
    if (!base.force_closure || base.epsilon > 0.03) continue;
    ++tried;
    for (double step : {0.001, 0.003, 0.01, 0.03, 0.1}) {
      std::vector<GraspContact> moved = contacts;
      for (GraspContact& c : moved) {
        c = OnSphere(c.p_W + step * Eigen::Vector3d(g(rng), g(rng), g(rng)));
      }
      const ForceClosureResult r = EvaluateForceClosureUncached(moved, request);
      const MarginBound b =
          MarginUpperBound(moved, request, base.near_facet_normals);
      SCOPED_TRACE("grasp " + std::to_string(s));
      EXPECT_LE(r.margin, b.margin_upper);
      if (r.force_closure) {
        EXPECT_TRUE(b.may_close);
        EXPECT_LE(r.epsilon, b.margin_upper);
        ++closed_after;
        if (b.margin_upper < r.epsilon + 0.01) ++tight;
      }
      if (!b.may_close) {
        EXPECT_FALSE(r.force_closure);
        ++proved_open;
      }
      if (!r.force_closure) ++opened;
      // The independent bound: sampled directions only ever bound ε above.
      if (r.force_closure) {
        EXPECT_LE(r.epsilon,
                  MinSupportOverRandomDirections(moved, request, 500) + 1e-9);
      }
    }
  }
  EXPECT_EQ(tried, 60);
  // Both kinds occur, and the bound is often close (or it would prune
  // nothing).
  // (Measured: of 95 grasps the moves opened, 4 proved open; the proofs
  // matter where a Tighten move loses closure through a facet near the
  // origin, which random moves seldom do.)
  EXPECT_GT(opened, 10);
  EXPECT_GE(proved_open, 1);
  EXPECT_GT(closed_after, 100);
  EXPECT_GT(tight, closed_after / 5);
  // Nothing to bound with, or nothing to bound: no proof either way.
  const MarginBound none = MarginUpperBound({OnSphere({1, 0, 0})}, request, {});
  EXPECT_TRUE(none.may_close);
  EXPECT_EQ(none.margin_upper, INFINITY);
  Eigen::Matrix<double, 6, 1> u = Eigen::Matrix<double, 6, 1>::Unit(0);
  EXPECT_TRUE(MarginUpperBound({}, request, {u}).may_close);
  GraspContact bad = OnSphere({1, 0, 0});
  bad.n_W = Eigen::Vector3d::Zero();
  EXPECT_TRUE(MarginUpperBound({bad}, request, {u}).may_close);
}

TEST(ForceClosureTest, NearbyBoundHoldsAndIsTightWhileTheFacetStays) {
  // Random closed grasps of 3-6 contacts near the edge of closure, some
  // contacts moved (all, or only the last ones, as a Tighten move of one
  // section leaves the others' contacts) by 0.1 mm to 3 cm. Against the
  // moved grasp's own hull: the bound is never below its margin, never
  // looser than the bound from the facet normals alone, proves open only
  // open grasps, and for small moves it is the margin itself (the moved
  // hull's nearest facet is the carried one), which the normals alone
  // seldom are.
  std::mt19937_64 rng(23);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> count(3, 6);
  const ForceClosureRequest request = Request(0.5);
  int tried = 0, closed_small = 0, exact_small = 0, exact_normals_small = 0;
  int closed_after = 0, proved_open = 0, proved_open_normals = 0;
  for (int s = 0; tried < 40 && s < 20000; ++s) {
    std::vector<GraspContact> contacts;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
    }
    const ForceClosureResult base =
        EvaluateForceClosureUncached(contacts, request);
    if (!base.force_closure || base.epsilon > 0.03) continue;
    ++tried;
    ASSERT_EQ(base.near_facet_vertices.size(), base.near_facet_normals.size());
    for (const auto& ids : base.near_facet_vertices) {
      for (int id : ids) {
        EXPECT_GE(id, 0);
        EXPECT_LT(id, base.num_wrenches);
      }
    }
    for (double step : {0.0001, 0.0003, 0.001, 0.003, 0.01, 0.03}) {
      for (int first : {0, n - 2}) {
        std::vector<GraspContact> moved = contacts;
        for (int k = first; k < n; ++k) {
          moved[k] = OnSphere(moved[k].p_W +
                              step * Eigen::Vector3d(g(rng), g(rng), g(rng)));
        }
        const ForceClosureResult r =
            EvaluateForceClosureUncached(moved, request);
        const MarginBound b = NearbyMarginUpperBound(moved, request, base);
        const MarginBound b0 =
            MarginUpperBound(moved, request, base.near_facet_normals);
        SCOPED_TRACE("grasp " + std::to_string(s) + " step " +
                     std::to_string(step));
        EXPECT_LE(r.margin, b.margin_upper);
        EXPECT_LE(b.margin_upper, b0.margin_upper);
        if (!b.may_close) {
          EXPECT_FALSE(r.force_closure);
          ++proved_open;
        }
        if (!b0.may_close) ++proved_open_normals;
        if (!r.force_closure) continue;
        EXPECT_TRUE(b.may_close);
        ++closed_after;
        if (step <= 0.001) {
          ++closed_small;
          if (b.margin_upper < r.epsilon + 1e-6) ++exact_small;
          if (b0.margin_upper < r.epsilon + 1e-6) ++exact_normals_small;
        }
      }
    }
  }
  EXPECT_EQ(tried, 40);
  EXPECT_GT(closed_after, 200);
  EXPECT_GE(proved_open, proved_open_normals);
  // Measured (seed 23): printed below; the thresholds sit well inside.
  std::printf(
      "closed %d, small %d: exact %d (normals alone %d); proved open "
      "%d (normals alone %d)\n",
      closed_after, closed_small, exact_small, exact_normals_small, proved_open,
      proved_open_normals);
  EXPECT_GT(exact_small, closed_small * 3 / 4);
  EXPECT_LT(exact_normals_small, closed_small / 4);
  // A nearby result without a hull bounds nothing.
  const ForceClosureResult none =
      EvaluateForceClosureUncached({OnSphere({1, 0, 0})}, request);
  EXPECT_EQ(
      NearbyMarginUpperBound({OnSphere({1, 0, 0})}, request, none).margin_upper,
      INFINITY);
}

TEST(ForceClosureTest, NearbyBoundOfOpenGraspsIsTheirNegativeMargin) {
  // Open grasps of 2-5 contacts (full rank) whose origin lies outside the
  // hull, some contacts moved by 0.1 mm to 3 cm: a carried facet with no
  // wrench beyond it bounds the moved margin below 0 (directions alone give
  // only the tolerance). Against the moved grasp's own hull: never below
  // its margin, and for small moves that margin itself.
  std::mt19937_64 rng(29);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> count(2, 5);
  const ForceClosureRequest request = Request(0.5);
  int tried = 0, moved_full = 0, negative = 0, small = 0, exact_small = 0;
  int arbitrary_negative = 0;
  for (int s = 0; tried < 40 && s < 20000; ++s) {
    std::vector<GraspContact> contacts;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      contacts.push_back(OnSphere({g(rng), g(rng), g(rng)}));
    }
    const ForceClosureResult base =
        EvaluateForceClosureUncached(contacts, request);
    if (base.force_closure || base.near_facet_normals.empty()) continue;
    ++tried;
    EXPECT_LT(base.margin, 0.0);
    for (double step : {0.0001, 0.001, 0.003, 0.01, 0.03}) {
      for (int first : {0, n - 1}) {
        std::vector<GraspContact> moved = contacts;
        for (int k = first; k < n; ++k) {
          moved[k] = OnSphere(moved[k].p_W +
                              step * Eigen::Vector3d(g(rng), g(rng), g(rng)));
        }
        const ForceClosureResult r =
            EvaluateForceClosureUncached(moved, request);
        const MarginBound b = NearbyMarginUpperBound(moved, request, base);
        SCOPED_TRACE("grasp " + std::to_string(s) + " step " +
                     std::to_string(step));
        if (r.wrench_rank < 6) continue;  // No margin to bound.
        ASSERT_FALSE(r.near_facet_normals.empty()) << r.message;
        ++moved_full;
        EXPECT_LE(r.margin, b.margin_upper);
        if (!b.may_close) {
          EXPECT_FALSE(r.force_closure);
        }
        if (b.margin_upper < 0.0) ++negative;
        // Hyperplanes through arbitrary wrenches are mostly no facets: they
        // must bound nothing below the tolerance.
        ForceClosureResult arbitrary = base;
        std::uniform_int_distribution<int> id(0, r.num_wrenches - 1);
        for (auto& ids : arbitrary.near_facet_vertices) {
          for (int& v : ids) v = id(rng);
        }
        const MarginBound a = NearbyMarginUpperBound(moved, request, arbitrary);
        EXPECT_LE(r.margin, a.margin_upper);
        if (a.margin_upper < 0.0) ++arbitrary_negative;
        if (step <= 0.001) {
          ++small;
          if (b.margin_upper < r.margin + 1e-6) ++exact_small;
        }
      }
    }
  }
  EXPECT_EQ(tried, 40);
  std::printf(
      "moved %d: bound below 0 %d (arbitrary hyperplanes %d); small %d: "
      "exact %d\n",
      moved_full, negative, arbitrary_negative, small, exact_small);
  EXPECT_GT(moved_full, 300);
  EXPECT_GT(negative, moved_full / 2);
  EXPECT_GT(exact_small, small * 3 / 4);
}

}  // namespace
}  // namespace tendril::planner
