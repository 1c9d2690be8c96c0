#pragma once
// Camera image synthesis with OpenCV drawing. The static background (sky, far shore, banks, water texture,
// sun glare, vignetting) is drawn once per sequence on a canvas larger than the image, with the lens
// distortion applied by one remap; each frame warps it by the camera's sway (an affine fitted to three
// directions at infinity under the actual pose), then draws bridges, targets (class silhouettes, lights at
// night, fog by distance), rain or snow and lens droplets. Frames are a pure function of (scenario, seed,
// frame): render() is const and safe to call from several threads.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "usvt/sim/scenario.hpp"
#include "usvt/sim/view.hpp"
#include "usvt/sim/world.hpp"

namespace usvt::sim {

class Renderer {
 public:
  Renderer(const Scenario& scenario, const World& world, const SensorRig& rig, std::vector<Droplet> droplets,
           std::uint64_t seed);

  // BGR image of one frame.
  [[nodiscard]] cv::Mat render(const FrameView& view) const;

  [[nodiscard]] const std::vector<Droplet>& droplets() const { return droplets_; }

 private:
  void build_background();
  [[nodiscard]] cv::Vec3d shade(const std::array<double, 3>& albedo_bgr, double distance_m) const;
  void draw_bridge(cv::Mat& image, const BridgeView& bridge) const;
  void draw_target(cv::Mat& image, const TargetView& target, const FrameView& view) const;
  void draw_weather(cv::Mat& image, std::uint32_t frame) const;
  void draw_droplets(cv::Mat& image, std::uint32_t frame) const;

  const Scenario& scenario_;
  const World& world_;
  const SensorRig& rig_;
  std::vector<Droplet> droplets_;
  std::uint64_t seed_;
  int margin_px_ = 0;
  cv::Mat background_;  // (h + 2 margin) x (w + 2 margin), distorted, nominal pose
  BodyPose nominal_pose_;
  double light_ = 1.0;  // ambient light factor
  cv::Vec3d fog_color_;
  double extinction_per_m_ = 0.0;
};

}  // namespace usvt::sim
