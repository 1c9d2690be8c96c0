#pragma once
// World-frame state of a track (docs/fusion.md, "World-frame state"): a constant-velocity Kalman filter on
// the centroids of the track's radar clusters. With the ego pose the filter runs in the pose's local ENU
// frame, so its velocity is over ground (speed and course) and the positions become latitude / longitude when
// the ENU anchor is known; without a pose it runs in the radar frame (relative to the ego) and serves only
// as a position gate. Clusters outside its gate are outliers (a neighbour's or the bank's cluster): they do
// not move the filter, and a run of them restarts it.

#include <array>
#include <cstdint>
#include <optional>

#include "usvt/geometry/geodesy.hpp"
#include "usvt/track/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

enum class StateFrame : std::uint8_t { kNone = 0, kRadar = 1, kEnu = 2 };

// The frame a tracker step's radar positions are filtered in, from that step's ego pose.
struct FrameGeometry {
  StateFrame frame = StateFrame::kRadar;
  double east_m = 0.0, north_m = 0.0;          // ego position (kEnu)
  double cos_a = 1.0, sin_a = 0.0;             // rotation radar -> ENU (kEnu)
  std::optional<geometry::LocalEnuFrame> enu;  // for latitude / longitude
  double up_m = 0.0;
};

// kEnu when the pose has position and attitude; the radar frame is the body frame turned by
// radar_yaw_in_body_deg about z (only the heading is used: positions on the water).
FrameGeometry frame_geometry(const EgoPose& ego, double radar_yaw_in_body_deg);

// Radar-frame (x forward, y left) point -> the filter frame of `geo`.
std::array<double, 2> to_state_frame(const FrameGeometry& geo, double x_m, double y_m);

struct WorldFilter {
  StateFrame frame = StateFrame::kNone;  // kNone: not started
  std::uint32_t step = 0;                // tracker step of the state
  std::array<double, 4> x{};             // position x, y [m], velocity x, y [m/s]
  std::array<double, 16> p{};            // covariance, row-major
  std::uint32_t updates = 0;             // clusters taken since the start
  std::uint32_t misses = 0;              // outliers in a row
  double range_m = 0.0;                  // of the last cluster taken
};

// Squared Mahalanobis distance of a cluster at `xy` (filter frame, range `range_m`) from the filter predicted
// to `step`; negative when the filter is not started, in another frame, or too young to gate (< 2 updates).
double world_filter_distance(const WorldFilter& f, const std::array<double, 2>& xy, double range_m,
                             std::uint32_t step, double rate_hz, StateFrame frame,
                             const FusionConfig& config);

// Takes a cluster at `xy`: starts the filter (not started, other frame, or the outlier run reached
// position_reset_misses), updates it (inside the gate), or counts an outlier. True when it moved the filter.
bool world_filter_observe(WorldFilter& f, const std::array<double, 2>& xy, double range_m, std::uint32_t step,
                          double rate_hz, StateFrame frame, const FusionConfig& config);

// The output state at `step` (predicted from the last update), when the filter is in ENU, has at least two
// updates and its last one is at most coast_max_s old.
void world_filter_fill(const WorldFilter& f, std::uint32_t step, double rate_hz, const FrameGeometry& geo,
                       const FusionConfig& config, TrackWorld& out);

}  // namespace usvt::track
