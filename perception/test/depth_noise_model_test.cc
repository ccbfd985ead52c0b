#include "tendril/perception/depth_noise_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace tendril::perception {
namespace {

// Sample mean and standard deviation of the noise added to N copies of d.
struct Moments {
  double mean = 0, sd = 0, within_one_sigma = 0;
};

Moments NoiseMoments(DepthNoiseModel* model, float d, int n) {
  std::vector<float> depth(n, d);
  model->Apply(&depth);
  double sum = 0, sum2 = 0;
  int within = 0;
  const double sigma = model->Sigma(d);
  for (float x : depth) {
    const double e = double(x) - double(d);
    sum += e;
    sum2 += e * e;
    within += std::abs(e) <= sigma;
  }
  Moments m;
  m.mean = sum / n;
  m.sd = std::sqrt(sum2 / n - m.mean * m.mean);
  m.within_one_sigma = double(within) / n;
  return m;
}

TEST(DepthNoiseModelTest, DefaultSigmaIsOneMillimetrePlusPointThreePercent) {
  const DepthNoiseModel model;
  EXPECT_DOUBLE_EQ(model.Sigma(0.0), 0.001);
  EXPECT_DOUBLE_EQ(model.Sigma(1.0), 0.004);
  EXPECT_DOUBLE_EQ(model.Sigma(0.5), 0.0025);
}

TEST(DepthNoiseModelTest, NoiseIsUnbiasedGaussianWithTheModelsSigma) {
  DepthNoiseModel model;
  const int n = 200000;
  for (float d : {0.05f, 0.3f, 1.2f}) {
    const Moments m = NoiseMoments(&model, d, n);
    const double sigma = model.Sigma(d);
    // The sample mean's standard error is sigma/sqrt(n): allow 5 of them.
    EXPECT_NEAR(m.mean, 0.0, 5.0 * sigma / std::sqrt(double(n))) << d;
    // The sample sd's relative standard error is 1/sqrt(2n) = 0.16 %; allow
    // 1 % (float rounding of the depth adds about 1e-8 m).
    EXPECT_NEAR(m.sd / sigma, 1.0, 0.01) << d;
    // A Gaussian has 68.27 % of its mass within one sigma (standard error
    // of the fraction 0.1 %).
    EXPECT_NEAR(m.within_one_sigma, 0.6827, 0.006) << d;
  }
}

TEST(DepthNoiseModelTest, SameSeedSameNoiseOtherSeedOtherNoise) {
  std::vector<float> a(1000, 0.4f), b = a, c = a;
  DepthNoiseOptions o;
  o.seed = 7;
  DepthNoiseModel(o).Apply(&a);
  DepthNoiseModel(o).Apply(&b);
  o.seed = 8;
  DepthNoiseModel(o).Apply(&c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(DepthNoiseModelTest, NanStaysNanAndDepthStaysPositive) {
  DepthNoiseOptions o;
  o.depth_sigma = 0.05;  // Large against a 1 cm depth: some draws go below 0.
  DepthNoiseModel model(o);
  std::vector<float> depth(10000, 0.01f);
  depth[3] = std::numeric_limits<float>::quiet_NaN();
  model.Apply(&depth);
  EXPECT_TRUE(std::isnan(depth[3]));
  int clamped = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (i == 3) continue;
    ASSERT_GT(depth[i], 0.0f);
    clamped += depth[i] == 1e-4f;
  }
  EXPECT_GT(clamped, 0);
}

TEST(DepthNoiseModelTest, ZeroSigmaChangesNothing) {
  DepthNoiseOptions o;
  o.depth_sigma = 0;
  o.depth_sigma_per_metre = 0;
  DepthNoiseModel model(o);
  std::vector<float> depth = {0.1f, 0.7f, 1.5f};
  const std::vector<float> before = depth;
  model.Apply(&depth);
  EXPECT_EQ(depth, before);
  const Eigen::Isometry3d X(Eigen::Translation3d(1, 2, 3) *
                            Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(model.PerturbPose(X).isApprox(X, 0.0));
}

TEST(DepthNoiseModelTest, PoseNoiseHasTheRequestedSpread) {
  DepthNoiseOptions o;
  o.position_sigma = 0.002;
  o.angle_sigma = 0.01;
  DepthNoiseModel model(o);
  const Eigen::Isometry3d X(Eigen::Translation3d(0.1, -0.2, 0.3) *
                            Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  const int n = 50000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = sum;
  double angle2 = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Isometry3d Y = model.PerturbPose(X);
    const Eigen::Vector3d dp = Y.translation() - X.translation();
    sum += dp;
    sum2 += dp.cwiseProduct(dp);
    const double a =
        Eigen::AngleAxisd(Y.linear() * X.linear().transpose()).angle();
    angle2 += a * a;
    ASSERT_NEAR(Y.linear().determinant(), 1.0, 1e-12);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sum[k] / n, 0.0, 5.0 * o.position_sigma / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sum2[k] / n) / o.position_sigma, 1.0, 0.02);
  }
  // The rotation vector has three independent components: E[angle^2] =
  // 3 sigma^2.
  EXPECT_NEAR(angle2 / n / (3 * o.angle_sigma * o.angle_sigma), 1.0, 0.03);
}

TEST(DepthNoiseModelTest, RefusesNegativeOrNonFiniteSigmas) {
  DepthNoiseOptions o;
  o.depth_sigma = -0.001;
  EXPECT_THROW(DepthNoiseModel{o}, std::invalid_argument);
  o = {};
  o.depth_sigma_per_metre = std::numeric_limits<double>::infinity();
  EXPECT_THROW(DepthNoiseModel{o}, std::invalid_argument);
  o = {};
  o.angle_sigma = std::nan("");
  EXPECT_THROW(DepthNoiseModel{o}, std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception
