#include "usvt/track/kalman.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace usvt::track {
namespace {

constexpr double kStdWeightPosition = 1.0 / 20.0;
constexpr double kStdWeightVelocity = 1.0 / 160.0;

Matrix8 motion_matrix8() {
  Matrix8 f = Matrix8::Identity();
  for (int i = 0; i < 4; ++i)
    f(i, 4 + i) = 1.0;
  return f;
}

}  // namespace

Vector4 BoxKalman8::measure(const BoxTlwh& box) const {
  Vector4 z;
  z(0) = box.left + box.width / 2.0;
  z(1) = box.top + box.height / 2.0;
  if (model_ == BoxModel::kXyah) {
    z(2) = box.width / box.height;
  } else {
    z(2) = box.width;
  }
  z(3) = box.height;
  return z;
}

BoxTlwh BoxKalman8::box(const Vector8& mean) const {
  BoxTlwh b;
  b.width = model_ == BoxModel::kXyah ? mean(kShapeA) * mean(kShapeB) : mean(kShapeA);
  b.height = mean(kShapeB);
  b.left = mean(kCx) - b.width / 2.0;
  b.top = mean(kCy) - b.height / 2.0;
  return b;
}

BoxGaussian BoxKalman8::initiate(const Vector4& z) const {
  BoxGaussian g;
  g.mean.head<4>() = z;
  g.mean.tail<4>().setZero();
  Vector8 std;
  const double h = z(3);
  if (model_ == BoxModel::kXyah) {
    std << 2 * kStdWeightPosition * h, 2 * kStdWeightPosition * h, 1e-2, 2 * kStdWeightPosition * h,
        10 * kStdWeightVelocity * h, 10 * kStdWeightVelocity * h, 1e-5, 10 * kStdWeightVelocity * h;
  } else {
    const double w = z(2);
    std << 2 * kStdWeightPosition * w, 2 * kStdWeightPosition * h, 2 * kStdWeightPosition * w,
        2 * kStdWeightPosition * h, 10 * kStdWeightVelocity * w, 10 * kStdWeightVelocity * h,
        10 * kStdWeightVelocity * w, 10 * kStdWeightVelocity * h;
  }
  g.covariance = std.array().square().matrix().asDiagonal();
  return g;
}

void BoxKalman8::predict(BoxGaussian& g) const {
  Vector8 std;
  const double h = g.mean(kShapeB);
  if (model_ == BoxModel::kXyah) {
    std << kStdWeightPosition * h, kStdWeightPosition * h, 1e-2, kStdWeightPosition * h,
        kStdWeightVelocity * h, kStdWeightVelocity * h, 1e-5, kStdWeightVelocity * h;
  } else {
    const double w = g.mean(kShapeA);
    std << kStdWeightPosition * w, kStdWeightPosition * h, kStdWeightPosition * w, kStdWeightPosition * h,
        kStdWeightVelocity * w, kStdWeightVelocity * h, kStdWeightVelocity * w, kStdWeightVelocity * h;
  }
  static const Matrix8 f = motion_matrix8();
  for (int i = 0; i < 4; ++i)
    g.mean(i) = g.mean(i) + g.mean(4 + i);
  Matrix8 motion_cov = std.array().square().matrix().asDiagonal();
  g.covariance = f * g.covariance * f.transpose() + motion_cov;
}

void BoxKalman8::update(BoxGaussian& g, const Vector4& z) const {
  Vector4 std;
  const double h = g.mean(kShapeB);
  if (model_ == BoxModel::kXyah) {
    std << kStdWeightPosition * h, kStdWeightPosition * h, 1e-1, kStdWeightPosition * h;
  } else {
    const double w = g.mean(kShapeA);
    std << kStdWeightPosition * w, kStdWeightPosition * h, kStdWeightPosition * w, kStdWeightPosition * h;
  }
  const Eigen::Matrix4d projected_cov =
      g.covariance.topLeftCorner<4, 4>() + Eigen::Matrix4d(std.array().square().matrix().asDiagonal());
  const Vector4 projected_mean = g.mean.head<4>();
  // K = P Hᵀ S⁻¹ via the Cholesky factor of S, as the reference solves it.
  const Eigen::Matrix<double, 4, 8> pht_t = g.covariance.topRows<4>();
  const Eigen::Matrix<double, 8, 4> gain =
      Eigen::LLT<Eigen::Matrix4d>(projected_cov).solve(pht_t).transpose();
  const Vector4 innovation = z - projected_mean;
  g.mean = g.mean + gain * innovation;
  g.covariance = g.covariance - gain * projected_cov * gain.transpose();
}

void BoxKalman8::apply_affine(BoxGaussian& g, const GlobalMotion& motion) const {
  if (!motion.valid) return;
  Eigen::Matrix2d r;
  r << motion.affine[0], motion.affine[1], motion.affine[3], motion.affine[4];
  Matrix8 r8 = Matrix8::Zero();
  for (int k = 0; k < 4; ++k)
    r8.block<2, 2>(2 * k, 2 * k) = r;
  g.mean = r8 * g.mean;
  g.mean(kCx) += motion.affine[2];
  g.mean(kCy) += motion.affine[5];
  g.covariance = r8 * g.covariance * r8.transpose();
}

Vector4 sort_measurement(double x1, double y1, double x2, double y2) {
  const double w = x2 - x1;
  const double h = y2 - y1;
  Vector4 z;
  z << x1 + w / 2.0, y1 + h / 2.0, w * h, w / (h + 1e-6);
  return z;
}

}  // namespace usvt::track
