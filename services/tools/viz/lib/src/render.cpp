#include "usvt/viz/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "usvt/geometry/angles.hpp"
namespace usvt::viz {

namespace {

constexpr std::array<const char*, 3> kClassLabels{"ship", "boat", "vessel"};

cv::Point to_point(double x, double y, double scale) {
  return {static_cast<int>(std::lround(x * scale)), static_cast<int>(std::lround(y * scale))};
}

double box_iou(const BoxTlwh& a, const BoxTlwh& b) {
  const double w = std::min(a.right(), b.right()) - std::max(a.left, b.left);
  const double h = std::min(a.bottom(), b.bottom()) - std::max(a.top, b.top);
  if (w <= 0 || h <= 0) return 0.0;
  const double inter = w * h;
  return inter / (a.width * a.height + b.width * b.height - inter);
}

}  // namespace

cv::Scalar id_colour(int id) {
  if (id < 0) return {160, 160, 160};
  // Golden-angle hue steps give neighbouring ids distant hues.
  const double hue = std::fmod(static_cast<double>(id) * 137.508, 360.0);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue / 2.0, 220, 255));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

cv::Scalar range_colour(double range_m, double max_range_m) {
  const double t = std::clamp(max_range_m > 0 ? range_m / max_range_m : 0.0, 0.0, 1.0);
  // Piecewise linear jet: blue -> cyan -> yellow -> red.
  const auto ramp = [&](double centre) { return std::clamp(1.5 - std::fabs(4.0 * t - centre), 0.0, 1.0); };
  return {255.0 * ramp(1.0), 255.0 * ramp(2.0), 255.0 * ramp(3.0)};
}

int power_radius(double power_db, const RenderStyle& style) {
  const double span = style.max_power_db - style.min_power_db;
  const double t = span > 0 ? std::clamp((power_db - style.min_power_db) / span, 0.0, 1.0) : 0.0;
  return style.min_radius_px +
         static_cast<int>(std::lround(t * static_cast<double>(style.max_radius_px - style.min_radius_px)));
}

const char* class_label(int class_id) {
  return class_id >= 0 && class_id < static_cast<int>(kClassLabels.size())
             ? kClassLabels[static_cast<std::size_t>(class_id)]
             : "";
}

void draw_boxes(cv::Mat& image, const std::vector<VizBox>& boxes, const RenderStyle& style, double scale) {
  for (const auto& b : boxes) {
    const cv::Scalar colour = id_colour(b.id);
    const cv::Point tl = to_point(b.box.left, b.box.top, scale);
    const cv::Point br = to_point(b.box.right(), b.box.bottom(), scale);
    cv::rectangle(image, tl, br, colour, style.box_thickness_px, cv::LINE_8);
    std::string label = b.id >= 0 ? std::to_string(b.id) : "";
    const std::string cls = class_label(b.class_id);
    if (!cls.empty()) label += (label.empty() ? "" : " ") + cls;
    if (label.empty()) continue;
    int baseline = 0;
    const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, style.font_scale, 1, &baseline);
    const int top = std::max(0, tl.y - text.height - 6);
    cv::rectangle(image, cv::Point(tl.x, top), cv::Point(tl.x + text.width + 4, top + text.height + 6),
                  colour, cv::FILLED);
    cv::putText(image, label, cv::Point(tl.x + 2, top + text.height + 2), cv::FONT_HERSHEY_SIMPLEX,
                style.font_scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
}

int draw_radar_points(cv::Mat& image, const std::vector<RadarPoint>& points, const RenderStyle& style,
                      double scale) {
  int drawn = 0;
  // Far points first so near ones stay on top.
  std::vector<const RadarPoint*> order;
  for (const auto& p : points) {
    if ((p.flags & kPointHasUv) == 0 || (p.flags & (kPointBehindCamera | kPointOutsideImage)) != 0) continue;
    order.push_back(&p);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const RadarPoint* a, const RadarPoint* b) { return a->range_m > b->range_m; });
  for (const auto* p : order) {
    const cv::Point centre = to_point(p->u_px, p->v_px, scale);
    if (centre.x < 0 || centre.y < 0 || centre.x >= image.cols || centre.y >= image.rows) continue;
    // Radii shrink with the image, but less than it, so points stay visible on small pictures.
    const double shrink = std::clamp(scale, 0.5, 1.0);
    const int radius = std::max(1, static_cast<int>(std::lround(power_radius(p->power_db, style) * shrink)));
    cv::circle(image, centre, radius, range_colour(p->range_m, style.max_range_m), cv::FILLED, cv::LINE_AA);
    ++drawn;
  }
  return drawn;
}

void draw_caption(cv::Mat& image, const std::string& text, double font_scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline);
  cv::rectangle(image, cv::Point(0, 0), cv::Point(size.width + 12, size.height + 12), cv::Scalar(0, 0, 0),
                cv::FILLED);
  cv::putText(image, text, cv::Point(6, size.height + 6), cv::FONT_HERSHEY_SIMPLEX, font_scale,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::Mat side_by_side(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat r = right;
  if (right.rows != left.rows && right.rows > 0) {
    cv::resize(
        right, r,
        cv::Size(static_cast<int>(std::lround(right.cols * static_cast<double>(left.rows) / right.rows)),
                 left.rows));
  }
  cv::Mat out;
  cv::hconcat(left, r, out);
  return out;
}

cv::Mat render_bev(const std::vector<RadarPoint>& points, const std::vector<int>& labels,
                   const std::vector<RadarCluster>& clusters, const std::vector<BevTrack>& tracks,
                   const BevStyle& style) {
  cv::Mat image(style.height_px, style.width_px, CV_8UC3, cv::Scalar(30, 30, 30));
  const double px_per_m = (style.height_px - 20) / style.max_range_m;
  const cv::Point ego(style.width_px / 2, style.height_px - 10);
  const auto to_px = [&](double x_m, double y_m) {
    return cv::Point(ego.x - static_cast<int>(std::lround(y_m * px_per_m)),
                     ego.y - static_cast<int>(std::lround(x_m * px_per_m)));
  };
  for (double r = style.ring_step_m; r <= style.max_range_m + 1e-9; r += style.ring_step_m) {
    const int radius = static_cast<int>(std::lround(r * px_per_m));
    cv::circle(image, ego, radius, cv::Scalar(70, 70, 70), 1, cv::LINE_AA);
    cv::putText(image, std::to_string(static_cast<int>(r)) + " m", cv::Point(ego.x + 4, ego.y - radius + 12),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  }
  // Radar field of view (110 deg).
  for (const double side : {-1.0, 1.0}) {
    const double a = side * 55.0 * geometry::kPi / 180.0;
    cv::line(image, ego, to_px(style.max_range_m * std::cos(a), style.max_range_m * std::sin(a)),
             cv::Scalar(70, 70, 70), 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int label = i < labels.size() ? labels[i] : -1;
    const cv::Scalar colour = label >= 0 ? id_colour(label + 1000) : cv::Scalar(110, 110, 110);
    cv::circle(image, to_px(points[i].x_m, points[i].y_m), label >= 0 ? 2 : 1, colour, cv::FILLED);
  }
  for (const auto& c : clusters) {
    const cv::Point centre = to_px(c.centroid_x_m, c.centroid_y_m);
    cv::drawMarker(image, centre, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 8, 1);
    if ((c.flags & kClusterVelocityValid) != 0) {
      // Velocity arrow: 5 s of motion.
      const cv::Point tip =
          to_px(c.centroid_x_m + 5.0 * c.velocity_x_mps, c.centroid_y_m + 5.0 * c.velocity_y_mps);
      cv::arrowedLine(image, centre, tip, cv::Scalar(255, 255, 255), 1, cv::LINE_AA, 0, 0.3);
    }
  }
  for (const auto& t : tracks) {
    const cv::Point at = to_px(t.x_m, t.y_m);
    const cv::Scalar colour = id_colour(t.id);
    cv::circle(image, at, 7, colour, 2, cv::LINE_AA);
    std::string label = std::to_string(t.id);
    const std::string cls = class_label(t.class_id);
    if (!cls.empty()) label += " " + cls;
    if (t.speed_mps >= 0.0) {
      char speed[32];
      std::snprintf(speed, sizeof speed, " %.1f m/s", t.speed_mps);
      label += speed;
    }
    cv::putText(image, label, cv::Point(at.x + 9, at.y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
                cv::LINE_AA);
  }
  cv::drawMarker(image, ego, cv::Scalar(0, 255, 255), cv::MARKER_TRIANGLE_UP, 12, 2);
  return image;
}

std::vector<BevTrack> place_tracks(const std::vector<VizBox>& boxes,
                                   const std::vector<RadarCluster>& clusters) {
  std::vector<BevTrack> placed;
  for (const auto& b : boxes) {
    const RadarCluster* best = nullptr;
    double best_iou = -1.0;
    for (const auto& c : clusters) {
      if ((c.flags & kClusterImageBoxValid) == 0) continue;
      const double cx = c.image_box.center_x();
      const double cy = c.image_box.top + 0.5 * c.image_box.height;
      if (cx < b.box.left || cx > b.box.right() || cy < b.box.top || cy > b.box.bottom()) continue;
      const double iou = box_iou(c.image_box, b.box);
      if (iou > best_iou) {
        best_iou = iou;
        best = &c;
      }
    }
    if (best != nullptr) placed.push_back({b.id, b.class_id, best->centroid_x_m, best->centroid_y_m});
  }
  return placed;
}

std::vector<BevTrack> place_tracks_by_radar(const std::vector<VizBox>& boxes,
                                            const std::vector<dataset::TrackRadarRow>& rows) {
  std::vector<BevTrack> placed;
  for (const auto& r : rows) {
    if (!r.position_valid) continue;
    BevTrack t;
    t.id = static_cast<int>(r.id);
    for (const auto& b : boxes)
      if (b.id == t.id) t.class_id = b.class_id;
    t.x_m = r.x_m;
    t.y_m = r.y_m;
    if (r.world.valid) t.speed_mps = r.world.speed_mps;
    placed.push_back(t);
  }
  return placed;
}

Status VideoSink::open(const std::string& path, double fps, cv::Size size) {
  size_ = size;
  const bool mp4 = std::filesystem::path(path).extension() == ".mp4";
  if (mp4) {
    for (const char* code : {"mp4v", "avc1"}) {
      if (writer_.open(path, cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]), fps, size) &&
          writer_.isOpened()) {
        path_ = path;
        fourcc_ = code;
        return Status::ok();
      }
    }
  }
  const std::string avi = std::filesystem::path(path).replace_extension(".avi").string();
  if (writer_.open(avi, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size) && writer_.isOpened()) {
    path_ = avi;
    fourcc_ = "MJPG";
    fell_back_ = mp4;
    return Status::ok();
  }
  return Status(StatusCode::kIoError, path + ": no video writer opens (tried mp4v, avc1, MJPG)");
}

Status VideoSink::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) return Status(StatusCode::kIoError, "video writer not open");
  if (frame.size() != size_) {
    cv::Mat resized;
    cv::resize(frame, resized, size_);
    writer_.write(resized);
  } else {
    writer_.write(frame);
  }
  return Status::ok();
}

void VideoSink::close() {
  writer_.release();
}

}  // namespace usvt::viz
