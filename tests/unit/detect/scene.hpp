#pragma once
// Synthetic water scenes for the detect tests: a sky gradient, a horizon, noisy water and dark hulls.

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/types/sensor.hpp"

namespace usvt::detect::test {

struct Hull {
  cv::Rect hull;            // dark hull, bottom at the waterline
  cv::Rect superstructure;  // lighter cabin on top (empty: none)
};

inline cv::Mat water_scene(int width, int height, int horizon_y, const std::vector<Hull>& hulls, int seed) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    cv::Vec3b colour;
    if (y < horizon_y) {
      const double t = static_cast<double>(y) / horizon_y;  // sky: deep blue at the top, pale at the horizon
      colour = cv::Vec3b(static_cast<uchar>(200 + 40 * t), static_cast<uchar>(150 + 60 * t),
                         static_cast<uchar>(100 + 90 * t));
    } else {
      const double t =
          static_cast<double>(y - horizon_y) / (height - horizon_y);  // water darkens to the camera
      colour = cv::Vec3b(static_cast<uchar>(130 - 40 * t), static_cast<uchar>(110 - 40 * t),
                         static_cast<uchar>(70 - 30 * t));
    }
    img.row(y).setTo(colour);
  }
  cv::Mat noise(height, width, CV_16SC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(4));
  cv::Mat water = img.rowRange(horizon_y, height);
  cv::Mat water16;
  water.convertTo(water16, CV_16SC3);
  water16 += noise.rowRange(horizon_y, height);
  water16.convertTo(water, CV_8UC3);
  for (const auto& h : hulls) {
    cv::rectangle(img, h.hull, cv::Scalar(45, 45, 50), cv::FILLED);
    if (!h.superstructure.empty())
      cv::rectangle(img, h.superstructure, cv::Scalar(225, 225, 225), cv::FILLED);
  }
  return img;
}

inline CameraFrame jpeg_frame(const cv::Mat& img, std::uint32_t index) {
  CameraFrame frame;
  frame.sequence = "synthetic";
  frame.frame = index;
  frame.stamp_ns = static_cast<std::int64_t>(index) * 33'333'333;
  frame.encoding = ImageEncoding::kJpeg;
  frame.width_px = static_cast<std::uint32_t>(img.cols);
  frame.height_px = static_cast<std::uint32_t>(img.rows);
  cv::imencode(".jpg", img, frame.data, {cv::IMWRITE_JPEG_QUALITY, 90});
  return frame;
}

inline CameraFrame bgr_frame(const cv::Mat& img, std::uint32_t index) {
  CameraFrame frame;
  frame.sequence = "synthetic";
  frame.frame = index;
  frame.encoding = ImageEncoding::kBgr8;
  frame.width_px = static_cast<std::uint32_t>(img.cols);
  frame.height_px = static_cast<std::uint32_t>(img.rows);
  const cv::Mat packed = img.isContinuous() ? img : img.clone();
  frame.data.assign(packed.datastart, packed.dataend);
  return frame;
}

}  // namespace usvt::detect::test
