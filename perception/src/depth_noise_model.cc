#include "tendril/perception/depth_noise_model.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tendril::perception {
namespace {

void CheckSigma(const char* name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("DepthNoiseModel: ") + name +
                                " must be finite and >= 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

DepthNoiseModel::DepthNoiseModel(const DepthNoiseOptions& options)
    : options_(options), rng_(options.seed) {
  CheckSigma("depth_sigma", options.depth_sigma);
  CheckSigma("depth_sigma_per_metre", options.depth_sigma_per_metre);
  CheckSigma("position_sigma", options.position_sigma);
  CheckSigma("angle_sigma", options.angle_sigma);
}

double DepthNoiseModel::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box–Muller on two uniform draws in (0, 1] and [0, 1) from 53 bits each.
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53.
  const double u1 = (double(rng_() >> 11) + 1.0) * kScale;
  const double u2 = double(rng_() >> 11) * kScale;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * M_PI * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

void DepthNoiseModel::Apply(std::vector<float>* depth, float min_depth) {
  for (float& d : *depth) {
    if (!std::isfinite(d) || d <= 0.0f) continue;
    const double noisy = d + Sigma(d) * Gaussian();
    d = noisy > min_depth ? float(noisy) : min_depth;
  }
}

Eigen::Isometry3d DepthNoiseModel::PerturbPose(const Eigen::Isometry3d& X_WC) {
  if (options_.position_sigma == 0.0 && options_.angle_sigma == 0.0) {
    return X_WC;
  }
  Eigen::Vector3d dp, dr;
  for (int k = 0; k < 3; ++k) dp[k] = options_.position_sigma * Gaussian();
  for (int k = 0; k < 3; ++k) dr[k] = options_.angle_sigma * Gaussian();
  Eigen::Isometry3d X = X_WC;
  X.translation() += dp;
  const double angle = dr.norm();
  if (angle > 0.0) {
    X.linear() =
        Eigen::AngleAxisd(angle, dr / angle).toRotationMatrix() * X.linear();
  }
  return X;
}

}  // namespace tendril::perception
