#include "usvt/sim/render.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace usvt::sim {

namespace {

constexpr double kPi = Rng::kPi;
constexpr int kShift = 4;  // fractional bits of polygon vertices
constexpr double kShiftScale = 16.0;

std::vector<cv::Point> to_points(const std::vector<Eigen::Vector2d>& polygon) {
  constexpr double kLimit = 1.0e7;
  std::vector<cv::Point> out;
  out.reserve(polygon.size());
  for (const auto& p : polygon) {
    out.emplace_back(static_cast<int>(std::lround(std::max(-kLimit, std::min(kLimit, p.x() * kShiftScale)))),
                     static_cast<int>(std::lround(std::max(-kLimit, std::min(kLimit, p.y() * kShiftScale)))));
  }
  return out;
}

cv::Scalar scalar(const cv::Vec3d& c) {
  return {c[0], c[1], c[2]};
}

cv::Vec3d lerp(const cv::Vec3d& a, const cv::Vec3d& b, double f) {
  return a + (b - a) * f;
}

// Fills a convex polygon with `color` blended at `alpha` into `image`, touching only its bounding rectangle.
void blend_polygon(cv::Mat& image, const std::vector<Eigen::Vector2d>& polygon, const cv::Vec3d& color,
                   double alpha) {
  if (polygon.size() < 3) return;
  double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
  for (const auto& p : polygon) {
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  const cv::Rect bounds = cv::Rect(static_cast<int>(std::floor(min_x)), static_cast<int>(std::floor(min_y)),
                                   static_cast<int>(std::ceil(max_x - std::floor(min_x))) + 1,
                                   static_cast<int>(std::ceil(max_y - std::floor(min_y))) + 1) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (bounds.area() <= 0) return;
  cv::Mat roi = image(bounds);
  cv::Mat painted = roi.clone();
  std::vector<Eigen::Vector2d> shifted;
  shifted.reserve(polygon.size());
  for (const auto& p : polygon)
    shifted.emplace_back(p.x() - bounds.x, p.y() - bounds.y);
  const auto pts = to_points(shifted);
  cv::fillConvexPoly(painted, pts.data(), static_cast<int>(pts.size()), scalar(color), cv::LINE_AA, kShift);
  cv::addWeighted(painted, alpha, roi, 1.0 - alpha, 0.0, roi);
}

void fill_polygon(cv::Mat& image, const std::vector<Eigen::Vector2d>& polygon, const cv::Vec3d& color) {
  if (polygon.size() < 3) return;
  const auto pts = to_points(polygon);
  cv::fillConvexPoly(image, pts.data(), static_cast<int>(pts.size()), scalar(color), cv::LINE_AA, kShift);
}

// Adds a soft round glow of `color` (0..255 per channel at the centre) within radius.
void add_glow(cv::Mat& image, const cv::Point2d& centre, double radius, const cv::Vec3d& color,
              double strength) {
  const int r = static_cast<int>(std::ceil(radius));
  const cv::Rect bounds =
      cv::Rect(static_cast<int>(centre.x) - r, static_cast<int>(centre.y) - r, 2 * r + 1, 2 * r + 1) &
      cv::Rect(0, 0, image.cols, image.rows);
  if (bounds.area() <= 0 || radius < 0.5) return;
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y) {
    auto* row = image.ptr<cv::Vec3b>(y);
    for (int x = bounds.x; x < bounds.x + bounds.width; ++x) {
      const double d2 =
          ((x - centre.x) * (x - centre.x) + (y - centre.y) * (y - centre.y)) / (radius * radius);
      if (d2 >= 1.0) continue;
      const double w = strength * (1.0 - d2) * (1.0 - d2);
      for (int c = 0; c < 3; ++c) {
        row[x][c] = cv::saturate_cast<uchar>(row[x][c] + w * color[c]);
      }
    }
  }
}

struct Palette {
  cv::Vec3d sky_top, sky_horizon, water_near, water_far;
  double light;
};

Palette palette(TimeOfDay time, Weather weather) {
  Palette p{};
  switch (time) {
    case TimeOfDay::kDay:
      p = {{205, 150, 80}, {240, 222, 200}, {110, 92, 58}, {185, 168, 140}, 1.0};
      break;
    case TimeOfDay::kNightfall:
      p = {{105, 60, 50}, {110, 160, 235}, {55, 48, 45}, {95, 115, 160}, 0.42};
      break;
    case TimeOfDay::kNight:
      p = {{32, 18, 12}, {62, 48, 42}, {20, 16, 14}, {38, 32, 28}, 0.1};
      break;
  }
  const auto grey = [](const cv::Vec3d& c, double f) {
    const double m = (c[0] + c[1] + c[2]) / 3.0;
    return lerp(c, cv::Vec3d(m, m, m), f);
  };
  switch (weather) {
    case Weather::kClear:
      break;
    case Weather::kOvercast:
    case Weather::kRain:
    case Weather::kSnow: {
      const double dim = weather == Weather::kRain ? 0.72 : weather == Weather::kSnow ? 0.9 : 0.8;
      p.sky_top = grey(p.sky_top, 0.85) * dim;
      p.sky_horizon = grey(p.sky_horizon, 0.8) * dim;
      p.water_near = grey(p.water_near, 0.6) * dim;
      p.water_far = grey(p.water_far, 0.7) * dim;
      p.light *= dim;
      break;
    }
    case Weather::kFog:
      p.sky_top = grey(p.sky_horizon, 0.9) * 0.92;
      p.sky_horizon = grey(p.sky_horizon, 0.9);
      p.water_far = grey(p.water_far, 0.8);
      p.light *= 0.85;
      break;
  }
  return p;
}

}  // namespace

Renderer::Renderer(const Scenario& scenario, const World& world, const SensorRig& rig,
                   std::vector<Droplet> droplets, std::uint64_t seed)
    : scenario_(scenario), world_(world), rig_(rig), droplets_(std::move(droplets)), seed_(seed) {
  const Palette p = palette(scenario.world.time_of_day, scenario.world.weather);
  light_ = p.light;
  fog_color_ = lerp(p.sky_horizon, p.water_far, 0.3);
  switch (scenario.world.weather) {
    case Weather::kFog:
      extinction_per_m_ = 1.0 / scenario.world.fog_visibility_m;
      break;
    case Weather::kRain:
      extinction_per_m_ = 1.0 / 700.0;
      break;
    case Weather::kSnow:
      extinction_per_m_ = 1.0 / 500.0;
      break;
    default:
      extinction_per_m_ = 1.0 / 2500.0;
      break;
  }
  build_background();
}

cv::Vec3d Renderer::shade(const std::array<double, 3>& albedo, double distance_m) const {
  const double e = std::exp(-distance_m * extinction_per_m_);
  return cv::Vec3d(albedo[0], albedo[1], albedo[2]) * (light_ * e) + fog_color_ * (1.0 - e);
}

void Renderer::build_background() {
  const Scenario& s = scenario_;
  const int w = rig_.width_px(), h = rig_.height_px();
  margin_px_ = static_cast<int>(std::lround(0.07 * w)) + 4;
  const int cw = w + 2 * margin_px_, ch = h + 2 * margin_px_;
  const double f = rig_.fx();
  const double cx = 0.5 * w + margin_px_, cy = 0.5 * h + margin_px_;
  const double cam_h = s.camera.mount_height_m;
  Rng rng(mix_seed(seed_, 0xB6));
  const Palette pal = palette(s.world.time_of_day, s.world.weather);
  const bool night = s.world.time_of_day == TimeOfDay::kNight;
  const bool dusk = s.world.time_of_day == TimeOfDay::kNightfall;

  nominal_pose_ = BodyPose{};
  nominal_pose_.position_m = Eigen::Vector3d(0.0, world_.ego_at(0.0).pose.position_m.y(), 0.0);
  const Eigen::Isometry3d w_to_cam = rig_.world_to_camera(nominal_pose_);
  // Undistorted canvas projection; `ok` false behind the camera.
  const auto project = [&](const Eigen::Vector3d& pw, bool* ok) {
    const Eigen::Vector3d pc = w_to_cam * pw;
    *ok = pc.z() > 0.3;
    const double z = std::max(pc.z(), 0.3);
    return Eigen::Vector2d(cx + f * pc.x() / z, cy + f * pc.y() / z);
  };
  const auto poly_w = [&](const std::vector<Eigen::Vector3d>& pts) {
    std::vector<Eigen::Vector3d> cam;
    cam.reserve(pts.size());
    for (const auto& p : pts)
      cam.push_back(w_to_cam * p);
    // Reuse the clipped convex projection, then shift into the canvas (undistorted).
    std::vector<Eigen::Vector2d> out;
    std::vector<Eigen::Vector3d> front;
    for (const auto& p : cam) {
      if (p.z() > 0.5) front.push_back(p);
    }
    if (front.size() < 3) return out;
    std::vector<cv::Point2f> img;
    for (const auto& p : front)
      img.emplace_back(static_cast<float>(cx + f * p.x() / p.z()),
                       static_cast<float>(cy + f * p.y() / p.z()));
    std::vector<cv::Point2f> hull;
    cv::convexHull(img, hull);
    for (const auto& p : hull)
      out.emplace_back(p.x, p.y);
    return out;
  };

  cv::Mat canvas(ch, cw, CV_8UC3);
  const double horizon = cy;  // level camera, points at infinity
  // Sky gradient and water base colour by row (distance of the water at that row).
  for (int y = 0; y < ch; ++y) {
    cv::Vec3d c;
    if (y < horizon) {
      const double t = std::pow(std::max(0.0, (horizon - y) / horizon), 0.6);
      c = lerp(pal.sky_horizon, pal.sky_top, t);
    } else {
      const double dist = cam_h * f / std::max(0.5, y - horizon);
      const double t = std::exp(-dist / 60.0);  // near water darker
      c = lerp(pal.water_far, pal.water_near, t);
      const double e = std::exp(-dist * extinction_per_m_);
      c = c * e + fog_color_ * (1.0 - e);
    }
    canvas.row(y).setTo(scalar(c));
  }
  // Clouds (day, nightfall, overcast).
  if (!night && s.world.weather != Weather::kFog) {
    cv::Mat clouds(ch, cw, CV_8UC3, cv::Scalar(0, 0, 0));
    const int n = s.world.weather == Weather::kClear ? 10 : 25;
    for (int i = 0; i < n; ++i) {
      const cv::Point c(static_cast<int>(rng.uniform(0.0, cw)),
                        static_cast<int>(rng.uniform(0.0, horizon * 0.85)));
      const cv::Size axes(static_cast<int>(rng.uniform(0.05, 0.2) * cw),
                          static_cast<int>(rng.uniform(0.01, 0.04) * ch));
      const double b = (s.world.weather == Weather::kClear ? 45.0 : 25.0) * pal.light;
      cv::ellipse(clouds, c, axes, 0.0, 0.0, 360.0, cv::Scalar(b, b, b), -1);
    }
    cv::GaussianBlur(clouds, clouds, cv::Size(0, 0), 0.02 * cw);
    cv::add(canvas, clouds, canvas);
  }

  // Water texture: anisotropic noise, stronger near the camera.
  {
    const int rows = ch - static_cast<int>(horizon);
    cv::Mat noise(rows, cw, CV_32F);
    for (int y = 0; y < rows; ++y) {
      auto* row = noise.ptr<float>(y);
      for (int x = 0; x < cw; ++x)
        row[x] = static_cast<float>(rng.normal());
    }
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.006 * cw + 1.0, 0.8);
    const double amplitude = 22.0 * std::max(0.25, pal.light);
    for (int y = 0; y < rows; ++y) {
      const double near = std::min(1.0, (y + 1.0) / (0.5 * rows));
      const double a = amplitude * (0.25 + near);
      auto* out = canvas.ptr<cv::Vec3b>(y + static_cast<int>(horizon));
      const auto* in = noise.ptr<float>(y);
      for (int x = 0; x < cw; ++x) {
        const double v = a * in[x];
        for (int c = 0; c < 3; ++c)
          out[x][c] = cv::saturate_cast<uchar>(out[x][c] + v);
      }
    }
  }

  const Waterway& ww = world_.waterway();
  const WaterwayType type = ww.type;
  const double far_shore = type == WaterwayType::kLake        ? 2200.0
                           : type == WaterwayType::kWideRiver ? 1500.0
                           : type == WaterwayType::kDock      ? 900.0
                                                              : 600.0;
  // Far shore across the waterway (a bend, or the other side of the lake), with a tree line.
  {
    const cv::Vec3d shore = lerp(shade({70, 95, 80}, far_shore), fog_color_, 0.2);
    const double y0 = ww.right_bank_y_m - 2000.0, y1 = ww.left_bank_y_m + 2000.0;
    const auto band =
        poly_w({{far_shore, y0, 0.0}, {far_shore, y1, 0.0}, {far_shore, y1, 4.0}, {far_shore, y0, 4.0}});
    fill_polygon(canvas, band, shore);
    for (double y = y0; y < y1; y += rng.uniform(8.0, 40.0)) {
      const double top = rng.uniform(6.0, type == WaterwayType::kLake ? 30.0 : 20.0);
      const double width = rng.uniform(10.0, 50.0);
      fill_polygon(canvas,
                   poly_w({{far_shore, y, 0.0},
                           {far_shore, y + width, 0.0},
                           {far_shore, y + width, top},
                           {far_shore, y, top}}),
                   shore * rng.uniform(0.9, 1.05));
    }
    if (type == WaterwayType::kLake) {  // hazy mountains behind
      for (int i = 0; i < 5; ++i) {
        const double yc = rng.uniform(-2500.0, 2500.0);
        const double hw = rng.uniform(500.0, 1500.0);
        const double top = rng.uniform(80.0, 250.0);
        const double d = far_shore + 2500.0;
        const cv::Vec3d c = lerp(shade({110, 110, 100}, d), fog_color_, 0.5);
        fill_polygon(canvas, poly_w({{d, yc - hw, 0.0}, {d, yc + hw, 0.0}, {d, yc, top}}), c);
      }
      fill_polygon(canvas, band, shore);
    }
  }

  // Banks: segments from far to near so near ones overlap, then the features on top.
  const auto bank_color = [&](bool left) -> std::array<double, 3> {
    switch (type) {
      case WaterwayType::kCanal:
        return {150, 155, 160};
      case WaterwayType::kMoat:
        return {90, 110, 135};
      case WaterwayType::kDock:
        return left ? std::array<double, 3>{70, 120, 90} : std::array<double, 3>{130, 130, 135};
      default:
        return {70, 120, 90};
    }
  };
  struct Feature {
    double x;
    bool left;
    int kind;  // 0 tree, 1 building, 2 container stack, 3 crane, 4 lamp, 5 wall merlon
    double setback, width, depth, height;
    std::array<double, 3> color;
  };
  std::vector<Feature> features;
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const bool quay = type == WaterwayType::kDock && !left;
    for (double x = 3.0; x < far_shore; x += rng.uniform(6.0, 22.0) * (x > 300 ? 2.0 : 1.0)) {
      Feature ft{};
      ft.x = x;
      ft.left = left;
      const double u = rng.uniform();
      if (quay) {
        ft.kind = u < 0.75 ? 2 : 3;
        ft.setback = rng.uniform(2.0, 12.0);
        ft.width = ft.kind == 2 ? rng.uniform(6.0, 12.0) : 2.0;
        ft.depth = ft.kind == 2 ? 2.5 : 2.0;
        ft.height = ft.kind == 2 ? 2.6 * rng.uniform_int(1, 4) : rng.uniform(25.0, 40.0);
        ft.color = ft.kind == 2 ? std::array<double, 3>{rng.uniform(30, 200), rng.uniform(30, 160),
                                                        rng.uniform(60, 220)}
                                : std::array<double, 3>{40, 140, 200};
      } else if (type == WaterwayType::kMoat && u < 0.35) {
        ft.kind = 5;
        ft.setback = 0.0;
        ft.width = 1.5;
        ft.depth = 1.5;
        ft.height = 1.2;
        ft.color = bank_color(left);
      } else if (u < (type == WaterwayType::kCanal || type == WaterwayType::kWideRiver ? 0.45 : 0.25)) {
        ft.kind = 1;
        ft.setback = rng.uniform(3.0, 25.0);
        ft.width = rng.uniform(8.0, 25.0);
        ft.depth = rng.uniform(8.0, 15.0);
        ft.height = rng.uniform(6.0, type == WaterwayType::kWideRiver ? 45.0 : 18.0);
        const double g = rng.uniform(120, 220);
        ft.color = {g * rng.uniform(0.85, 1.0), g * rng.uniform(0.85, 1.0), g};
      } else {
        ft.kind = 0;
        ft.setback = rng.uniform(1.0, 15.0);
        ft.width = rng.uniform(4.0, 9.0);
        ft.depth = ft.width;
        ft.height = rng.uniform(5.0, 14.0);
        ft.color = {rng.uniform(30, 60), rng.uniform(80, 120), rng.uniform(40, 70)};
      }
      features.push_back(ft);
      if (night && rng.bernoulli(0.35)) {
        Feature lamp{};
        lamp.x = x + 2.0;
        lamp.left = left;
        lamp.kind = 4;
        lamp.height = 4.5;
        lamp.color = {120, 200, 255};
        features.push_back(lamp);
      }
    }
  }
  const auto bank_y = [&](bool left) { return left ? ww.left_bank_y_m : ww.right_bank_y_m; };
  const auto outward = [&](bool left) { return left ? 1.0 : -1.0; };
  const double hb = ww.bank_height_m;
  // Bank faces.
  std::vector<double> xs;
  for (double x = far_shore; x > 0.4; x *= 0.93)
    xs.push_back(x);
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const double yb = bank_y(left);
    const double slope = ww.vertical_walls ? 0.0 : 4.0;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
      const double xa = xs[i], xb = xs[i + 1];
      const double d = 0.5 * (xa + xb);
      const double ty = yb + outward(left) * slope;
      const double top_h = hb;
      const auto face = poly_w({{xa, yb, 0.0}, {xb, yb, 0.0}, {xb, ty, top_h}, {xa, ty, top_h}});
      fill_polygon(canvas, face, shade(bank_color(left), std::hypot(d, yb)));
      // Land behind the bank top (visible when the bank is lower than the camera).
      if (top_h < cam_h) {
        const auto land = poly_w({{xa, ty, top_h},
                                  {xb, ty, top_h},
                                  {xb, ty + outward(left) * 400.0, top_h},
                                  {xa, ty + outward(left) * 400.0, top_h}});
        fill_polygon(canvas, land, shade({60, 105, 85}, std::hypot(d, yb + outward(left) * 40.0)));
      }
    }
  }
  // Features from far to near.
  std::sort(features.begin(), features.end(), [](const Feature& a, const Feature& b) { return a.x > b.x; });
  for (const Feature& ft : features) {
    const double yb = bank_y(ft.left) + outward(ft.left) * ((ww.vertical_walls ? 0.0 : 4.0) + ft.setback);
    const double y_near = yb, y_far = yb + outward(ft.left) * ft.depth;
    const double dist = std::hypot(ft.x, yb);
    bool ok = false;
    switch (ft.kind) {
      case 0: {  // tree: trunk + round crown
        const Eigen::Vector2d c = project({ft.x, yb, hb + 0.6 * ft.height}, &ok);
        if (!ok) break;
        const Eigen::Vector3d pc = w_to_cam * Eigen::Vector3d(ft.x, yb, hb);
        const double r = f * 0.5 * ft.width / std::max(0.5, pc.z());
        const Eigen::Vector2d base = project({ft.x, yb, hb}, &ok);
        cv::line(canvas, cv::Point(static_cast<int>(base.x()), static_cast<int>(base.y())),
                 cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())),
                 scalar(shade({30, 50, 70}, dist)), std::max(1, static_cast<int>(0.15 * r)));
        cv::ellipse(canvas, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())),
                    cv::Size(std::max(1, static_cast<int>(r)),
                             std::max(1, static_cast<int>(0.8 * r * ft.height / ft.width))),
                    0.0, 0.0, 360.0, scalar(shade(ft.color, dist)), -1, cv::LINE_AA);
        break;
      }
      case 1:
      case 2:
      case 5: {
        const double z0 = ft.kind == 5 ? hb : hb;
        const auto poly = poly_w({{ft.x, y_near, z0},
                                  {ft.x + ft.width, y_near, z0},
                                  {ft.x + ft.width, y_far, z0},
                                  {ft.x, y_far, z0},
                                  {ft.x, y_near, z0 + ft.height},
                                  {ft.x + ft.width, y_near, z0 + ft.height},
                                  {ft.x + ft.width, y_far, z0 + ft.height},
                                  {ft.x, y_far, z0 + ft.height}});
        fill_polygon(canvas, poly, shade(ft.color, dist));
        if (ft.kind == 1 && (night || dusk)) {  // lit windows
          for (int k = 0; k < 6; ++k) {
            if (!rng.bernoulli(0.5)) continue;
            const double wx = ft.x + rng.uniform(0.1, 0.9) * ft.width;
            const double wz = hb + rng.uniform(0.15, 0.9) * ft.height;
            const Eigen::Vector2d p = project({wx, y_near, wz}, &ok);
            if (ok) add_glow(canvas, {p.x(), p.y()}, std::max(1.5, f * 0.8 / dist), {60, 160, 220}, 1.0);
          }
        }
        break;
      }
      case 3: {  // crane: tower and boom
        const auto tower = poly_w({{ft.x, y_near, hb},
                                   {ft.x + 2.0, y_near, hb},
                                   {ft.x + 2.0, y_near, hb + ft.height},
                                   {ft.x, y_near, hb + ft.height}});
        fill_polygon(canvas, tower, shade(ft.color, dist));
        const double boom_y = y_near - outward(ft.left) * 20.0;
        const auto boom = poly_w({{ft.x, y_near, hb + ft.height},
                                  {ft.x + 1.5, y_near, hb + ft.height},
                                  {ft.x + 1.5, boom_y, hb + ft.height - 1.0},
                                  {ft.x, boom_y, hb + ft.height - 1.0}});
        fill_polygon(canvas, boom, shade(ft.color, dist));
        break;
      }
      case 4: {  // street lamp and its reflection on the water
        const Eigen::Vector2d p = project({ft.x, bank_y(ft.left), hb + ft.height}, &ok);
        if (!ok || dist > 900.0) break;
        const double r = std::max(1.5, f * 0.3 / dist);
        add_glow(canvas, {p.x(), p.y()}, 6.0 * r, {70, 130, 170}, 0.8);
        cv::circle(canvas, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())), static_cast<int>(r),
                   cv::Scalar(200, 235, 255), -1, cv::LINE_AA);
        const Eigen::Vector2d q = project({ft.x, bank_y(ft.left) - outward(ft.left) * 2.0, 0.0}, &ok);
        if (ok) {
          const double len = 3.0 * (q.y() - horizon) + 4.0;
          cv::line(canvas, cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y())),
                   cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y() + len)),
                   cv::Scalar(60, 110, 150), std::max(1, static_cast<int>(r)), cv::LINE_AA);
        }
        break;
      }
      default:
        break;
    }
  }

  // Sun glare: bloom, a glittering sun path on the water and flare ghosts.
  if (s.world.glare && !night) {
    const double su = cx + f * std::tan(12.0 * kPi / 180.0);
    const double sv = horizon - f * std::tan(6.0 * kPi / 180.0);
    add_glow(canvas, {su, sv}, 0.45 * cw, {160, 190, 210}, 1.0);
    add_glow(canvas, {su, sv}, 0.06 * cw, {255, 255, 255}, 1.5);
    for (int y = static_cast<int>(horizon); y < ch; ++y) {
      const double spread = 0.01 * cw + 0.25 * (y - horizon);
      auto* row = canvas.ptr<cv::Vec3b>(y);
      const int n = static_cast<int>(spread * 0.35);
      for (int k = 0; k < n; ++k) {
        const int x = static_cast<int>(su + rng.normal(0.0, spread));
        if (x < 0 || x >= cw) continue;
        row[x] = cv::Vec3b(250, 252, 255);
      }
    }
    const cv::Point2d centre(cx, cy);
    for (int k = 1; k <= 3; ++k) {
      const double t = 0.5 + 0.45 * k;
      const cv::Point2d p = cv::Point2d(su, sv) + (centre - cv::Point2d(su, sv)) * t;
      add_glow(canvas, p, 0.02 * cw * k, {40, 60, 50}, 0.8);
    }
  }

  // Vignetting.
  {
    cv::Mat vignette(ch, cw, CV_8UC3);
    for (int y = 0; y < ch; ++y) {
      auto* row = canvas.ptr<cv::Vec3b>(y);
      for (int x = 0; x < cw; ++x) {
        const double dx = (x - cx) / (0.5 * w), dy = (y - cy) / (0.5 * h);
        const double g = 1.0 - 0.12 * (dx * dx + dy * dy) * 0.5;
        for (int c = 0; c < 3; ++c)
          row[x][c] = cv::saturate_cast<uchar>(row[x][c] * g);
      }
    }
  }

  // Lens distortion: each (distorted) canvas pixel samples the undistorted canvas.
  cv::Mat map_x(ch, cw, CV_32F), map_y(ch, cw, CV_32F);
  const geometry::CameraModel& cam = rig_.camera();
  for (int y = 0; y < ch; ++y) {
    auto* mx = map_x.ptr<float>(y);
    auto* my = map_y.ptr<float>(y);
    for (int x = 0; x < cw; ++x) {
      const Eigen::Vector2d uv = cam.undistort_to_pixel({x - margin_px_, y - margin_px_});
      mx[x] = static_cast<float>(uv.x() + margin_px_);
      my[x] = static_cast<float>(uv.y() + margin_px_);
    }
  }
  cv::remap(canvas, background_, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

void Renderer::draw_bridge(cv::Mat& image, const BridgeView& bridge) const {
  if (bridge.depth_m < -20.0) return;
  if (!bridge.shadow.empty() && scenario_.world.time_of_day == TimeOfDay::kDay &&
      (scenario_.world.weather == Weather::kClear || scenario_.world.glare)) {
    blend_polygon(image, bridge.shadow, {0, 0, 0}, 0.35);
  }
  for (const auto& part : bridge.parts) {
    fill_polygon(image, part.polygon, shade(part.color_bgr, std::max(0.0, part.depth_m)));
  }
}

void Renderer::draw_target(cv::Mat& image, const TargetView& tv, const FrameView& view) const {
  if (!tv.projected) return;
  const Target& target = world_.targets()[tv.target_index];
  const bool dark = scenario_.world.time_of_day != TimeOfDay::kDay;
  const double own_light = tv.lit && dark ? 0.18 : 0.0;  // deck and cabin lighting
  const double light = std::min(1.0, light_ + own_light) / light_;
  // Wake behind a moving target.
  const TargetState st = world_.target_at(target, view.t_s);
  const Eigen::Isometry3d w_to_cam = rig_.world_to_camera(view.ego.pose);
  const BodyPose pose = world_.target_pose(target, view.t_s);
  Eigen::Isometry3d body_to_w = Eigen::Isometry3d::Identity();
  body_to_w.linear() = pose.rotation();
  body_to_w.translation() = pose.position_m;
  if (st.speed_mps > 0.8) {
    const double L = target.length_m, W = target.width_m;
    const double spread = W * (1.0 + 0.5 * st.speed_mps);
    std::vector<Eigen::Vector3d> wake = {{-0.5 * L, 0.5 * W, 0.0},
                                         {-0.5 * L, -0.5 * W, 0.0},
                                         {-0.5 * L - 1.5 * L, -spread, 0.0},
                                         {-0.5 * L - 1.5 * L, spread, 0.0}};
    for (auto& p : wake)
      p = w_to_cam * (body_to_w * p);
    const auto poly = project_convex(rig_, wake);
    blend_polygon(image, poly, shade({235, 235, 235}, tv.distance_m),
                  0.35 * std::min(1.0, st.speed_mps / 2.0));
  }
  for (const auto& part : tv.parts) {
    std::array<double, 3> albedo = part.color_bgr;
    for (auto& c : albedo)
      c *= light;
    fill_polygon(image, part.polygon, shade(albedo, tv.distance_m));
  }
  if (tv.lit && dark) {
    const double f = rig_.fx();
    for (const auto& l : target.lights) {
      const Eigen::Vector3d pc = w_to_cam * (body_to_w * l.position_m);
      if (pc.z() < SensorRig::kNearPlaneM) continue;
      const Eigen::Vector2d uv = rig_.project(pc);
      const double e = std::exp(-tv.distance_m * extinction_per_m_ * 0.5);
      const double r = std::max(1.2, f * 0.2 / pc.z());
      const cv::Vec3d c(l.color_bgr[0], l.color_bgr[1], l.color_bgr[2]);
      add_glow(image, {uv.x(), uv.y()}, 5.0 * r, c * 0.6, e);
      cv::circle(image, cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y())), static_cast<int>(r),
                 scalar(c * e + cv::Vec3d(255, 255, 255) * (1 - e) * 0.4), -1, cv::LINE_AA);
    }
  }
}

void Renderer::draw_weather(cv::Mat& image, std::uint32_t frame) const {
  const Weather weather = scenario_.world.weather;
  if (weather != Weather::kRain && weather != Weather::kSnow) return;
  Rng rng(mix_seed(seed_, 0x10000ULL + frame));
  const int w = image.cols, h = image.rows;
  const double level = std::max(0.3, light_);
  if (weather == Weather::kRain) {
    const int n = w * h / 6000;
    const cv::Scalar color(170 * level + 30, 170 * level + 30, 175 * level + 30);
    for (int i = 0; i < n; ++i) {
      const double x = rng.uniform(0.0, w), y = rng.uniform(0.0, h);
      const double len = rng.uniform(0.012, 0.035) * h;
      cv::line(image, cv::Point(static_cast<int>(x), static_cast<int>(y)),
               cv::Point(static_cast<int>(x + 0.18 * len), static_cast<int>(y + len)), color, 1, cv::LINE_8);
    }
  } else {
    const int n = w * h / 5000;
    const cv::Scalar color(235 * level + 20, 235 * level + 20, 235 * level + 20);
    for (int i = 0; i < n; ++i) {
      const double x = rng.uniform(0.0, w), y = rng.uniform(0.0, h);
      const int r = std::max(1, static_cast<int>(rng.uniform(0.0008, 0.0025) * w));
      cv::circle(image, cv::Point(static_cast<int>(x), static_cast<int>(y)), r, color, -1, cv::LINE_8);
    }
  }
}

void Renderer::draw_droplets(cv::Mat& image, std::uint32_t frame) const {
  const cv::Rect frame_rect(0, 0, image.cols, image.rows);
  for (const Droplet& d : droplets_) {
    if (frame < d.first_frame || frame > d.last_frame) continue;
    const int r = std::max(2, static_cast<int>(d.radius_px));
    const cv::Rect bounds =
        cv::Rect(static_cast<int>(d.u_px) - r, static_cast<int>(d.v_px) - r, 2 * r + 1, 2 * r + 1) &
        frame_rect;
    if (bounds.width < 3 || bounds.height < 3) continue;
    cv::Mat roi = image(bounds);
    cv::Mat blurred;
    // The droplet refracts an inverted, blurred view of what lies around it.
    cv::flip(roi, blurred, -1);
    const int k = std::max(3, (r / 2) | 1);
    cv::blur(blurred, blurred, cv::Size(k, k));
    blurred.convertTo(blurred, -1, 1.05, 8.0);
    cv::Mat mask(bounds.size(), CV_8UC1, cv::Scalar(0));
    cv::circle(mask, cv::Point(static_cast<int>(d.u_px) - bounds.x, static_cast<int>(d.v_px) - bounds.y), r,
               cv::Scalar(255), -1, cv::LINE_AA);
    blurred.copyTo(roi, mask);
    cv::circle(image, cv::Point(static_cast<int>(d.u_px), static_cast<int>(d.v_px)), r,
               cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
}

cv::Mat Renderer::render(const FrameView& view) const {
  const int w = rig_.width_px(), h = rig_.height_px();
  // Affine that maps output pixels to the background canvas under the actual camera attitude.
  const Eigen::Isometry3d w_to_cam_now = rig_.world_to_camera(view.ego.pose);
  BodyPose nominal_now = nominal_pose_;
  nominal_now.position_m = view.ego.pose.position_m;
  const Eigen::Isometry3d w_to_cam_nominal = rig_.world_to_camera(nominal_now);
  const Eigen::Matrix3d r_now_to_nominal = w_to_cam_nominal.linear() * w_to_cam_now.linear().transpose();
  const double f = rig_.fx();
  const double cx = 0.5 * w, cy = 0.5 * h;
  cv::Point2f src[3], dst[3];
  const double probe[3][2] = {{cx, cy}, {cx + 0.3 * w, cy}, {cx, cy + 0.3 * h}};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d ray((probe[i][0] - cx) / f, (probe[i][1] - cy) / f, 1.0);
    const Eigen::Vector3d d = r_now_to_nominal * ray;
    src[i] = cv::Point2f(static_cast<float>(probe[i][0]), static_cast<float>(probe[i][1]));
    dst[i] = cv::Point2f(static_cast<float>(cx + margin_px_ + f * d.x() / d.z()),
                         static_cast<float>(cy + margin_px_ + f * d.y() / d.z()));
  }
  const cv::Mat m = cv::getAffineTransform(src, dst);
  cv::Mat image;
  cv::warpAffine(background_, image, m, cv::Size(w, h), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);

  // Bridges and targets from far to near.
  struct Item {
    double depth;
    int bridge;  // -1: target
    std::size_t index;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < view.targets.size(); ++i) {
    if (view.targets[i].projected) items.push_back({view.targets[i].depth_m, -1, i});
  }
  for (std::size_t i = 0; i < view.bridges.size(); ++i)
    items.push_back({view.bridges[i].depth_m, 1, i});
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
  for (const Item& item : items) {
    if (item.bridge >= 0) {
      draw_bridge(image, view.bridges[item.index]);
    } else {
      draw_target(image, view.targets[item.index], view);
    }
  }
  draw_weather(image, view.frame);
  draw_droplets(image, view.frame);
  return image;
}

}  // namespace usvt::sim
