#include "usvt/geometry/geodesy.hpp"

#include <cmath>

#include "usvt/geometry/angles.hpp"
namespace usvt::geometry {
namespace {

// WGS-84 ellipsoid.
constexpr double kSemiMajorM = 6378137.0;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEccentricity2 = kFlattening * (2.0 - kFlattening);

double prime_vertical_radius(double sin_lat) {
  return kSemiMajorM / std::sqrt(1.0 - kEccentricity2 * sin_lat * sin_lat);
}

}  // namespace

Eigen::Vector3d geodetic_to_ecef(double latitude_deg, double longitude_deg, double altitude_m) {
  const double lat = latitude_deg * kDegToRad;
  const double lon = longitude_deg * kDegToRad;
  const double sin_lat = std::sin(lat);
  const double cos_lat = std::cos(lat);
  const double n = prime_vertical_radius(sin_lat);
  return {(n + altitude_m) * cos_lat * std::cos(lon), (n + altitude_m) * cos_lat * std::sin(lon),
          (n * (1.0 - kEccentricity2) + altitude_m) * sin_lat};
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d& ecef_m) {
  const double p = std::hypot(ecef_m.x(), ecef_m.y());
  Geodetic out;
  out.longitude_deg = std::atan2(ecef_m.y(), ecef_m.x()) * kRadToDeg;
  // Fixed-point iteration on the latitude; converges to well below a millimetre in a few steps away
  // from the poles (where p is tiny the first guess is already exact enough).
  double lat = std::atan2(ecef_m.z(), p * (1.0 - kEccentricity2));
  double height = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double sin_lat = std::sin(lat);
    const double n = prime_vertical_radius(sin_lat);
    height = std::abs(std::cos(lat)) > 1e-12 ? p / std::cos(lat) - n
                                             : std::abs(ecef_m.z()) - n * (1.0 - kEccentricity2);
    lat = std::atan2(ecef_m.z(), p * (1.0 - kEccentricity2 * n / (n + height)));
  }
  out.latitude_deg = lat * kRadToDeg;
  out.altitude_m = height;
  return out;
}

LocalEnuFrame::LocalEnuFrame(double latitude_deg, double longitude_deg, double altitude_m)
    : anchor_{latitude_deg, longitude_deg, altitude_m},
      anchor_ecef_(geodetic_to_ecef(latitude_deg, longitude_deg, altitude_m)) {
  const double lat = latitude_deg * kDegToRad;
  const double lon = longitude_deg * kDegToRad;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  ecef_to_enu_ << -so, co, 0.0,  //
      -sl * co, -sl * so, cl,    //
      cl * co, cl * so, sl;
}

Eigen::Vector3d LocalEnuFrame::to_enu(double latitude_deg, double longitude_deg, double altitude_m) const {
  return ecef_to_enu(geodetic_to_ecef(latitude_deg, longitude_deg, altitude_m));
}

Eigen::Vector3d LocalEnuFrame::ecef_to_enu(const Eigen::Vector3d& ecef_m) const {
  return ecef_to_enu_ * (ecef_m - anchor_ecef_);
}

Geodetic LocalEnuFrame::to_geodetic(const Eigen::Vector3d& enu_m) const {
  return ecef_to_geodetic(anchor_ecef_ + ecef_to_enu_.transpose() * enu_m);
}

}  // namespace usvt::geometry
