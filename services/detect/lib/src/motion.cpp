#include "usvt/detect/motion.hpp"

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace usvt::detect {

struct MotionEstimator::Impl {
  MotionConfig config;
  MotionCounters counters;
  cv::Mat previous;             // work-size grey image of the previous frame
  double previous_to_full = 0;  // full px per work px of the previous frame
  cv::Mat work;
  std::vector<cv::Point2f> corners, tracked;
  std::vector<unsigned char> status;
  std::vector<float> error;

  GlobalMotion update(const cv::Mat& grey, double full_scale) {
    ++counters.frames;
    GlobalMotion motion;
    if (grey.empty() || !(full_scale > 0.0)) {
      previous.release();
      ++counters.invalid_first_frame;
      return motion;
    }
    const double shrink =
        grey.cols > config.work_width ? static_cast<double>(config.work_width) / grey.cols : 1.0;
    if (shrink < 1.0) {
      cv::resize(grey, work, cv::Size(), shrink, shrink, cv::INTER_AREA);
    } else {
      grey.copyTo(work);
    }
    const double to_full = full_scale / shrink;
    const bool comparable =
        !previous.empty() && previous.size() == work.size() && std::abs(previous_to_full - to_full) < 1e-9;
    if (!comparable) {
      ++counters.invalid_first_frame;
    } else {
      motion = estimate(to_full);
    }
    std::swap(previous, work);
    previous_to_full = to_full;
    return motion;
  }

  GlobalMotion estimate(double to_full) {
    GlobalMotion motion;
    try {
      corners.clear();
      cv::goodFeaturesToTrack(previous, corners, config.max_features, config.feature_quality,
                              config.min_feature_distance_px);
      if (static_cast<int>(corners.size()) < config.min_features) {
        ++counters.invalid_featureless;
        return motion;
      }
      cv::calcOpticalFlowPyrLK(previous, work, corners, tracked, status, error);
      std::vector<cv::Point2f> from, to;
      for (std::size_t i = 0; i < corners.size(); ++i) {
        if (status[i]) {
          from.push_back(corners[i]);
          to.push_back(tracked[i]);
        }
      }
      if (static_cast<int>(from.size()) < config.min_inliers) {
        ++counters.invalid_fit;
        return motion;
      }
      std::vector<unsigned char> inliers;
      const cv::Mat affine =
          cv::estimateAffinePartial2D(from, to, inliers, cv::RANSAC, config.ransac_reproj_px);
      int inlier_count = 0;
      for (unsigned char v : inliers)
        inlier_count += v ? 1 : 0;
      if (affine.empty() || inlier_count < config.min_inliers) {
        ++counters.invalid_fit;
        return motion;
      }
      // Work px -> full px: the linear part is unchanged, the translation scales.
      const double* a = affine.ptr<double>();
      motion.affine = {a[0], a[1], a[2] * to_full, a[3], a[4], a[5] * to_full};
      for (double v : motion.affine) {
        if (!std::isfinite(v)) {
          ++counters.invalid_fit;
          return GlobalMotion{};
        }
      }
      motion.valid = true;
      ++counters.valid;
    } catch (const cv::Exception&) {
      ++counters.invalid_fit;
      return GlobalMotion{};
    }
    return motion;
  }
};

MotionEstimator::MotionEstimator(const MotionConfig& config) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
}
MotionEstimator::~MotionEstimator() = default;
MotionEstimator::MotionEstimator(MotionEstimator&&) noexcept = default;
MotionEstimator& MotionEstimator::operator=(MotionEstimator&&) noexcept = default;

GlobalMotion MotionEstimator::update(const std::uint8_t* grey, int width, int height, int stride,
                                     double full_scale) {
  if (grey == nullptr || width <= 0 || height <= 0 || stride < width)
    return impl_->update(cv::Mat(), full_scale);
  const cv::Mat view(height, width, CV_8UC1, const_cast<std::uint8_t*>(grey),
                     static_cast<std::size_t>(stride));
  return impl_->update(view, full_scale);
}

GlobalMotion MotionEstimator::update_bgr(const std::uint8_t* bgr, int width, int height, int stride,
                                         double full_scale) {
  if (bgr == nullptr || width <= 0 || height <= 0 || stride < 3 * width) {
    return impl_->update(cv::Mat(), full_scale);
  }
  const cv::Mat view(height, width, CV_8UC3, const_cast<std::uint8_t*>(bgr),
                     static_cast<std::size_t>(stride));
  cv::Mat grey;
  cv::cvtColor(view, grey, cv::COLOR_BGR2GRAY);
  return impl_->update(grey, full_scale);
}

void MotionEstimator::reset() {
  impl_->previous.release();
}

const MotionCounters& MotionEstimator::counters() const {
  return impl_->counters;
}

}  // namespace usvt::detect
