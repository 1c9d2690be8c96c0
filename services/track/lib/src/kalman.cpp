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

void sort_state_to_corners(const Vector7& x, double& x1, double& y1, double& x2, double& y2) {
  const double w = std::sqrt(x(kSortArea) * x(kSortRatio));
  const double h = x(kSortArea) / w;
  x1 = x(kSortCx) - w / 2.0;
  y1 = x(kSortCy) - h / 2.0;
  x2 = x(kSortCx) + w / 2.0;
  y2 = x(kSortCy) + h / 2.0;
}

SortKalman7::SortKalman7() {
  R_(2, 2) *= 10.0;
  R_(3, 3) *= 10.0;
  P_.bottomRightCorner<3, 3>() *= 1000.0;
  P_ *= 10.0;
  Q_(6, 6) *= 0.01;
  Q_.bottomRightCorner<3, 3>() *= 0.01;
}

void SortKalman7::initiate(double x1, double y1, double x2, double y2) {
  x_.setZero();
  x_.head<4>() = sort_measurement(x1, y1, x2, y2);
}

void SortKalman7::predict() {
  // x = F x with F adding the velocities of cx, cy, s.
  x_(kSortCx) += x_(kSortVcx);
  x_(kSortCy) += x_(kSortVcy);
  x_(kSortArea) += x_(kSortVarea);
  Matrix7 f = Matrix7::Identity();
  f(0, 4) = 1.0;
  f(1, 5) = 1.0;
  f(2, 6) = 1.0;
  P_ = f * P_ * f.transpose() + Q_;
}

void SortKalman7::correct(const Vector4& z) {
  const Vector4 y = z - x_.head<4>();
  const Eigen::Matrix<double, 7, 4> pht = P_.leftCols<4>();
  const Eigen::Matrix4d s = pht.topRows<4>() + R_;
  const Eigen::Matrix<double, 7, 4> k = pht * s.inverse();
  x_ = x_ + k * y;
  Matrix7 i_kh = Matrix7::Identity();
  i_kh.leftCols<4>() -= k;
  P_ = i_kh * P_ * i_kh.transpose() + k * R_ * k.transpose();
}

void SortKalman7::update_missing() {
  if (observed_) {
    has_saved_ = true;
    saved_x_ = x_;
    saved_P_ = P_;
  }
  observed_ = false;
  ++missing_since_obs_;
}

void SortKalman7::replay_virtual_path(const Vector4& z_new) {
  x_ = saved_x_;
  P_ = saved_P_;
  has_saved_ = false;
  const Vector4& z_old = last_z_;
  const double w1 = std::sqrt(z_old(2) * z_old(3));
  const double h1 = std::sqrt(z_old(2) / z_old(3));
  const double w2 = std::sqrt(z_new(2) * z_new(3));
  const double h2 = std::sqrt(z_new(2) / z_new(3));
  const int gap = missing_since_obs_ + 1;
  const double dx = (z_new(0) - z_old(0)) / gap;
  const double dy = (z_new(1) - z_old(1)) / gap;
  const double dw = (w2 - w1) / gap;
  const double dh = (h2 - h1) / gap;
  Vector4 virtual_box;
  for (int i = 0; i < gap; ++i) {
    const double w = w1 + (i + 1) * dw;
    const double h = h1 + (i + 1) * dh;
    virtual_box << z_old(0) + (i + 1) * dx, z_old(1) + (i + 1) * dy, w * h, w / h;
    correct(virtual_box);
    if (i != gap - 1) predict();
  }
  // The reference's observation history keeps the last virtual box in place of the real one.
  last_z_ = virtual_box;
}

void SortKalman7::update(const Vector4& z) {
  bool replayed = false;
  if (!observed_ && has_saved_ && has_last_z_) {
    replay_virtual_path(z);
    replayed = true;
  }
  observed_ = true;
  correct(z);
  if (!replayed) last_z_ = z;
  has_last_z_ = true;
  missing_since_obs_ = 0;
}

SortKalman7::Raw SortKalman7::raw() const {
  Raw r;
  r.x = x_;
  r.P = P_;
  r.observed = observed_;
  r.has_saved = has_saved_;
  r.saved_x = saved_x_;
  r.saved_P = saved_P_;
  r.last_z = last_z_;
  r.missing_since_obs = missing_since_obs_;
  r.has_last_z = has_last_z_;
  return r;
}

void SortKalman7::set_raw(const Raw& r) {
  x_ = r.x;
  P_ = r.P;
  observed_ = r.observed;
  has_saved_ = r.has_saved;
  saved_x_ = r.saved_x;
  saved_P_ = r.saved_P;
  last_z_ = r.last_z;
  missing_since_obs_ = r.missing_since_obs;
  has_last_z_ = r.has_last_z;
}

}  // namespace usvt::track
