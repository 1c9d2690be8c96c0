#pragma once
// The one definition of pi and of the degree <-> radian factors, for every library and tool.

namespace usvt::geometry {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace usvt::geometry
