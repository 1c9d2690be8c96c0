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

// The light and fog of a scene: an albedo seen from `distance_m` (Renderer::shade).
struct Shading {
  double light = 1.0;  // ambient light factor
  cv::Vec3d fog_color;
  double extinction_per_m = 0.0;  // [1/m]

  [[nodiscard]] cv::Vec3d shade(const std::array<double, 3>& albedo, double distance_m) const {
    const double e = std::exp(-distance_m * extinction_per_m);
    return cv::Vec3d(albedo[0], albedo[1], albedo[2]) * (light * e) + fog_color * (1.0 - e);
  }
};

// The background canvas (undistorted, the image with a margin around it) and the nominal camera that
// projects the world onto it.
struct Canvas {
  cv::Mat image;
  int w = 0, h = 0;                    // camera image [px]
  int cw = 0, ch = 0;                  // canvas [px]
  double f = 0.0, cx = 0.0, cy = 0.0;  // focal length and principal point on the canvas [px]
  double horizon = 0.0;                // row of the horizon: level camera, points at infinity [px]
  double cam_h = 0.0;                  // camera height above the water [m]
  Eigen::Isometry3d w_to_cam = Eigen::Isometry3d::Identity();
  Palette pal{};
  Shading shading;
  bool night = false, dusk = false;

  [[nodiscard]] cv::Vec3d shade(const std::array<double, 3>& albedo, double distance_m) const {
    return shading.shade(albedo, distance_m);
  }

  // Undistorted canvas projection; `ok` false behind the camera.
  Eigen::Vector2d project(const Eigen::Vector3d& pw, bool* ok) const {
    const Eigen::Vector3d pc = w_to_cam * pw;
    *ok = pc.z() > 0.3;
    const double z = std::max(pc.z(), 0.3);
    return Eigen::Vector2d(cx + f * pc.x() / z, cy + f * pc.y() / z);
  }

  // The convex hull of the projections of the world points in front of the camera (empty with fewer than
  // three of them).
  [[nodiscard]] std::vector<Eigen::Vector2d> poly_w(const std::vector<Eigen::Vector3d>& pts) const {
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
  }
};

// Sky gradient and water base colour by row (distance of the water at that row).
void paint_sky_and_water(Canvas& canvas) {
  const Palette& pal = canvas.pal;
  for (int y = 0; y < canvas.ch; ++y) {
    cv::Vec3d c;
    if (y < canvas.horizon) {
      const double t = std::pow(std::max(0.0, (canvas.horizon - y) / canvas.horizon), 0.6);
      c = lerp(pal.sky_horizon, pal.sky_top, t);
    } else {
      const double dist = canvas.cam_h * canvas.f / std::max(0.5, y - canvas.horizon);
      const double t = std::exp(-dist / 60.0);  // near water darker
      c = lerp(pal.water_far, pal.water_near, t);
      const double e = std::exp(-dist * canvas.shading.extinction_per_m);
      c = c * e + canvas.shading.fog_color * (1.0 - e);
    }
    canvas.image.row(y).setTo(scalar(c));
  }
}

// Clouds (day, nightfall, overcast).
void paint_clouds(Canvas& canvas, Weather weather, Rng& rng) {
  if (canvas.night || weather == Weather::kFog) return;
  const int cw = canvas.cw, ch = canvas.ch;
  cv::Mat clouds(ch, cw, CV_8UC3, cv::Scalar(0, 0, 0));
  const int n = weather == Weather::kClear ? 10 : 25;
  for (int i = 0; i < n; ++i) {
    const cv::Point c(static_cast<int>(rng.uniform(0.0, cw)),
                      static_cast<int>(rng.uniform(0.0, canvas.horizon * 0.85)));
    const cv::Size axes(static_cast<int>(rng.uniform(0.05, 0.2) * cw),
                        static_cast<int>(rng.uniform(0.01, 0.04) * ch));
    const double b = (weather == Weather::kClear ? 45.0 : 25.0) * canvas.pal.light;
    cv::ellipse(clouds, c, axes, 0.0, 0.0, 360.0, cv::Scalar(b, b, b), -1);
  }
  cv::GaussianBlur(clouds, clouds, cv::Size(0, 0), 0.02 * cw);
  cv::add(canvas.image, clouds, canvas.image);
}

// Water texture: anisotropic noise, stronger near the camera.
void paint_water_texture(Canvas& canvas, Rng& rng) {
  const int cw = canvas.cw;
  const int rows = canvas.ch - static_cast<int>(canvas.horizon);
  cv::Mat noise(rows, cw, CV_32F);
  for (int y = 0; y < rows; ++y) {
    auto* row = noise.ptr<float>(y);
    for (int x = 0; x < cw; ++x)
      row[x] = static_cast<float>(rng.normal());
  }
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.006 * cw + 1.0, 0.8);
  const double amplitude = 22.0 * std::max(0.25, canvas.pal.light);
  for (int y = 0; y < rows; ++y) {
    const double near = std::min(1.0, (y + 1.0) / (0.5 * rows));
    const double a = amplitude * (0.25 + near);
    auto* out = canvas.image.ptr<cv::Vec3b>(y + static_cast<int>(canvas.horizon));
    const auto* in = noise.ptr<float>(y);
    for (int x = 0; x < cw; ++x) {
      const double v = a * in[x];
      for (int c = 0; c < 3; ++c)
        out[x][c] = cv::saturate_cast<uchar>(out[x][c] + v);
    }
  }
}

// Distance of the far shore across the waterway (a bend, or the other side of the lake) [m].
double far_shore_m(WaterwayType type) {
  return type == WaterwayType::kLake        ? 2200.0
         : type == WaterwayType::kWideRiver ? 1500.0
         : type == WaterwayType::kDock      ? 900.0
                                            : 600.0;
}

// The far shore with a tree line, and hazy mountains behind a lake.
void paint_far_shore(Canvas& canvas, const Waterway& ww, double far_shore, Rng& rng) {
  const WaterwayType type = ww.type;
  const cv::Vec3d shore = lerp(canvas.shade({70, 95, 80}, far_shore), canvas.shading.fog_color, 0.2);
  const double y0 = ww.right_bank_y_m - 2000.0, y1 = ww.left_bank_y_m + 2000.0;
  const auto band =
      canvas.poly_w({{far_shore, y0, 0.0}, {far_shore, y1, 0.0}, {far_shore, y1, 4.0}, {far_shore, y0, 4.0}});
  fill_polygon(canvas.image, band, shore);
  for (double y = y0; y < y1; y += rng.uniform(8.0, 40.0)) {
    const double top = rng.uniform(6.0, type == WaterwayType::kLake ? 30.0 : 20.0);
    const double width = rng.uniform(10.0, 50.0);
    fill_polygon(canvas.image,
                 canvas.poly_w({{far_shore, y, 0.0},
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
      const cv::Vec3d c = lerp(canvas.shade({110, 110, 100}, d), canvas.shading.fog_color, 0.5);
      fill_polygon(canvas.image, canvas.poly_w({{d, yc - hw, 0.0}, {d, yc + hw, 0.0}, {d, yc, top}}), c);
    }
    fill_polygon(canvas.image, band, shore);
  }
}

std::array<double, 3> bank_color(WaterwayType type, bool left) {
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
}

double bank_y(const Waterway& ww, bool left) {
  return left ? ww.left_bank_y_m : ww.right_bank_y_m;
}

double outward(bool left) {
  return left ? 1.0 : -1.0;
}

// Something standing on a bank, `setback` behind its top.
struct BankFeature {
  enum Kind { kTree, kBuilding, kContainerStack, kCrane, kLamp, kWallMerlon };
  double x;
  bool left;
  int kind;  // Kind
  double setback, width, depth, height;
  std::array<double, 3> color;
};

// One feature at `x` on a bank: containers and cranes on a quay, merlons on a moat's walls, buildings
// (more on canals and wide rivers), else trees.
BankFeature draw_bank_feature(WaterwayType type, bool left, bool quay, double x, Rng& rng) {
  BankFeature ft{};
  ft.x = x;
  ft.left = left;
  const double u = rng.uniform();
  if (quay) {
    ft.kind = u < 0.75 ? BankFeature::kContainerStack : BankFeature::kCrane;
    ft.setback = rng.uniform(2.0, 12.0);
    ft.width = ft.kind == BankFeature::kContainerStack ? rng.uniform(6.0, 12.0) : 2.0;
    ft.depth = ft.kind == BankFeature::kContainerStack ? 2.5 : 2.0;
    ft.height =
        ft.kind == BankFeature::kContainerStack ? 2.6 * rng.uniform_int(1, 4) : rng.uniform(25.0, 40.0);
    ft.color = ft.kind == BankFeature::kContainerStack
                   ? std::array<double, 3>{rng.uniform(30, 200), rng.uniform(30, 160), rng.uniform(60, 220)}
                   : std::array<double, 3>{40, 140, 200};
  } else if (type == WaterwayType::kMoat && u < 0.35) {
    ft.kind = BankFeature::kWallMerlon;
    ft.setback = 0.0;
    ft.width = 1.5;
    ft.depth = 1.5;
    ft.height = 1.2;
    ft.color = bank_color(type, left);
  } else if (u < (type == WaterwayType::kCanal || type == WaterwayType::kWideRiver ? 0.45 : 0.25)) {
    ft.kind = BankFeature::kBuilding;
    ft.setback = rng.uniform(3.0, 25.0);
    ft.width = rng.uniform(8.0, 25.0);
    ft.depth = rng.uniform(8.0, 15.0);
    ft.height = rng.uniform(6.0, type == WaterwayType::kWideRiver ? 45.0 : 18.0);
    const double g = rng.uniform(120, 220);
    ft.color = {g * rng.uniform(0.85, 1.0), g * rng.uniform(0.85, 1.0), g};
  } else {
    ft.kind = BankFeature::kTree;
    ft.setback = rng.uniform(1.0, 15.0);
    ft.width = rng.uniform(4.0, 9.0);
    ft.depth = ft.width;
    ft.height = rng.uniform(5.0, 14.0);
    ft.color = {rng.uniform(30, 60), rng.uniform(80, 120), rng.uniform(40, 70)};
  }
  return ft;
}

// The features along both banks out to the far shore, denser near the camera; street lamps at night.
std::vector<BankFeature> place_bank_features(WaterwayType type, double far_shore, bool night, Rng& rng) {
  std::vector<BankFeature> features;
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const bool quay = type == WaterwayType::kDock && !left;
    for (double x = 3.0; x < far_shore; x += rng.uniform(6.0, 22.0) * (x > 300 ? 2.0 : 1.0)) {
      features.push_back(draw_bank_feature(type, left, quay, x, rng));
      if (night && rng.bernoulli(0.35)) {
        BankFeature lamp{};
        lamp.x = x + 2.0;
        lamp.left = left;
        lamp.kind = BankFeature::kLamp;
        lamp.height = 4.5;
        lamp.color = {120, 200, 255};
        features.push_back(lamp);
      }
    }
  }
  return features;
}

// Bank faces in segments from far to near so near ones overlap, and the land behind a bank lower than the
// camera.
void paint_bank_faces(Canvas& canvas, const Waterway& ww, double far_shore) {
  const double hb = ww.bank_height_m;
  std::vector<double> xs;
  for (double x = far_shore; x > 0.4; x *= 0.93)
    xs.push_back(x);
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const double yb = bank_y(ww, left);
    const double slope = ww.vertical_walls ? 0.0 : 4.0;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
      const double xa = xs[i], xb = xs[i + 1];
      const double d = 0.5 * (xa + xb);
      const double ty = yb + outward(left) * slope;
      const double top_h = hb;
      const auto face = canvas.poly_w({{xa, yb, 0.0}, {xb, yb, 0.0}, {xb, ty, top_h}, {xa, ty, top_h}});
      fill_polygon(canvas.image, face, canvas.shade(bank_color(ww.type, left), std::hypot(d, yb)));
      // Land behind the bank top (visible when the bank is lower than the camera).
      if (top_h < canvas.cam_h) {
        const auto land = canvas.poly_w({{xa, ty, top_h},
                                         {xb, ty, top_h},
                                         {xb, ty + outward(left) * 400.0, top_h},
                                         {xa, ty + outward(left) * 400.0, top_h}});
        fill_polygon(canvas.image, land,
                     canvas.shade({60, 105, 85}, std::hypot(d, yb + outward(left) * 40.0)));
      }
    }
  }
}

// Where a feature stands: `yb` its near side's lateral position [m], `dist` its distance [m], `hb` the
// bank's height [m].
struct FeaturePlace {
  double yb, y_near, y_far, dist, hb;
};

// Tree: trunk and round crown.
void paint_tree(Canvas& canvas, const BankFeature& ft, const FeaturePlace& at) {
  bool ok = false;
  const Eigen::Vector2d c = canvas.project({ft.x, at.yb, at.hb + 0.6 * ft.height}, &ok);
  if (!ok) return;
  const Eigen::Vector3d pc = canvas.w_to_cam * Eigen::Vector3d(ft.x, at.yb, at.hb);
  const double r = canvas.f * 0.5 * ft.width / std::max(0.5, pc.z());
  const Eigen::Vector2d base = canvas.project({ft.x, at.yb, at.hb}, &ok);
  cv::line(canvas.image, cv::Point(static_cast<int>(base.x()), static_cast<int>(base.y())),
           cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())),
           scalar(canvas.shade({30, 50, 70}, at.dist)), std::max(1, static_cast<int>(0.15 * r)));
  cv::ellipse(canvas.image, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())),
              cv::Size(std::max(1, static_cast<int>(r)),
                       std::max(1, static_cast<int>(0.8 * r * ft.height / ft.width))),
              0.0, 0.0, 360.0, scalar(canvas.shade(ft.color, at.dist)), -1, cv::LINE_AA);
}

// Building, container stack or wall merlon: a box; a building's windows lit at night and nightfall.
void paint_block(Canvas& canvas, const BankFeature& ft, const FeaturePlace& at, Rng& rng) {
  const double z0 = at.hb;
  const auto poly = canvas.poly_w({{ft.x, at.y_near, z0},
                                   {ft.x + ft.width, at.y_near, z0},
                                   {ft.x + ft.width, at.y_far, z0},
                                   {ft.x, at.y_far, z0},
                                   {ft.x, at.y_near, z0 + ft.height},
                                   {ft.x + ft.width, at.y_near, z0 + ft.height},
                                   {ft.x + ft.width, at.y_far, z0 + ft.height},
                                   {ft.x, at.y_far, z0 + ft.height}});
  fill_polygon(canvas.image, poly, canvas.shade(ft.color, at.dist));
  if (ft.kind != BankFeature::kBuilding || !(canvas.night || canvas.dusk)) return;
  for (int k = 0; k < 6; ++k) {  // lit windows
    if (!rng.bernoulli(0.5)) continue;
    const double wx = ft.x + rng.uniform(0.1, 0.9) * ft.width;
    const double wz = at.hb + rng.uniform(0.15, 0.9) * ft.height;
    bool ok = false;
    const Eigen::Vector2d p = canvas.project({wx, at.y_near, wz}, &ok);
    if (ok)
      add_glow(canvas.image, {p.x(), p.y()}, std::max(1.5, canvas.f * 0.8 / at.dist), {60, 160, 220}, 1.0);
  }
}

// Crane: tower and boom.
void paint_crane(Canvas& canvas, const BankFeature& ft, const FeaturePlace& at) {
  const double hb = at.hb, y_near = at.y_near;
  const auto tower = canvas.poly_w({{ft.x, y_near, hb},
                                    {ft.x + 2.0, y_near, hb},
                                    {ft.x + 2.0, y_near, hb + ft.height},
                                    {ft.x, y_near, hb + ft.height}});
  fill_polygon(canvas.image, tower, canvas.shade(ft.color, at.dist));
  const double boom_y = y_near - outward(ft.left) * 20.0;
  const auto boom = canvas.poly_w({{ft.x, y_near, hb + ft.height},
                                   {ft.x + 1.5, y_near, hb + ft.height},
                                   {ft.x + 1.5, boom_y, hb + ft.height - 1.0},
                                   {ft.x, boom_y, hb + ft.height - 1.0}});
  fill_polygon(canvas.image, boom, canvas.shade(ft.color, at.dist));
}

// Street lamp and its reflection on the water.
void paint_lamp(Canvas& canvas, const BankFeature& ft, const FeaturePlace& at, const Waterway& ww) {
  bool ok = false;
  const Eigen::Vector2d p = canvas.project({ft.x, bank_y(ww, ft.left), at.hb + ft.height}, &ok);
  if (!ok || at.dist > 900.0) return;
  const double r = std::max(1.5, canvas.f * 0.3 / at.dist);
  add_glow(canvas.image, {p.x(), p.y()}, 6.0 * r, {70, 130, 170}, 0.8);
  cv::circle(canvas.image, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())), static_cast<int>(r),
             cv::Scalar(200, 235, 255), -1, cv::LINE_AA);
  const Eigen::Vector2d q = canvas.project({ft.x, bank_y(ww, ft.left) - outward(ft.left) * 2.0, 0.0}, &ok);
  if (ok) {
    const double len = 3.0 * (q.y() - canvas.horizon) + 4.0;
    cv::line(canvas.image, cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y())),
             cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y() + len)), cv::Scalar(60, 110, 150),
             std::max(1, static_cast<int>(r)), cv::LINE_AA);
  }
}

// The bank features from far to near.
void paint_bank_features(Canvas& canvas, const Waterway& ww, std::vector<BankFeature> features, Rng& rng) {
  std::sort(features.begin(), features.end(),
            [](const BankFeature& a, const BankFeature& b) { return a.x > b.x; });
  for (const BankFeature& ft : features) {
    FeaturePlace at{};
    at.yb = bank_y(ww, ft.left) + outward(ft.left) * ((ww.vertical_walls ? 0.0 : 4.0) + ft.setback);
    at.y_near = at.yb;
    at.y_far = at.yb + outward(ft.left) * ft.depth;
    at.dist = std::hypot(ft.x, at.yb);
    at.hb = ww.bank_height_m;
    switch (ft.kind) {
      case BankFeature::kTree:
        paint_tree(canvas, ft, at);
        break;
      case BankFeature::kBuilding:
      case BankFeature::kContainerStack:
      case BankFeature::kWallMerlon:
        paint_block(canvas, ft, at, rng);
        break;
      case BankFeature::kCrane:
        paint_crane(canvas, ft, at);
        break;
      case BankFeature::kLamp:
        paint_lamp(canvas, ft, at, ww);
        break;
      default:
        break;
    }
  }
}

// Sun glare: bloom, a glittering sun path on the water and flare ghosts.
void paint_sun_glare(Canvas& canvas, Rng& rng) {
  const double f = canvas.f, cx = canvas.cx, cy = canvas.cy, horizon = canvas.horizon;
  const int cw = canvas.cw;
  const double su = cx + f * std::tan(12.0 * kPi / 180.0);
  const double sv = horizon - f * std::tan(6.0 * kPi / 180.0);
  add_glow(canvas.image, {su, sv}, 0.45 * cw, {160, 190, 210}, 1.0);
  add_glow(canvas.image, {su, sv}, 0.06 * cw, {255, 255, 255}, 1.5);
  for (int y = static_cast<int>(horizon); y < canvas.ch; ++y) {
    const double spread = 0.01 * cw + 0.25 * (y - horizon);
    auto* row = canvas.image.ptr<cv::Vec3b>(y);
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
    add_glow(canvas.image, p, 0.02 * cw * k, {40, 60, 50}, 0.8);
  }
}

// Vignetting: darker towards the image corners.
void apply_vignetting(Canvas& canvas) {
  for (int y = 0; y < canvas.ch; ++y) {
    auto* row = canvas.image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < canvas.cw; ++x) {
      const double dx = (x - canvas.cx) / (0.5 * canvas.w), dy = (y - canvas.cy) / (0.5 * canvas.h);
      const double g = 1.0 - 0.12 * (dx * dx + dy * dy) * 0.5;
      for (int c = 0; c < 3; ++c)
        row[x][c] = cv::saturate_cast<uchar>(row[x][c] * g);
    }
  }
}

// Lens distortion: each (distorted) canvas pixel samples the undistorted canvas.
cv::Mat distort(const Canvas& canvas, const geometry::CameraModel& cam, int margin_px) {
  cv::Mat map_x(canvas.ch, canvas.cw, CV_32F), map_y(canvas.ch, canvas.cw, CV_32F);
  for (int y = 0; y < canvas.ch; ++y) {
    auto* mx = map_x.ptr<float>(y);
    auto* my = map_y.ptr<float>(y);
    for (int x = 0; x < canvas.cw; ++x) {
      const Eigen::Vector2d uv = cam.undistort_to_pixel({x - margin_px, y - margin_px});
      mx[x] = static_cast<float>(uv.x() + margin_px);
      my[x] = static_cast<float>(uv.y() + margin_px);
    }
  }
  cv::Mat out;
  cv::remap(canvas.image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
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
  return Shading{light_, fog_color_, extinction_per_m_}.shade(albedo, distance_m);
}

void Renderer::build_background() {
  const Scenario& s = scenario_;
  Canvas canvas;
  canvas.w = rig_.width_px();
  canvas.h = rig_.height_px();
  margin_px_ = static_cast<int>(std::lround(0.07 * canvas.w)) + 4;
  canvas.cw = canvas.w + 2 * margin_px_;
  canvas.ch = canvas.h + 2 * margin_px_;
  canvas.f = rig_.fx();
  canvas.cx = 0.5 * canvas.w + margin_px_;
  canvas.cy = 0.5 * canvas.h + margin_px_;
  canvas.horizon = canvas.cy;
  canvas.cam_h = s.camera.mount_height_m;
  canvas.pal = palette(s.world.time_of_day, s.world.weather);
  canvas.shading = Shading{light_, fog_color_, extinction_per_m_};
  canvas.night = s.world.time_of_day == TimeOfDay::kNight;
  canvas.dusk = s.world.time_of_day == TimeOfDay::kNightfall;
  Rng rng(mix_seed(seed_, 0xB6));

  nominal_pose_ = BodyPose{};
  nominal_pose_.position_m = Eigen::Vector3d(0.0, world_.ego_at(0.0).pose.position_m.y(), 0.0);
  canvas.w_to_cam = rig_.world_to_camera(nominal_pose_);
  canvas.image = cv::Mat(canvas.ch, canvas.cw, CV_8UC3);

  // The random draws in this order: clouds, water texture, far shore, bank features, lit windows, glare.
  paint_sky_and_water(canvas);
  paint_clouds(canvas, s.world.weather, rng);
  paint_water_texture(canvas, rng);
  const Waterway& ww = world_.waterway();
  const double far_shore = far_shore_m(ww.type);
  paint_far_shore(canvas, ww, far_shore, rng);
  std::vector<BankFeature> features = place_bank_features(ww.type, far_shore, canvas.night, rng);
  paint_bank_faces(canvas, ww, far_shore);
  paint_bank_features(canvas, ww, std::move(features), rng);
  if (s.world.glare && !canvas.night) paint_sun_glare(canvas, rng);
  apply_vignetting(canvas);
  background_ = distort(canvas, rig_.camera(), margin_px_);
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
