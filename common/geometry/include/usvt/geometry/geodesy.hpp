#pragma once
// WGS-84 geodesy: geodetic <-> Earth-centred Earth-fixed, and a local east-north-up tangent frame at an
// anchor (the frame the ego pose is given in, anchored at the first valid GPS fix).

#include <Eigen/Core>

namespace usvt::geometry {

// Geodetic (latitude, longitude [deg], ellipsoidal height [m]) -> ECEF [m].
Eigen::Vector3d geodetic_to_ecef(double latitude_deg, double longitude_deg, double altitude_m);

struct Geodetic {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};
// ECEF [m] -> geodetic (iterative; sub-millimetre near the Earth's surface).
Geodetic ecef_to_geodetic(const Eigen::Vector3d& ecef_m);

class LocalEnuFrame {
 public:
  LocalEnuFrame(double latitude_deg, double longitude_deg, double altitude_m);
  [[nodiscard]] Eigen::Vector3d to_enu(double latitude_deg, double longitude_deg, double altitude_m) const;
  [[nodiscard]] Eigen::Vector3d ecef_to_enu(const Eigen::Vector3d& ecef_m) const;
  // The inverse of to_enu.
  [[nodiscard]] Geodetic to_geodetic(const Eigen::Vector3d& enu_m) const;
  [[nodiscard]] const Geodetic& anchor() const { return anchor_; }

 private:
  Geodetic anchor_;
  Eigen::Vector3d anchor_ecef_;
  Eigen::Matrix3d ecef_to_enu_;  // rotation
};

}  // namespace usvt::geometry
