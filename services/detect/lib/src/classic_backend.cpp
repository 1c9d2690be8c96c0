#include "classic_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "usvt/common/log.hpp"

namespace usvt::detect {

namespace {

constexpr int kBins = 256;
constexpr int kEdgeRun = 3;        // rows in a row that must leave the water colour to end the water
constexpr int kStatsHalfBand = 2;  // rows either side pooled into a row's background statistics
constexpr int kHorizonBandPx = 2;  // pixels this close to the horizon may match either region

struct RowStats {
  std::array<float, 3> median{};
  std::array<float, 3> sigma{};
  bool valid = false;
};

// Per-row, per-region (0 sky, 1 water) channel histograms, pooled over +-kStatsHalfBand rows, reduced to
// median and robust sigma (IQR / 1.349).
void background_stats(const cv::Mat& bgr, const HorizonLine& horizon, std::vector<int>& hist,
                      std::vector<RowStats>& stats) {
  const int rows = bgr.rows;
  const int cols = bgr.cols;
  hist.assign(static_cast<std::size_t>(rows) * 2 * 3 * kBins, 0);
  std::vector<int> counts(static_cast<std::size_t>(rows) * 2, 0);
  auto h_at = [&](int y, int region, int c) {
    return hist.data() + ((static_cast<std::size_t>(y) * 2 + region) * 3 + c) * kBins;
  };
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      const int region = (!horizon.found || y >= horizon.at(x)) ? 1 : 0;
      for (int c = 0; c < 3; ++c)
        ++h_at(y, region, c)[p[3 * x + c]];
      ++counts[static_cast<std::size_t>(y) * 2 + region];
    }
  }
  stats.assign(static_cast<std::size_t>(rows) * 2, RowStats{});
  std::array<int, kBins> pooled{};
  for (int y = 0; y < rows; ++y) {
    for (int region = 0; region < 2; ++region) {
      int total = 0;
      const int y0 = std::max(0, y - kStatsHalfBand);
      const int y1 = std::min(rows - 1, y + kStatsHalfBand);
      for (int yy = y0; yy <= y1; ++yy)
        total += counts[static_cast<std::size_t>(yy) * 2 + region];
      RowStats& s = stats[static_cast<std::size_t>(y) * 2 + region];
      if (total < 8) continue;
      s.valid = true;
      for (int c = 0; c < 3; ++c) {
        pooled.fill(0);
        for (int yy = y0; yy <= y1; ++yy) {
          const int* h = h_at(yy, region, c);
          for (int b = 0; b < kBins; ++b)
            pooled[static_cast<std::size_t>(b)] += h[b];
        }
        // Quantiles by walking the cumulative histogram once.
        const double targets[3] = {0.25 * total, 0.5 * total, 0.75 * total};
        double q[3] = {0, 0, 0};
        int t = 0;
        int cumulative = 0;
        for (int b = 0; b < kBins && t < 3; ++b) {
          cumulative += pooled[static_cast<std::size_t>(b)];
          while (t < 3 && cumulative >= targets[t])
            q[t++] = b;
        }
        s.median[static_cast<std::size_t>(c)] = static_cast<float>(q[1]);
        s.sigma[static_cast<std::size_t>(c)] = static_cast<float>((q[2] - q[0]) / 1.349);
      }
    }
  }
}

class ClassicBackend final : public DetectorBackend {
 public:
  explicit ClassicBackend(const ClassicConfig& config) : config_(config) {}

  [[nodiscard]] int decode_reduction(int /*full_width*/, int /*full_height*/) const override {
    return config_.decode_reduction;
  }

  [[nodiscard]] Expected<std::vector<Detection>> run(const CameraFrame& /*frame*/,
                                                     const DecodedImage& image) override {
    double shrink = 1.0;
    if (image.bgr.cols > config_.work_width) {
      shrink = static_cast<double>(config_.work_width) / image.bgr.cols;
      cv::resize(image.bgr, work_, cv::Size(), shrink, shrink, cv::INTER_AREA);
    } else {
      work_ = image.bgr;
    }
    const HorizonLine horizon = estimate_horizon(work_, config_);
    usvt::log::get().debug("classic: work {}x{}, waterline found {} y = {:.1f} + {:.4f} x", work_.cols,
                           work_.rows, horizon.found, horizon.intercept, horizon.slope);
    background_stats(work_, horizon, hist_, stats_);
    foreground(horizon);
    return blobs(horizon, image.to_full_x / shrink, image.to_full_y / shrink);
  }

  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "classic backend: JPEG decode 1/" << config_.decode_reduction << ", work width "
        << config_.work_width << " px, deviation > " << config_.deviation_threshold
        << " sigma, blobs >= " << config_.min_area_px << " px";
    return out.str();
  }

 private:
  // Robust z-score of each pixel against its row's background; foreground mask where above the threshold.
  void foreground(const HorizonLine& horizon) {
    const int rows = work_.rows;
    const int cols = work_.cols;
    deviation_.create(rows, cols, CV_32F);
    mask_.create(rows, cols, CV_8U);
    const float floor = static_cast<float>(config_.noise_floor);
    const float ceiling = static_cast<float>(std::max(config_.noise_ceiling, config_.noise_floor));
    const float threshold = static_cast<float>(config_.deviation_threshold);
    auto z_of = [&](const std::uint8_t* px, const RowStats& s) {
      if (!s.valid) return 1e9F;
      float z = 0.0F;
      for (std::size_t c = 0; c < 3; ++c) {
        const float d =
            std::abs(static_cast<float>(px[c]) - s.median[c]) / std::clamp(s.sigma[c], floor, ceiling);
        z = std::max(z, d);
      }
      return z;
    };
    upper_.create(rows, cols, CV_8U);
    const double seed_band = std::max(1.0, config_.seed_band_frac * rows);
    for (int y = 0; y < rows; ++y) {
      const std::uint8_t* p = work_.ptr<std::uint8_t>(y);
      float* dev = deviation_.ptr<float>(y);
      std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
      std::uint8_t* u = upper_.ptr<std::uint8_t>(y);
      const RowStats& sky = stats_[static_cast<std::size_t>(y) * 2];
      const RowStats& water = stats_[static_cast<std::size_t>(y) * 2 + 1];
      for (int x = 0; x < cols; ++x) {
        const std::uint8_t* px = p + 3 * x;
        // Water pixels (and the band at the waterline, which may match either side) form the blob mask;
        // pixels above the waterline only serve to extend a blob upwards (superstructure).
        float z = 0.0F;
        float z_up = 0.0F;
        if (!horizon.found) {
          z = z_of(px, water);
        } else {
          const double dy = y - horizon.at(x);
          if (std::abs(dy) <= kHorizonBandPx) {
            z = std::min(z_of(px, sky), z_of(px, water));
            z_up = z;
          } else if (dy > 0) {
            z = z_of(px, water);
          } else {
            z_up = z_of(px, sky);
            if (dy >= -seed_band) z = z_up;  // hulls at the far bank stand just above the waterline
          }
        }
        if (z > 1e8F) z = 0.0F;  // no statistics: treat as background
        if (z_up > 1e8F) z_up = 0.0F;
        dev[x] = z;
        m[x] = z > threshold ? 255 : 0;
        u[x] = z_up > threshold ? 255 : 0;
      }
    }
    if (config_.close_kernel_px > 1) {
      const cv::Mat kernel = cv::getStructuringElement(
          cv::MORPH_RECT, cv::Size(config_.close_kernel_px, config_.close_kernel_px));
      cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, kernel);
    }
  }

  std::vector<Detection> blobs(const HorizonLine& horizon, double to_full_x, double to_full_y) {
    std::vector<Detection> out;
    const int n = cv::connectedComponentsWithStats(mask_, labels_, blob_stats_, centroids_, 8, CV_32S);
    if (n <= 1) return out;
    std::vector<double> z_sum(static_cast<std::size_t>(n), 0.0);
    for (int y = 0; y < labels_.rows; ++y) {
      const int* l = labels_.ptr<int>(y);
      const float* dev = deviation_.ptr<float>(y);
      for (int x = 0; x < labels_.cols; ++x) {
        if (l[x] > 0) z_sum[static_cast<std::size_t>(l[x])] += std::min(dev[x], 50.0F);
      }
    }
    const double width_limit = config_.max_width_frac * work_.cols;
    const double margin = config_.horizon_margin_frac * work_.rows;
    for (int i = 1; i < n; ++i) {
      const int left = blob_stats_.at<int>(i, cv::CC_STAT_LEFT);
      int top = blob_stats_.at<int>(i, cv::CC_STAT_TOP);
      const int width = blob_stats_.at<int>(i, cv::CC_STAT_WIDTH);
      int height = blob_stats_.at<int>(i, cv::CC_STAT_HEIGHT);
      const int area = blob_stats_.at<int>(i, cv::CC_STAT_AREA);
      if (area < config_.min_area_px) continue;
      usvt::log::get().debug("classic: blob x {} y {} w {} h {} area {}", left, top, width, height, area);
      if (width > width_limit) continue;
      if (left == 0 && left + width >= work_.cols) continue;
      const double bottom = top + height;
      if (horizon.found && bottom < horizon.at(left + 0.5 * width) - margin) continue;  // in the sky
      if (horizon.found && top <= horizon.at(left + 0.5 * width) + kHorizonBandPx + 1) {
        // At the waterline: grow upwards through rows mostly unlike the sky/shore behind (superstructure).
        const int limit = std::max(0, top - std::max(4 * height, work_.rows / 10));
        int misses = 0;
        for (int y = top - 1; y >= limit && misses <= 1; --y) {
          const std::uint8_t* u = upper_.ptr<std::uint8_t>(y);
          int on = 0;
          for (int x = left; x < left + width; ++x)
            on += u[x] ? 1 : 0;
          if (on * 10 >= width * 4) {
            height += top - y;
            top = y;
            misses = 0;
          } else {
            ++misses;
          }
        }
      }
      if (static_cast<double>(width) / height > config_.max_aspect) continue;
      const double evidence = z_sum[static_cast<std::size_t>(i)] / area / config_.deviation_threshold;
      const double size_term =
          std::min(1.0, std::sqrt(static_cast<double>(area) / (4.0 * config_.min_area_px)));
      const double score = 0.1 + 0.9 * (1.0 - std::exp(-(std::max(evidence, 1.0) - 1.0))) * size_term;
      const double pad_x = config_.box_padding_frac * width;
      const double pad_y = config_.box_padding_frac * height;
      Detection d;
      d.box = BoxTlwh{(left - pad_x) * to_full_x, (top - pad_y) * to_full_y, (width + 2 * pad_x) * to_full_x,
                      (height + 2 * pad_y) * to_full_y};
      d.class_id = config_.class_id;
      d.score = score;
      out.push_back(d);
    }
    return out;
  }

  ClassicConfig config_;
  cv::Mat work_, deviation_, mask_, upper_, labels_, blob_stats_, centroids_;
  std::vector<int> hist_;
  std::vector<RowStats> stats_;
};

}  // namespace

HorizonLine estimate_horizon(const cv::Mat& bgr, const ClassicConfig& config) {
  HorizonLine line;
  const int rows = bgr.rows;
  const int cols = bgr.cols;
  const int strips = std::min(config.horizon_strips, std::max(1, cols / 8));
  if (rows < 8 * kEdgeRun) return line;
  // Per strip: row-mean colour profile, then the waterline of that strip.
  std::vector<cv::Point2d> points;
  std::vector<double> profile(static_cast<std::size_t>(rows) * 3);
  for (int s = 0; s < strips; ++s) {
    const int x0 = s * cols / strips;
    const int x1 = (s + 1) * cols / strips;
    for (int y = 0; y < rows; ++y) {
      const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
      double sum[3] = {0, 0, 0};
      for (int x = x0; x < x1; ++x) {
        for (int c = 0; c < 3; ++c)
          sum[c] += p[3 * x + c];
      }
      for (int c = 0; c < 3; ++c)
        profile[static_cast<std::size_t>(y) * 3 + c] = sum[c] / (x1 - x0);
    }
    // Bottom-up: the rows nearest the camera are water; follow the slowly changing water colour upwards and
    // stop at the first run of kEdgeRun rows that differ from it by more than waterline_step (shore, sky, a
    // hull).
    const int start = rows - 1 - rows / 10;
    double ref[3] = {0, 0, 0};
    int n_ref = 0;
    for (int y = start; y < rows; ++y, ++n_ref) {
      for (int c = 0; c < 3; ++c)
        ref[c] += profile[static_cast<std::size_t>(y) * 3 + c];
    }
    for (double& r : ref)
      r /= std::max(n_ref, 1);
    int run = 0;
    int waterline = -1;
    for (int y = start - 1; y >= 0; --y) {
      double diff = 0.0;
      for (int c = 0; c < 3; ++c)
        diff += std::abs(profile[static_cast<std::size_t>(y) * 3 + c] - ref[c]);
      if (diff > config.waterline_step) {
        if (++run >= kEdgeRun) {
          waterline = y + kEdgeRun;
          break;
        }
      } else {
        run = 0;
        for (int c = 0; c < 3; ++c)
          ref[c] = 0.5 * ref[c] + 0.5 * profile[static_cast<std::size_t>(y) * 3 + c];
      }
    }
    if (waterline > 0) points.emplace_back(0.5 * (x0 + x1), waterline);
  }
  if (points.empty()) return line;
  // Consensus line: the pair (or single point, flat) with most inliers, refit by least squares on them.
  const double tolerance = std::max(2.0, 0.01 * rows);
  const double max_slope = std::tan(config.horizon_max_tilt_deg * M_PI / 180.0);
  auto inliers_of = [&](double intercept, double slope, std::vector<int>& idx) {
    idx.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (std::abs(points[i].y - (intercept + slope * points[i].x)) <= tolerance)
        idx.push_back(static_cast<int>(i));
    }
  };
  std::vector<int> best_idx, idx;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i; j < points.size(); ++j) {
      double slope = 0.0;
      if (j != i) slope = (points[j].y - points[i].y) / (points[j].x - points[i].x);
      if (std::abs(slope) > max_slope) continue;
      inliers_of(points[i].y - slope * points[i].x, slope, idx);
      if (idx.size() > best_idx.size()) best_idx = idx;
    }
  }
  if (best_idx.empty()) return line;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i : best_idx) {
    const auto& p = points[static_cast<std::size_t>(i)];
    sx += p.x;
    sy += p.y;
    sxx += p.x * p.x;
    sxy += p.x * p.y;
  }
  const double m = static_cast<double>(best_idx.size());
  const double denom = m * sxx - sx * sx;
  line.slope = std::abs(denom) > 1e-9 ? (m * sxy - sx * sy) / denom : 0.0;
  if (std::abs(line.slope) > max_slope) line.slope = 0.0;
  line.intercept = (sy - line.slope * sx) / m;
  line.found = true;
  return line;
}

Expected<std::unique_ptr<DetectorBackend>> make_classic_backend(const ClassicConfig& config) {
  return std::unique_ptr<DetectorBackend>(std::make_unique<ClassicBackend>(config));
}

}  // namespace usvt::detect
