#include "usvt/sim/view.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace usvt::sim {

namespace {

// Body (x fwd, y left, z up) -> camera optical (x right, y down, z fwd).
Eigen::Matrix3d body_to_optical() {
  Eigen::Matrix3d c;
  c << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return c;
}

std::vector<cv::Point> to_cv(const std::vector<Eigen::Vector2d>& polygon, double offset_x, double offset_y) {
  constexpr double kShiftScale = 16.0;  // 4 fractional bits
  constexpr double kLimit = 1.0e7;
  std::vector<cv::Point> out;
  out.reserve(polygon.size());
  for (const auto& p : polygon) {
    const double x = std::max(-kLimit, std::min(kLimit, (p.x() - offset_x) * kShiftScale));
    const double y = std::max(-kLimit, std::min(kLimit, (p.y() - offset_y) * kShiftScale));
    out.emplace_back(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  }
  return out;
}

void fill(cv::Mat& mask, const std::vector<Eigen::Vector2d>& polygon, double ox, double oy, int value) {
  if (polygon.size() < 3) return;
  const auto pts = to_cv(polygon, ox, oy);
  cv::fillConvexPoly(mask, pts.data(), static_cast<int>(pts.size()), cv::Scalar(value), cv::LINE_8, 4);
}

bool boxes_overlap(const BoxTlwh& a, const BoxTlwh& b) {
  return a.left < b.right() && b.left < a.right() && a.top < b.bottom() && b.top < a.bottom();
}

std::vector<Eigen::Vector3d> to_camera(const std::vector<Eigen::Vector3d>& body_points,
                                       const Eigen::Isometry3d& body_to_w,
                                       const Eigen::Isometry3d& w_to_cam) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(body_points.size());
  const Eigen::Isometry3d t = w_to_cam * body_to_w;
  for (const auto& p : body_points)
    out.push_back(t * p);
  return out;
}

std::vector<Eigen::Vector3d> box_w(double x0, double x1, double y0, double y1, double z0, double z1) {
  return {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
          {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
}

}  // namespace

SensorRig::SensorRig(Calibration calibration, geometry::CameraModel camera, Eigen::Vector3d camera_mount,
                     Eigen::Vector3d radar_mount)
    : calibration_(std::move(calibration)),
      camera_(std::move(camera)),
      camera_mount_(std::move(camera_mount)),
      radar_mount_(std::move(radar_mount)) {}

Expected<SensorRig> SensorRig::make(const Scenario& s) {
  Calibration calib;
  calib.source = "usvt-sim scenario " + s.name;
  calib.image_width_px = static_cast<std::uint32_t>(s.camera.width_px);
  calib.image_height_px = static_cast<std::uint32_t>(s.camera.height_px);
  const double w = s.camera.width_px;
  const double h = s.camera.height_px;
  const double f = 0.5 * w / std::tan(0.5 * s.camera.hfov_deg * Rng::kPi / 180.0);
  calib.camera_matrix = {f, 0.0, 0.5 * w, 0.0, f, 0.5 * h, 0.0, 0.0, 1.0};
  calib.distortion = s.camera.distortion;
  const Eigen::Vector3d camera_mount(0.0, 0.0, s.camera.mount_height_m);
  const Eigen::Vector3d radar_mount =
      camera_mount +
      Eigen::Vector3d(s.radar.mount_offset_m[0], s.radar.mount_offset_m[1], s.radar.mount_offset_m[2]);
  const Eigen::Matrix3d c = body_to_optical();
  const Eigen::Vector3d t = c * (radar_mount - camera_mount);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k)
      calib.radar_to_camera[static_cast<std::size_t>(r * 4 + k)] = c(r, k);
    calib.radar_to_camera[static_cast<std::size_t>(r * 4 + 3)] = t[r];
  }
  calib.radar_to_camera[15] = 1.0;
  calib.radar_time_offset_ns = s.radar.offset_in_calibration
                                   ? static_cast<std::int64_t>(std::llround(s.radar.time_offset_ms * 1e6))
                                   : 0;
  auto model = geometry::CameraModel::from_calibration(calib);
  if (!model) return model.status();
  return SensorRig(calib, std::move(*model), camera_mount, radar_mount);
}

Eigen::Isometry3d SensorRig::world_to_camera(const BodyPose& ego) const {
  Eigen::Isometry3d body_to_w = Eigen::Isometry3d::Identity();
  body_to_w.linear() = ego.rotation();
  body_to_w.translation() = ego.position_m;
  Eigen::Isometry3d cam_to_body = Eigen::Isometry3d::Identity();
  cam_to_body.linear() = body_to_optical().transpose();
  cam_to_body.translation() = camera_mount_;
  return (body_to_w * cam_to_body).inverse();
}

Eigen::Isometry3d SensorRig::world_to_radar(const BodyPose& ego) const {
  Eigen::Isometry3d body_to_w = Eigen::Isometry3d::Identity();
  body_to_w.linear() = ego.rotation();
  body_to_w.translation() = ego.position_m;
  Eigen::Isometry3d radar_to_body = Eigen::Isometry3d::Identity();
  radar_to_body.translation() = radar_mount_;
  return (body_to_w * radar_to_body).inverse();
}

Eigen::Vector2d SensorRig::project(const Eigen::Vector3d& camera_point_m) const {
  const geometry::Projection p = camera_.project_camera_point(camera_point_m);
  return {p.u_px, p.v_px};
}

std::vector<Eigen::Vector2d> project_convex(const SensorRig& rig, const std::vector<Eigen::Vector3d>& pts) {
  constexpr double kNear = SensorRig::kNearPlaneM;
  std::vector<Eigen::Vector3d> clipped;
  clipped.reserve(pts.size() * 2);
  for (const auto& p : pts) {
    if (p.z() >= kNear) clipped.push_back(p);
  }
  if (clipped.empty()) return {};
  if (clipped.size() != pts.size()) {
    // Every segment between two vertices lies inside the convex body, so adding all crossings of the near
    // plane keeps the clipped hull exact.
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (std::size_t j = i + 1; j < pts.size(); ++j) {
        const double zi = pts[i].z() - kNear, zj = pts[j].z() - kNear;
        if ((zi < 0.0) != (zj < 0.0)) {
          const double f = zi / (zi - zj);
          clipped.push_back(pts[i] + f * (pts[j] - pts[i]));
        }
      }
    }
  }
  std::vector<cv::Point2d> image;
  image.reserve(clipped.size());
  for (const auto& p : clipped) {
    const Eigen::Vector2d uv = rig.project(p);
    image.emplace_back(uv.x(), uv.y());
  }
  std::vector<cv::Point2f> image_f(image.begin(), image.end());
  std::vector<cv::Point2f> hull;
  cv::convexHull(image_f, hull);
  std::vector<Eigen::Vector2d> out;
  out.reserve(hull.size());
  for (const auto& p : hull)
    out.emplace_back(p.x, p.y);
  return out;
}

double unlit_visibility_factor(TimeOfDay time) {
  switch (time) {
    case TimeOfDay::kNight:
      return 0.2;
    case TimeOfDay::kNightfall:
      return 0.6;
    case TimeOfDay::kDay:
      return 1.0;
  }
  return 1.0;
}

FrameView compute_frame_view(const World& world, const SensorRig& rig, const Scenario& s, std::uint32_t frame,
                             double t_s) {
  FrameView view;
  view.frame = frame;
  view.t_s = t_s;
  view.ego = world.ego_at(t_s);
  const Eigen::Isometry3d w_to_cam = rig.world_to_camera(view.ego.pose);
  const double width = rig.width_px();
  const double height = rig.height_px();

  const auto& targets = world.targets();
  view.targets.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Target& target = targets[i];
    TargetView& tv = view.targets[i];
    tv.target_index = i;
    tv.id = target.id;
    tv.object_class = target.object_class;
    tv.lit = target.lit;
    const BodyPose pose = world.target_pose(target, t_s);
    Eigen::Isometry3d body_to_w = Eigen::Isometry3d::Identity();
    body_to_w.linear() = pose.rotation();
    body_to_w.translation() = pose.position_m;
    const Eigen::Vector3d centre_cam =
        w_to_cam * (body_to_w * Eigen::Vector3d(0.0, 0.0, 0.5 * target.height_m));
    tv.distance_m = centre_cam.norm();
    tv.depth_m = centre_cam.z();
    double min_u = 1e18, min_v = 1e18, max_u = -1e18, max_v = -1e18;
    for (const auto& part : target.parts) {
      const auto cam_pts = to_camera(part.vertices, body_to_w, w_to_cam);
      PolygonPart pp;
      pp.polygon = project_convex(rig, cam_pts);
      if (pp.polygon.empty()) continue;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& p : cam_pts)
        centre += p;
      pp.depth_m = (centre / static_cast<double>(cam_pts.size())).norm();
      pp.color_bgr = part.color_bgr;
      for (const auto& p : pp.polygon) {
        min_u = std::min(min_u, p.x());
        max_u = std::max(max_u, p.x());
        min_v = std::min(min_v, p.y());
        max_v = std::max(max_v, p.y());
      }
      tv.parts.push_back(std::move(pp));
    }
    if (tv.parts.empty()) continue;
    tv.projected = true;
    // Far parts first, so a near part paints over a far one.
    std::sort(tv.parts.begin(), tv.parts.end(),
              [](const PolygonPart& a, const PolygonPart& b) { return a.depth_m > b.depth_m; });
    tv.full_box = {min_u, min_v, max_u - min_u, max_v - min_v};
    const double l = std::max(0.0, min_u), t = std::max(0.0, min_v);
    const double r = std::min(width, max_u), b = std::min(height, max_v);
    if (r > l && b > t) {
      tv.box = {l, t, r - l, b - t};
      const double full_area = tv.full_box.area();
      tv.in_frame_fraction = full_area > 0.0 ? std::min(1.0, tv.box.area() / full_area) : 0.0;
    }
  }

  const auto& bridges = world.bridges();
  const auto& ww = world.waterway();
  for (const Bridge& b : bridges) {
    BridgeView bv;
    const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
    const double x0 = b.x_m - 0.5 * b.deck_depth_m, x1 = b.x_m + 0.5 * b.deck_depth_m;
    const double y0 = ww.right_bank_y_m - 40.0, y1 = ww.left_bank_y_m + 40.0;
    const std::array<double, 3> deck_color{120, 125, 130};
    const std::array<double, 3> pillar_color{105, 110, 115};
    PolygonPart deck;
    deck.polygon = project_convex(
        rig, to_camera(box_w(x0, x1, y0, y1, b.deck_bottom_m, b.deck_bottom_m + b.deck_thickness_m), identity,
                       w_to_cam));
    deck.color_bgr = deck_color;
    if (!deck.polygon.empty()) bv.parts.push_back(deck);
    // Abutments on both banks up to the deck.
    for (const double side : {ww.left_bank_y_m, ww.right_bank_y_m}) {
      PolygonPart abutment;
      const double ya = side > 0.0 ? side : side - 40.0;
      const double yb = side > 0.0 ? side + 40.0 : side;
      abutment.polygon =
          project_convex(rig, to_camera(box_w(x0, x1, ya, yb, 0.0, b.deck_bottom_m), identity, w_to_cam));
      abutment.color_bgr = pillar_color;
      if (!abutment.polygon.empty()) bv.parts.push_back(abutment);
    }
    for (const double py : b.pillar_y_m) {
      PolygonPart pillar;
      pillar.polygon = project_convex(
          rig,
          to_camera(box_w(b.x_m - 0.35 * b.deck_depth_m, b.x_m + 0.35 * b.deck_depth_m,
                          py - 0.5 * b.pillar_width_m, py + 0.5 * b.pillar_width_m, 0.0, b.deck_bottom_m),
                    identity, w_to_cam));
      pillar.color_bgr = pillar_color;
      if (!pillar.polygon.empty()) bv.parts.push_back(pillar);
    }
    bv.shadow = project_convex(
        rig, to_camera(box_w(x0 - 2.0, x1 + 3.0, ww.right_bank_y_m, ww.left_bank_y_m, 0.0, 0.0), identity,
                       w_to_cam));
    const Eigen::Vector3d centre = w_to_cam * Eigen::Vector3d(b.x_m, 0.5 * (y0 + y1), 0.5 * b.deck_bottom_m);
    bv.depth_m = centre.z();
    view.bridges.push_back(std::move(bv));
  }

  // Occlusion: silhouette pixels of a target within its clipped box that nearer targets or bridges cover.
  const double unlit = unlit_visibility_factor(s.world.time_of_day);
  for (auto& tv : view.targets) {
    if (!tv.projected || tv.box.width <= 0.0 || tv.box.height <= 0.0) continue;
    const int x0 = static_cast<int>(std::floor(tv.box.left));
    const int y0 = static_cast<int>(std::floor(tv.box.top));
    const int x1 = static_cast<int>(std::ceil(tv.box.right()));
    const int y1 = static_cast<int>(std::ceil(tv.box.bottom()));
    cv::Mat mask(std::max(1, y1 - y0), std::max(1, x1 - x0), CV_8UC1, cv::Scalar(0));
    for (const auto& part : tv.parts)
      fill(mask, part.polygon, x0, y0, 255);
    const int own = cv::countNonZero(mask);
    for (const auto& other : view.targets) {
      if (&other == &tv || !other.projected || other.depth_m >= tv.depth_m) continue;
      if (!boxes_overlap(other.full_box, tv.box)) continue;
      for (const auto& part : other.parts)
        fill(mask, part.polygon, x0, y0, 0);
    }
    for (const auto& bv : view.bridges) {
      if (bv.depth_m >= tv.depth_m) continue;
      for (const auto& part : bv.parts)
        fill(mask, part.polygon, x0, y0, 0);
    }
    const int visible = cv::countNonZero(mask);
    tv.occlusion = own > 0 ? 1.0 - static_cast<double>(visible) / static_cast<double>(own) : 0.0;
    tv.visibility = tv.in_frame_fraction * (1.0 - tv.occlusion);
    if (!tv.lit) tv.visibility *= unlit;
    tv.annotated = tv.box.width >= 2.0 && tv.box.height >= 2.0 && tv.depth_m > SensorRig::kNearPlaneM;
  }
  return view;
}

std::vector<Droplet> draw_droplets(const Scenario& s, Rng& rng) {
  std::vector<Droplet> droplets;
  const std::uint32_t frames = s.frame_count();
  const double w = s.camera.width_px, h = s.camera.height_px;
  for (int slot = 0; slot < s.world.lens_droplets; ++slot) {
    std::uint32_t first = 1;
    bool initial = true;
    while (first <= frames) {
      Droplet d;
      d.u_px = rng.uniform(0.05, 0.95) * w;
      d.v_px = rng.uniform(0.05, 0.95) * h;
      d.radius_px = rng.uniform(s.world.droplet_radius_frac[0], s.world.droplet_radius_frac[1]) * w;
      const auto life = std::max<std::uint32_t>(
          1U, static_cast<std::uint32_t>(rng.uniform(s.world.droplet_life_s[0], s.world.droplet_life_s[1]) *
                                         s.camera.fps));
      // Slots start at random points of a droplet's life so they do not all vanish together.
      const std::uint32_t age = initial ? static_cast<std::uint32_t>(rng.uniform(0.0, 1.0) * life) : 0;
      d.first_frame = first;
      d.last_frame = first + life - age;
      droplets.push_back(d);
      first = d.last_frame + 1 + static_cast<std::uint32_t>(rng.uniform(0.0, 1.5) * s.camera.fps);
      initial = false;
    }
  }
  return droplets;
}

}  // namespace usvt::sim
