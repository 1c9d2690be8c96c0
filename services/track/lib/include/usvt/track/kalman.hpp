#pragma once
// Constant-velocity Kalman filters of the reference trackers, each reproducing its reference's noise model
// and update equations (dt = 1 frame):
//   BoxKalman8 with kXyah: ByteTrack  [cx, cy, a, h, vcx, vcy, va, vh], noise scaled by h.
//   BoxKalman8 with kXywh: BoT-SORT   [cx, cy, w, h, vcx, vcy, vw, vh], noise scaled by w (x, w) and h (y,
//   h). SortKalman7:           OC-SORT    [cx, cy, s, r, vcx, vcy, vs] (s = area, r = w / h), filterpy
//   equations with
//                          the observation-centric re-update (freeze on the first missed frame, replay a
//                          linear virtual path when observed again).

#include <Eigen/Core>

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
// State indices of SortKalman7.
enum SortStateIndex : int {
  kSortCx = 0,
  kSortCy = 1,
  kSortArea = 2,
  kSortRatio = 3,
  kSortVcx = 4,
  kSortVcy = 5,
  kSortVarea = 6
};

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

// filterpy-style 7-state filter of OC-SORT.
class SortKalman7 {
 public:
  SortKalman7();
  // Sets the state from a corner box (x1, y1, x2, y2).
  void initiate(double x1, double y1, double x2, double y2);
  void predict();
  // One observation (cx, cy, s, r); replays the virtual path first when the previous update(s) had none.
  void update(const Vector4& z);
  // A frame without observation.
  void update_missing();

  [[nodiscard]] const Vector7& x() const { return x_; }
  Vector7& x() { return x_; }
  [[nodiscard]] const Matrix7& P() const { return P_; }

  // Raw state for snapshots.
  struct Raw {
    Vector7 x;
    Matrix7 P;
    bool observed = false;
    bool has_saved = false;
    Vector7 saved_x;
    Matrix7 saved_P;
    Vector4 last_z;             // last real observation
    int missing_since_obs = 0;  // update calls without observation since last_z
    bool has_last_z = false;
  };
  [[nodiscard]] Raw raw() const;
  void set_raw(const Raw& raw);

 private:
  void correct(const Vector4& z);
  void replay_virtual_path(const Vector4& z_new);

  Vector7 x_ = Vector7::Zero();
  Matrix7 P_ = Matrix7::Identity();
  Matrix7 Q_ = Matrix7::Identity();
  Eigen::Matrix4d R_ = Eigen::Matrix4d::Identity();
  bool observed_ = false;
  bool has_saved_ = false;
  Vector7 saved_x_ = Vector7::Zero();
  Matrix7 saved_P_ = Matrix7::Identity();
  Vector4 last_z_ = Vector4::Zero();
  bool has_last_z_ = false;
  int missing_since_obs_ = 0;
};

// (cx, cy, s, r) of a corner box, r = w / (h + 1e-6) as OC-SORT computes it.
Vector4 sort_measurement(double x1, double y1, double x2, double y2);
// Corner box of a SortKalman7 state (w = sqrt(s r), h = s / w); NaN when the state is degenerate.
void sort_state_to_corners(const Vector7& x, double& x1, double& y1, double& x2, double& y2);

}  // namespace usvt::track
