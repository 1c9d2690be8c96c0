#pragma once
// Constant-velocity Kalman filters of the reference trackers, each reproducing its reference's noise model
// and update equations (dt = 1 frame):
//   BoxKalman8, kXyah:  ByteTrack   [cx, cy, a, h, vcx, vcy, va, vh], noise scaled by h.
//   BoxKalman8, kXywh:  BoT-SORT    [cx, cy, w, h, vcx, vcy, vw, vh], noise scaled by w (x, w) and h (y, h).
//   SortKalman<4>:      OC-SORT     [cx, cy, s, r, vcx, vcy, vs] (s = area, r = w / h), filterpy equations
//   SortKalman<5>:      Hybrid-SORT [cx, cy, s, c, r, vcx, vcy, vs, vc] (c = detection confidence)
// The SORT filters carry the observation-centric re-update: freeze on the first missed frame, replay a linear
// virtual path when observed again.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "usvt/types/geometry.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

using Vector8 = Eigen::Matrix<double, 8, 1>;
using Matrix8 = Eigen::Matrix<double, 8, 8>;
using Vector7 = Eigen::Matrix<double, 7, 1>;
using Matrix7 = Eigen::Matrix<double, 7, 7>;
using Vector4 = Eigen::Matrix<double, 4, 1>;

// State indices of BoxKalman8 (third/fourth entries are aspect/height or width/height by model).
enum BoxStateIndex : int {
  kCx = 0,
  kCy = 1,
  kShapeA = 2,
  kShapeB = 3,
  kVcx = 4,
  kVcy = 5,
  kVshapeA = 6,
  kVshapeB = 7
};
// State indices shared by the SORT-family filters (the ratio and the velocities move with M).
enum SortStateIndex : int { kSortCx = 0, kSortCy = 1, kSortArea = 2, kSortConfidence = 3 };

enum class BoxModel { kXyah, kXywh };

struct BoxGaussian {
  Vector8 mean = Vector8::Zero();
  Matrix8 covariance = Matrix8::Identity();
};

class BoxKalman8 {
 public:
  explicit BoxKalman8(BoxModel model = BoxModel::kXyah) : model_(model) {}

  [[nodiscard]] BoxModel model() const { return model_; }
  // Measurement of the model from an image box: (cx, cy, w/h, h) or (cx, cy, w, h).
  [[nodiscard]] Vector4 measure(const BoxTlwh& box) const;
  // Box of a state mean.
  [[nodiscard]] BoxTlwh box(const Vector8& mean) const;

  [[nodiscard]] BoxGaussian initiate(const Vector4& measurement) const;
  void predict(BoxGaussian& state) const;
  void update(BoxGaussian& state, const Vector4& measurement) const;
  // Camera-motion compensation (BoT-SORT): positions and velocities rotated/scaled by the 2x2 part of the
  // affine (applied to each of the four 2-vectors of the state), translation added to the centre; covariance
  // R P Rᵀ.
  void apply_affine(BoxGaussian& state, const GlobalMotion& motion) const;

 private:
  BoxModel model_;
};

// filterpy-style filter of the SORT family with the observation-centric re-update. M = 4: OC-SORT's 7-state
// [cx, cy, s, r, vcx, vcy, vs], measurement (cx, cy, s, r). M = 5: Hybrid-SORT's 9-state
// [cx, cy, s, c, r, vcx, vcy, vs, vc] with the detection confidence c, measurement (cx, cy, s, c, r).
template <int M>
class SortKalman {
 public:
  static constexpr int kVelocities = M - 1;  // cx, cy, s (and c)
  static constexpr int kStates = M + kVelocities;
  static constexpr int kRatio = M - 1;  // index of r in state and measurement
  using State = Eigen::Matrix<double, kStates, 1>;
  using Cov = Eigen::Matrix<double, kStates, kStates>;
  using Meas = Eigen::Matrix<double, M, 1>;

  SortKalman() {
    P_.template bottomRightCorner<kVelocities, kVelocities>() *= 1000.0;
    P_ *= 10.0;
  }
  void initiate(const Meas& z) {
    x_.setZero();
    x_.template head<M>() = z;
  }
  // P = F P F^T + Q with F = [I I; 0 I] on the (position, velocity) pairs, done as the row and column
  // additions it amounts to (the same sums as the matrix product, whose other terms are exact zeros).
  void predict() {
    for (int i = 0; i < kVelocities; ++i)
      x_(i) += x_(M + i);
    for (int i = 0; i < kVelocities; ++i)
      P_.row(i) += P_.row(M + i);
    for (int j = 0; j < kVelocities; ++j)
      P_.col(j) += P_.col(M + j);
    P_.diagonal() += process_noise();
  }
  // One observation; replays the virtual path first when the previous update(s) had none.
  void update(const Meas& z) {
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
  // A frame without observation: the first one after an observation freezes the state for the re-update.
  void update_missing() {
    if (observed_) {
      has_saved_ = true;
      saved_x_ = x_;
      saved_P_ = P_;
    }
    observed_ = false;
    ++missing_since_obs_;
  }
  [[nodiscard]] const State& x() const { return x_; }
  State& x() { return x_; }
  [[nodiscard]] const Cov& P() const { return P_; }

  struct Raw {
    State x = State::Zero();
    Cov P = Cov::Identity();
    bool observed = false;
    bool has_saved = false;
    State saved_x = State::Zero();
    Cov saved_P = Cov::Identity();
    Meas last_z = Meas::Zero();  // last observation of the reference's history
    int missing_since_obs = 0;   // update calls without observation since last_z
    bool has_last_z = false;
  };
  [[nodiscard]] Raw raw() const {
    return Raw{x_, P_, observed_, has_saved_, saved_x_, saved_P_, last_z_, missing_since_obs_, has_last_z_};
  }
  void set_raw(const Raw& r) {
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

 private:
  using Gain = Eigen::Matrix<double, kStates, M>;
  using MeasCov = Eigen::Matrix<double, M, M>;
  // Diagonal of Q: OC-SORT scales the last velocity (area), Hybrid-SORT the last two (area, confidence), then
  // all velocities. Shared by all filters (they are copied around, so no per-filter copies).
  static const State& process_noise() {
    static const State q = [] {
      State d = State::Ones();
      for (int k = 0; k < kVelocities - 2; ++k)
        d(kStates - 1 - k) *= 0.01;
      d.template tail<kVelocities>() *= 0.01;
      return d;
    }();
    return q;
  }
  static const MeasCov& measurement_noise() {
    static const MeasCov r = [] {
      MeasCov m = MeasCov::Identity();
      m.template bottomRightCorner<M - 2, M - 2>() *= 10.0;
      return m;
    }();
    return r;
  }
  void correct(const Meas& z) {
    const MeasCov& R_ = measurement_noise();
    const Meas y = z - x_.template head<M>();
    const Gain pht = P_.template leftCols<M>();
    const MeasCov s = pht.template topRows<M>() + R_;
    const Gain k = pht * s.inverse();
    x_ = x_ + k * y;
    Cov i_kh = Cov::Identity();
    i_kh.template leftCols<M>() -= k;
    P_ = i_kh * P_ * i_kh.transpose() + k * R_ * k.transpose();
  }
  // Linear path from the last observation to z over the gap (w, h interpolated; confidence too for M = 5),
  // replayed from the frozen state with predict/update, as the reference's unfreeze does.
  void replay_virtual_path(const Meas& z_new) {
    x_ = saved_x_;
    P_ = saved_P_;
    has_saved_ = false;
    const Meas z_old = last_z_;
    const double w1 = std::sqrt(z_old(2) * z_old(kRatio));
    const double h1 = std::sqrt(z_old(2) / z_old(kRatio));
    const double w2 = std::sqrt(z_new(2) * z_new(kRatio));
    const double h2 = std::sqrt(z_new(2) / z_new(kRatio));
    const int gap = missing_since_obs_ + 1;
    const double dx = (z_new(0) - z_old(0)) / gap;
    const double dy = (z_new(1) - z_old(1)) / gap;
    const double dw = (w2 - w1) / gap;
    const double dh = (h2 - h1) / gap;
    Meas virtual_box = z_new;
    for (int i = 0; i < gap; ++i) {
      const double w = w1 + (i + 1) * dw;
      const double h = h1 + (i + 1) * dh;
      virtual_box(0) = z_old(0) + (i + 1) * dx;
      virtual_box(1) = z_old(1) + (i + 1) * dy;
      virtual_box(2) = w * h;
      if constexpr (M == 5) virtual_box(3) = z_old(3) + (i + 1) * ((z_new(3) - z_old(3)) / gap);
      virtual_box(kRatio) = w / h;
      correct(virtual_box);
      if (i != gap - 1) predict();
    }
    last_z_ = virtual_box;
  }

  State x_ = State::Zero();
  Cov P_ = Cov::Identity();
  bool observed_ = false;
  bool has_saved_ = false;
  State saved_x_ = State::Zero();
  Cov saved_P_ = Cov::Identity();
  Meas last_z_ = Meas::Zero();
  bool has_last_z_ = false;
  int missing_since_obs_ = 0;
};

using SortKalman7 = SortKalman<4>;
using SortKalman9 = SortKalman<5>;

// (cx, cy, s, r) of a corner box, r = w / (h + 1e-6) as OC-SORT computes it.
Vector4 sort_measurement(double x1, double y1, double x2, double y2);
// Corner box of a SORT-family state (w = sqrt(s r), h = s / w, r at `ratio_index`); NaN when degenerate.
template <typename StateVector>
void sort_state_to_corners(const StateVector& x, int ratio_index, double& x1, double& y1, double& x2,
                           double& y2) {
  const double w = std::sqrt(x(2) * x(ratio_index));
  const double h = x(2) / w;
  x1 = x(0) - w / 2.0;
  y1 = x(1) - h / 2.0;
  x2 = x(0) + w / 2.0;
  y2 = x(1) + h / 2.0;
}

}  // namespace usvt::track
