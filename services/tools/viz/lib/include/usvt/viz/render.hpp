#pragma once
// Drawing of sequences for the docs and for inspection (usvt-viz): boxes with ids and classes, radar points
// projected into the image (colour = range, radius = power, as in the paper's figures), a bird's-eye view
// of radar points, clusters and tracks, side-by-side panels, and video output with a codec fallback.

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "usvt/common/status.hpp"
#include "usvt/dataset/track_radar_csv.hpp"
#include "usvt/types/geometry.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::viz {

struct RenderStyle {
  double max_range_m = 200.0;  // range at the red end of the colour map [m]
  double min_power_db = 0.0;   // radius grows from min_radius_px at this power ...
  double max_power_db = 30.0;  // ... to max_radius_px at this one [dB]
  int min_radius_px = 2;
  int max_radius_px = 8;
  int box_thickness_px = 2;
  double font_scale = 0.55;
};

// A box to draw: a gt object or a track. class_id 0-based (ship, boat, vessel), -1 none; id -1 none.
struct VizBox {
  BoxTlwh box;
  int id = -1;
  int class_id = -1;
};

// Stable, well separated colour per id (BGR); grey for id < 0.
cv::Scalar id_colour(int id);
// Jet colour map: blue at 0 m, red at max_range_m (BGR).
cv::Scalar range_colour(double range_m, double max_range_m);
// Point radius for a power, linear between the style's bounds, clamped.
int power_radius(double power_db, const RenderStyle& style);
const char* class_label(int class_id);  // "ship", "boat", "vessel", "" for -1

// Rectangle and an "id class" label above it. Boxes are in full-resolution pixels, `scale` maps them onto
// `image` (image width / original width).
void draw_boxes(cv::Mat& image, const std::vector<VizBox>& boxes, const RenderStyle& style,
                double scale = 1.0);
// Points with a valid projection (kPointHasUv, not behind the camera, inside the image) as filled circles
// (radius shrunk by the scale, at most by half).
// Returns the number drawn.
int draw_radar_points(cv::Mat& image, const std::vector<RadarPoint>& points, const RenderStyle& style,
                      double scale = 1.0);
// A caption bar at the top left.
void draw_caption(cv::Mat& image, const std::string& text, double font_scale = 0.6);
// Two images next to each other (the right one resized to the left one's height).
cv::Mat side_by_side(const cv::Mat& left, const cv::Mat& right);

// Bird's-eye view: ego at the bottom centre, radar x (forward) up, y (left) to the left.
struct BevStyle {
  int width_px = 480;
  int height_px = 480;
  double max_range_m = 200.0;  // forward extent of the view [m]
  double ring_step_m = 50.0;
};
// A track placed in the radar frame (via the cluster that supports its box).
struct BevTrack {
  int id = -1;
  int class_id = -1;
  double x_m = 0.0, y_m = 0.0;
  double speed_mps = -1.0;  // over ground, drawn when >= 0 (the track's world-frame state)
};
// `labels[i]` is the cluster label of points[i] (-1 noise), as Clusterer::cluster_points returns them; an
// empty `labels` draws every point grey.
cv::Mat render_bev(const std::vector<RadarPoint>& points, const std::vector<int>& labels,
                   const std::vector<RadarCluster>& clusters, const std::vector<BevTrack>& tracks,
                   const BevStyle& style);
// For each box, the cluster whose image-box centre lies inside it (largest image-box IoU wins); boxes
// without one are not placed.
std::vector<BevTrack> place_tracks(const std::vector<VizBox>& boxes,
                                   const std::vector<RadarCluster>& clusters);
// The tracks of a frame placed where the tracker puts them (usvt-run's <seq>.radar.csv rows of that frame
// with a radar position; class from the frame's boxes of the same id).
std::vector<BevTrack> place_tracks_by_radar(const std::vector<VizBox>& boxes,
                                            const std::vector<dataset::TrackRadarRow>& rows);

// Video output: tries MP4 (fourcc mp4v, then avc1) for a ".mp4" path, else or on failure Motion-JPEG in an
// ".avi" next to it. kIoError when no writer opens.
class VideoSink {
 public:
  [[nodiscard]] Status open(const std::string& path, double fps, cv::Size size);
  [[nodiscard]] Status write(const cv::Mat& frame);
  void close();
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& fourcc() const { return fourcc_; }
  [[nodiscard]] bool fell_back() const { return fell_back_; }

 private:
  cv::VideoWriter writer_;
  std::string path_;
  std::string fourcc_;
  cv::Size size_;
  bool fell_back_ = false;
};

}  // namespace usvt::viz
