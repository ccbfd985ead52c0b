#include "tendril/planner/felt_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace tendril::planner {
namespace {

Contact ContactAt(const Eigen::Vector3d& p_W) {
  Contact c;
  c.point_W = p_W;
  return c;
}

// Random vertices and contacts over cells of both signs: what Feel marks is
// exactly what a scan of every vertex finds within the radius.
TEST(FeltSurfaceTest, FeelsWhatABruteForceScanFinds) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  std::vector<Eigen::Vector3d> vertices(3000);
  for (auto& v : vertices) v = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const double radius = 0.02;
  FeltSurface felt(vertices, radius);
  std::vector<std::uint8_t> visible(vertices.size(), 0);
  std::vector<std::uint8_t> expected(vertices.size(), 0);
  // A few vertices were seen by the camera already.
  for (int v = 0; v < 3000; v += 97) visible[v] = expected[v] = 1;
  int total_new = 0;
  for (int knot = 0; knot < 20; ++knot) {
    std::vector<Contact> contacts;
    for (int k = 0; k < 3; ++k) {
      contacts.push_back(ContactAt(Eigen::Vector3d(u(rng), u(rng), u(rng))));
    }
    int expected_new = 0;
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      for (const Contact& c : contacts) {
        if ((vertices[v] - c.point_W).norm() <= radius) {
          if (!expected[v]) ++expected_new;
          expected[v] = 1;
        }
      }
    }
    const int got_new = felt.Feel(contacts, &visible);
    EXPECT_EQ(got_new, expected_new) << "knot " << knot;
    total_new += got_new;
    ASSERT_EQ(visible, expected) << "knot " << knot;
  }
  EXPECT_GT(total_new, 0);
  // Felt flags come back after an observer resets every flag.
  std::vector<std::uint8_t> reset(vertices.size(), 0);
  felt.Apply(&reset);
  int felt_count = 0;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    felt_count += reset[v];
    if (reset[v]) {
      EXPECT_TRUE(expected[v]);
    }
  }
  EXPECT_EQ(felt_count, felt.num_felt());
  EXPECT_GE(felt_count, total_new);
}

TEST(FeltSurfaceTest, AVertexOnTheRadiusIsFeltAndOneJustBeyondIsNot) {
  const std::vector<Eigen::Vector3d> vertices = {
      Eigen::Vector3d(0.02, 0.0, 0.0), Eigen::Vector3d(0.0, -0.0201, 0.0),
      Eigen::Vector3d(-0.01, 0.01, 0.01)};
  FeltSurface felt(vertices, 0.02);
  std::vector<std::uint8_t> visible(3, 0);
  EXPECT_EQ(felt.Feel({ContactAt(Eigen::Vector3d::Zero())}, &visible), 2);
  EXPECT_EQ(visible, (std::vector<std::uint8_t>{1, 0, 1}));
  // Felt again: nothing new.
  EXPECT_EQ(felt.Feel({ContactAt(Eigen::Vector3d::Zero())}, &visible), 0);
  EXPECT_EQ(felt.num_felt(), 2);
}

TEST(FeltSurfaceTest, RefusesARadiusThatIsNotPositive) {
  const std::vector<Eigen::Vector3d> vertices = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(FeltSurface(vertices, 0.0), std::invalid_argument);
  EXPECT_THROW(FeltSurface(vertices, -1.0), std::invalid_argument);
  EXPECT_THROW(FeltSurface(vertices, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::planner
