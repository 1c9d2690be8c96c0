#include "classic_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/common/log.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace usvt::detect {

namespace {

constexpr int kBins = 256;

using Colour = std::array<float, 3>;

// Median and robust sigma (IQR / 1.349) per channel of the pixels counted in `hist` (3 x kBins).
void robust_stats(const int* hist, int total, Colour& median, Colour& sigma) {
  for (std::size_t c = 0; c < 3; ++c) {
    const int* h = hist + c * kBins;
    const double targets[3] = {0.25 * total, 0.5 * total, 0.75 * total};
    int q[3] = {0, 0, 0};
    int t = 0;
    int cumulative = 0;
    for (int b = 0; b < kBins && t < 3; ++b) {
      cumulative += h[b];
      while (t < 3 && cumulative >= targets[t])
        q[t++] = b;
    }
    median[c] = static_cast<float>(q[1]);
    sigma[c] = static_cast<float>((q[2] - q[0]) / 1.349);
  }
}

BoxTlwh clip_to_frame(const BoxTlwh& box, int width, int height) {
  const double left = std::clamp(box.left, 0.0, static_cast<double>(width));
  const double top = std::clamp(box.top, 0.0, static_cast<double>(height));
  const double right = std::clamp(box.left + box.width, left, static_cast<double>(width));
  const double bottom = std::clamp(box.top + box.height, top, static_cast<double>(height));
  return BoxTlwh{left, top, right - left, bottom - top};
}

class ClassicBackend final : public DetectorBackend {
 public:
  explicit ClassicBackend(const ClassicConfig& config) : config_(config) {}

  [[nodiscard]] int decode_reduction(int /*full_width*/, int /*full_height*/) const override {
    return config_.decode_reduction;
  }

  [[nodiscard]] Expected<std::vector<Detection>> run(const CameraFrame& frame,
                                                     const DecodedImage& image) override {
    double shrink = 1.0;
    if (image.bgr.cols > config_.work_width) {
      shrink = static_cast<double>(config_.work_width) / image.bgr.cols;
      cv::resize(image.bgr, work_, cv::Size(), shrink, shrink, cv::INTER_AREA);
    } else {
      work_ = image.bgr;
    }
    std::vector<Detection> out;
    if (work_.rows < kMinRows || work_.cols < kMinRows) return out;
    if (!segment_water()) {
      usvt::log::get().debug("classic: no water found at the bottom of the {}x{} work image", work_.cols,
                             work_.rows);
      return out;
    }
    shoreline();
    candidates();
    // From the work image's actual size (the resize rounds it), so boxes end at the frame's edge.
    out = blobs(image.to_full_x * image.bgr.cols / work_.cols, image.to_full_y * image.bgr.rows / work_.rows);
    out = nms_class_aware(std::move(out), config_.nms_iou, std::numeric_limits<int>::max());
    for (auto& d : out)  // box_padding_frac may reach past the frame
      d.box = clip_to_frame(d.box, image.full_width, image.full_height);
    if (!config_.debug_dir.empty())
      write_debug_image(frame, out, shrink / image.to_full_x, shrink / image.to_full_y);
    return out;
  }

  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "classic backend: JPEG decode 1/" << config_.decode_reduction << ", work width "
        << config_.work_width << " px, water within " << config_.water_threshold << " sigma, objects > "
        << config_.deviation_threshold << " sigma, blobs >= " << config_.min_area_px << " px";
    return out.str();
  }

 private:
  static constexpr int kMinRows = 16;
  static constexpr int kContactRows = 2;  // water this close below a blob's bottom counts as contact

  [[nodiscard]] float z_of(const std::uint8_t* px, const Colour& median, const Colour& inv_sigma) const {
    float z = 0.0F;
    for (std::size_t c = 0; c < 3; ++c)
      z = std::max(z, std::abs(static_cast<float>(px[c]) - median[c]) * inv_sigma[c]);
    return z;
  }

  void set_reference(std::size_t y, const Colour& median, const Colour& sigma) {
    const float floor = static_cast<float>(config_.noise_floor);
    const float ceiling = static_cast<float>(std::max(config_.noise_ceiling, config_.noise_floor));
    row_median_[y] = median;
    for (std::size_t c = 0; c < 3; ++c)
      row_inv_sigma_[y][c] = 1.0F / std::clamp(sigma[c], floor, ceiling);
  }

  // Water = pixels connected to the bottom rows through pixels that match the water colour of their row.
  // Row by row upwards: a pixel is water when it matches the reference of the row below and touches water
  // there (or, within the row, a water neighbour); the reference then follows the water of this row.
  bool segment_water() {
    const int rows = work_.rows;
    const int cols = work_.cols;
    water_.create(rows, cols, CV_8U);
    water_.setTo(0);
    row_median_.assign(static_cast<std::size_t>(rows), Colour{});
    row_inv_sigma_.assign(static_cast<std::size_t>(rows), Colour{});
    row_has_water_.assign(static_cast<std::size_t>(rows), 0);
    std::vector<int> hist(3 * kBins);
    // Initial reference: the bottom band, all pixels.
    const int band = std::max(2, rows / 20);
    std::fill(hist.begin(), hist.end(), 0);
    for (int y = rows - band; y < rows; ++y) {
      const std::uint8_t* p = work_.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x)
        for (int c = 0; c < 3; ++c)
          ++hist[static_cast<std::size_t>(c * kBins + p[3 * x + c])];
    }
    Colour median{}, sigma{};
    robust_stats(hist.data(), band * cols, median, sigma);
    water_brightness_ = std::max({median[0], median[1], median[2]});
    Colour ref_median = median;
    Colour ref_sigma = sigma;
    const float threshold = static_cast<float>(config_.water_threshold);
    const float loose = threshold * static_cast<float>(config_.water_guard);
    const float local = static_cast<float>(config_.water_step);
    // Blur scales with the image: 2 px of a 480 px work image, 1 px (the neighbour) of a 240 px one.
    const int baseline = std::max(1, static_cast<int>(std::lround(config_.water_step_baseline_frac * cols)));
    const int min_count = std::max(3, static_cast<int>(config_.min_water_frac * cols));
    std::vector<std::uint8_t> match(static_cast<std::size_t>(cols));
    water_top_row_ = rows;
    int narrowest = cols;
    const int leak_growth = std::max(1, static_cast<int>(config_.leak_growth_frac * cols));
    for (int y = rows - 1; y >= 0; --y) {
      const std::size_t yi = static_cast<std::size_t>(y);
      set_reference(yi, ref_median, ref_sigma);
      const std::uint8_t* p = work_.ptr<std::uint8_t>(y);
      std::uint8_t* w = water_.ptr<std::uint8_t>(y);
      const std::uint8_t* below = y + 1 < rows ? water_.ptr<std::uint8_t>(y + 1) : nullptr;
      const std::uint8_t* p_below = y + 1 < rows ? work_.ptr<std::uint8_t>(y + 1) : nullptr;
      // The same rows `baseline` below (clipped at the bottom): a ramp must also be gentle over that span.
      const std::uint8_t* p_back =
          y + 1 < rows ? work_.ptr<std::uint8_t>(std::min(rows - 1, y + baseline)) : nullptr;
      const std::uint8_t* w_back =
          y + 1 < rows ? water_.ptr<std::uint8_t>(std::min(rows - 1, y + baseline)) : nullptr;
      const Colour& inv = row_inv_sigma_[yi];
      // 2: matches the row's water colour; 1: within the loose guard, water if it continues a water
      // neighbour smoothly (brightness ramps of glare and haze); 0: not water.
      for (int x = 0; x < cols; ++x) {
        const float z = z_of(p + 3 * x, row_median_[yi], inv);
        match[static_cast<std::size_t>(x)] = z <= threshold ? 2 : z <= loose ? 1 : 0;
      }
      auto continues = [&](const std::uint8_t* a, const std::uint8_t* b) {
        float d = 0.0F;
        for (std::size_t c = 0; c < 3; ++c)
          d = std::max(d, std::abs(static_cast<float>(a[c]) - static_cast<float>(b[c])) * inv[c]);
        return d <= local;
      };
      // Continues the neighbour `b` and, where the pixel `back` further along that direction is water, that
      // one too: the soft edge of a hull climbs in small steps but differs from the water a few pixels back.
      auto ramp = [&](const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* back,
                      bool back_water) { return continues(a, b) && (!back_water || continues(a, back)); };
      for (int x = 0; x < cols; ++x) {
        const std::uint8_t m = match[static_cast<std::size_t>(x)];
        if (m == 0) continue;
        if (below == nullptr) {
          if (m == 2) w[x] = 255;
          continue;
        }
        for (int nx = std::max(0, x - 1); nx <= std::min(cols - 1, x + 1) && !w[x]; ++nx) {
          if (below[nx] && (m == 2 || ramp(p + 3 * x, p_below + 3 * nx, p_back + 3 * nx, w_back[nx] != 0)))
            w[x] = 255;
        }
      }
      for (int x = 1; x < cols; ++x) {
        const std::uint8_t m = match[static_cast<std::size_t>(x)];
        const int xb = std::max(0, x - baseline);
        if (!w[x] && m && w[x - 1] && (m == 2 || ramp(p + 3 * x, p + 3 * (x - 1), p + 3 * xb, w[xb] != 0)))
          w[x] = 255;
      }
      for (int x = cols - 2; x >= 0; --x) {
        const std::uint8_t m = match[static_cast<std::size_t>(x)];
        const int xb = std::min(cols - 1, x + baseline);
        if (!w[x] && m && w[x + 1] && (m == 2 || ramp(p + 3 * x, p + 3 * (x + 1), p + 3 * xb, w[xb] != 0)))
          w[x] = 255;
      }
      std::fill(hist.begin(), hist.end(), 0);
      int count = 0;
      for (int x = 0; x < cols; ++x) {
        if (!w[x]) continue;
        ++count;
        for (int c = 0; c < 3; ++c)
          ++hist[static_cast<std::size_t>(c * kBins + p[3 * x + c])];
      }
      // Water narrows towards the horizon; a row with much more water than the narrowest row below has
      // leaked through a gap into the sky (fog, haze) or onto land: the water ends below it.
      const bool leaked = count > narrowest + leak_growth;
      narrowest = std::min(narrowest, count);
      if (count < min_count || leaked) {
        // The water ends here; rows above keep the last reference (for the evidence of superstructure).
        std::fill(w, w + cols, 0);
        for (int yy = y - 1; yy >= 0; --yy)
          set_reference(static_cast<std::size_t>(yy), ref_median, ref_sigma);
        break;
      }
      row_has_water_[yi] = 1;
      water_top_row_ = y;
      robust_stats(hist.data(), count, median, sigma);
      const float follow = static_cast<float>(config_.reference_follow);
      for (std::size_t c = 0; c < 3; ++c) {
        ref_median[c] += follow * (median[c] - ref_median[c]);
        ref_sigma[c] += follow * (sigma[c] - ref_sigma[c]);
      }
    }
    return water_top_row_ < rows;
  }

  // Per column the topmost water pixel, and the shoreline: a grey opening of that profile that removes dips
  // narrower than the widest object (a hull in front of the bank pushes the water top down locally).
  void shoreline() {
    const int rows = work_.rows;
    const int cols = work_.cols;
    top_.assign(static_cast<std::size_t>(cols), rows);
    for (int y = rows - 1; y >= 0; --y) {
      if (!row_has_water_[static_cast<std::size_t>(y)]) break;
      const std::uint8_t* w = water_.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x)
        if (w[x]) top_[static_cast<std::size_t>(x)] = y;
    }
    // Closing first: narrow upward spikes are water leaking into a similar-looking building or gap.
    // Then opening: narrow downward dips are hulls in front of the bank.
    const int close_half = static_cast<int>(0.5 * config_.shore_close_frac * cols);
    const int open_half = std::max(1, static_cast<int>(0.5 * config_.max_width_frac * cols));
    shore_ = top_;
    if (close_half > 0) {
      sliding(shore_, close_half, true);
      sliding(shore_, close_half, false);
    }
    sliding(shore_, open_half, false);
    sliding(shore_, open_half, true);
  }

  // In-place sliding max (`take_max`) or min over +-half columns; plain loops, cols is a few hundred.
  void sliding(std::vector<int>& profile, int half, bool take_max) {
    scratch_.assign(profile.begin(), profile.end());
    const int cols = static_cast<int>(profile.size());
    for (int x = 0; x < cols; ++x) {
      int v = scratch_[static_cast<std::size_t>(x)];
      for (int k = std::max(0, x - half); k <= std::min(cols - 1, x + half); ++k) {
        const int u = scratch_[static_cast<std::size_t>(k)];
        v = take_max ? std::max(v, u) : std::min(v, u);
      }
      profile[static_cast<std::size_t>(x)] = v;
    }
  }

  // Object pixels: not water, below the shoreline, and deviating from the row's water colour.
  void candidates() {
    const int rows = work_.rows;
    const int cols = work_.cols;
    mask_.create(rows, cols, CV_8U);
    deviation_.create(rows, cols, CV_32F);
    const float threshold = static_cast<float>(config_.deviation_threshold);
    for (int y = 0; y < rows; ++y) {
      const std::size_t yi = static_cast<std::size_t>(y);
      const std::uint8_t* p = work_.ptr<std::uint8_t>(y);
      const std::uint8_t* w = water_.ptr<std::uint8_t>(y);
      std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
      float* dev = deviation_.ptr<float>(y);
      for (int x = 0; x < cols; ++x) {
        const float z = z_of(p + 3 * x, row_median_[yi], row_inv_sigma_[yi]);
        dev[x] = z;
        m[x] = (!w[x] && y > shore_[static_cast<std::size_t>(x)] && z > threshold) ? 255 : 0;
      }
    }
    if (config_.despeckle) cv::medianBlur(mask_, mask_, 3);
    // Hulls in front of the bank: where the water top dips below the shoreline by dip_min_px or more, the
    // rows between them are the hull's bottom (kept even when thin, the despeckling would remove them).
    for (int x = 0; x < cols; ++x) {
      const int shore = shore_[static_cast<std::size_t>(x)];
      const int top = std::min(top_[static_cast<std::size_t>(x)], rows);
      if (top - shore < config_.dip_min_px) continue;
      for (int y = shore + 1; y < top; ++y)
        mask_.at<std::uint8_t>(y, x) = 255;
    }
    if (config_.shore_band_px > 0) mark_shore_band();
    if (config_.close_kernel_px > 1) {
      const cv::Mat kernel = cv::getStructuringElement(
          cv::MORPH_RECT, cv::Size(config_.close_kernel_px, config_.close_kernel_px));
      cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, kernel);
    }
  }

  // Objects standing on the shoreline (a hull moored at, or passing close to, the far bank): the rows just
  // above the shoreline are the bank's edge, whose colour changes slowly along the shore; where a band
  // column differs from the along-shore median of the band, something stands in front of the bank.
  void mark_shore_band() {
    const int rows = work_.rows;
    const int cols = work_.cols;
    const int band = config_.shore_band_px;
    band_colour_.assign(static_cast<std::size_t>(cols), Colour{});
    band_valid_.assign(static_cast<std::size_t>(cols), 0);
    for (int x = 0; x < cols; ++x) {
      const int shore = shore_[static_cast<std::size_t>(x)];
      if (shore >= rows || shore - band < 0) continue;
      Colour sum{};
      for (int y = shore - band; y < shore; ++y) {
        const std::uint8_t* px = work_.ptr<std::uint8_t>(y) + 3 * x;
        for (std::size_t c = 0; c < 3; ++c)
          sum[c] += px[c];
      }
      for (auto& s : sum)
        s /= static_cast<float>(band);
      band_colour_[static_cast<std::size_t>(x)] = sum;
      band_valid_[static_cast<std::size_t>(x)] = 1;
    }
    const int half = std::max(2, static_cast<int>(config_.shore_band_window_frac * cols));
    const float contrast = static_cast<float>(config_.shore_band_contrast);
    std::vector<float> window;
    for (int x = 0; x < cols; ++x) {
      if (band_valid_[static_cast<std::size_t>(x)] == 0) continue;
      Colour bank{};
      for (std::size_t c = 0; c < 3; ++c) {
        window.clear();
        for (int nx = std::max(0, x - half); nx <= std::min(cols - 1, x + half); ++nx)
          if (band_valid_[static_cast<std::size_t>(nx)])
            window.push_back(band_colour_[static_cast<std::size_t>(nx)][c]);
        auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
        std::nth_element(window.begin(), mid, window.end());
        bank[c] = *mid;
      }
      if (colour_diff_f(band_colour_[static_cast<std::size_t>(x)], bank) > contrast)
        band_valid_[static_cast<std::size_t>(x)] = 2;
    }
    // Runs narrower than shore_band_min_run_px are snow, rain or glitter on the bank's edge.
    for (int x = 0; x < cols;) {
      if (band_valid_[static_cast<std::size_t>(x)] != 2) {
        ++x;
        continue;
      }
      int end = x;
      while (end < cols && band_valid_[static_cast<std::size_t>(end)] == 2)
        ++end;
      if (end - x >= config_.shore_band_min_run_px) {
        for (int rx = x; rx < end; ++rx) {
          const int shore = shore_[static_cast<std::size_t>(rx)];
          for (int y = shore - band; y <= std::min(rows - 1, shore); ++y)
            mask_.at<std::uint8_t>(y, rx) = 255;
        }
      }
      x = end;
    }
  }

  static float colour_diff_f(const Colour& a, const Colour& b) {
    float d = 0.0F;
    for (std::size_t c = 0; c < 3; ++c)
      d = std::max(d, std::abs(a[c] - b[c]));
    return d;
  }

  // Largest per-channel grey-level difference.
  static float colour_diff(const std::uint8_t* px, const Colour& ref) {
    float d = 0.0F;
    for (std::size_t c = 0; c < 3; ++c)
      d = std::max(d, std::abs(static_cast<float>(px[c]) - ref[c]));
    return d;
  }

  // Rows above a hull at the shoreline that belong to its superstructure: rows where enough of the hull's
  // columns differ from both flanks (the bank or sky at the same row, left and right of the hull).
  int rise_above(int left, int top, int width, int hull_height) const {
    const int cols = work_.cols;
    const int flank = std::max(3, width / 2);
    const int max_height = std::max(hull_height, static_cast<int>(config_.rise_max_ratio * width));
    const int limit = std::max(0, top - (max_height - hull_height));
    const float contrast = static_cast<float>(config_.rise_contrast);
    int new_top = top;
    int misses = 0;
    for (int y = top - 1; y >= limit && misses <= 1; --y) {
      const std::uint8_t* p = work_.ptr<std::uint8_t>(y);
      auto mean_of = [&](int x0, int x1, Colour& out) {
        x0 = std::max(0, x0);
        x1 = std::min(cols, x1);
        if (x1 <= x0) return false;
        Colour sum{};
        for (int x = x0; x < x1; ++x)
          for (std::size_t c = 0; c < 3; ++c)
            sum[c] += p[3 * x + static_cast<int>(c)];
        for (auto& s : sum)
          s /= static_cast<float>(x1 - x0);
        out = sum;
        return true;
      };
      Colour left_ref{}, right_ref{};
      const bool has_left = mean_of(left - flank, left - 1, left_ref);
      const bool has_right = mean_of(left + width + 1, left + width + flank, right_ref);
      if (!has_left && !has_right) break;
      int on = 0;
      for (int x = left; x < left + width; ++x) {
        const std::uint8_t* px = p + 3 * x;
        const float dl = has_left ? colour_diff(px, left_ref) : 1e9F;
        const float dr = has_right ? colour_diff(px, right_ref) : 1e9F;
        if (std::min(dl, dr) > contrast) ++on;
      }
      if (on >= config_.rise_min_fraction * width) {
        new_top = y;
        misses = 0;
      } else {
        ++misses;
      }
    }
    return top - new_top;
  }

  // Share of the blob's columns whose lowest blob pixel has water within two rows below it (or is the last
  // image row): how much of it sits on the water.
  double waterline_contact(int label, int left, int width, int blob_top, int bottom) const {
    const int rows = labels_.rows;
    int on_water = 0;
    int columns = 0;
    for (int x = left; x < left + width; ++x) {
      int lowest = -1;
      for (int y = std::min(bottom, rows - 1); y >= std::max(0, blob_top); --y) {
        if (labels_.at<int>(y, x) == label) {
          lowest = y;
          break;
        }
      }
      if (lowest < 0) continue;
      ++columns;
      if (lowest == rows - 1) {
        ++on_water;
        continue;
      }
      for (int y = lowest + 1; y <= std::min(rows - 1, lowest + kContactRows); ++y) {
        if (water_.at<std::uint8_t>(y, x)) {
          ++on_water;
          break;
        }
      }
    }
    return columns > 0 ? static_cast<double>(on_water) / columns : 0.0;
  }

  std::vector<Detection> blobs(double to_full_x, double to_full_y) {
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
    for (int i = 1; i < n; ++i) {
      const int left = blob_stats_.at<int>(i, cv::CC_STAT_LEFT);
      int top = blob_stats_.at<int>(i, cv::CC_STAT_TOP);
      const int width = blob_stats_.at<int>(i, cv::CC_STAT_WIDTH);
      int height = blob_stats_.at<int>(i, cv::CC_STAT_HEIGHT);
      const int area = blob_stats_.at<int>(i, cv::CC_STAT_AREA);
      const int blob_top = top;
      const int blob_bottom = top + height - 1;
      if (area < config_.min_area_px) continue;
      if (width > width_limit) continue;
      if (left == 0 && left + width >= work_.cols) continue;
      int shore_min = work_.rows;
      for (int x = left; x < left + width; ++x)
        shore_min = std::min(shore_min, shore_[static_cast<std::size_t>(x)]);
      const bool at_shore = top <= shore_min + 2;
      int rise = 0;
      if (at_shore) {
        rise = rise_above(left, top, width, height);
        top -= rise;
        height += rise;
      }
      if (static_cast<double>(width) / height > config_.max_aspect) continue;
      const double evidence = z_sum[static_cast<std::size_t>(i)] / area / config_.deviation_threshold;
      const double size_term =
          std::min(1.0, std::sqrt(static_cast<double>(area) / (4.0 * config_.min_area_px)));
      const double contact = waterline_contact(i, left, width, blob_top, blob_bottom);
      const double contact_term = 1.0 - config_.waterline_weight * (1.0 - contact);
      const double light_term =
          config_.dark_water_level > 0.0 ? std::min(1.0, water_brightness_ / config_.dark_water_level) : 1.0;
      const double aspect_term =
          config_.min_aspect_for_full_score > 0.0
              ? std::min(1.0, static_cast<double>(width) / height / config_.min_aspect_for_full_score)
              : 1.0;
      const double score = 0.1 + 0.9 * (1.0 - std::exp(-(std::max(evidence, 1.0) - 1.0))) * size_term *
                                     contact_term * light_term * aspect_term;
      usvt::log::get().trace(
          "classic: blob x {} y {} w {} h {} area {} rise {} waterline {:.2f} score {:.2f}", left, top, width,
          height, area, rise, contact, score);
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

  // The work image with the water, object pixels, water top, shoreline and final boxes drawn on it. A failed
  // write is logged (the first, then every 100th) and never fails the frame.
  void write_debug_image(const CameraFrame& frame, const std::vector<Detection>& boxes, double to_work_x,
                         double to_work_y) {
    cv::Mat vis = work_.clone();
    for (int y = 0; y < vis.rows; ++y) {
      for (int x = 0; x < vis.cols; ++x) {
        auto& px = vis.at<cv::Vec3b>(y, x);
        const auto xi = static_cast<std::size_t>(x);
        if (water_.at<std::uint8_t>(y, x)) px = cv::Vec3b(px[0] / 2 + 127, px[1] / 2, px[2] / 2);
        if (mask_.at<std::uint8_t>(y, x)) px = cv::Vec3b(0, 255, 255);
        if (xi < top_.size() && y == top_[xi]) px = cv::Vec3b(0, 255, 0);
        if (xi < shore_.size() && y == shore_[xi]) px = cv::Vec3b(0, 0, 255);
      }
    }
    for (const auto& d : boxes) {
      const cv::Rect r(static_cast<int>(std::lround(d.box.left * to_work_x)),
                       static_cast<int>(std::lround(d.box.top * to_work_y)),
                       static_cast<int>(std::lround(d.box.width * to_work_x)),
                       static_cast<int>(std::lround(d.box.height * to_work_y)));
      cv::rectangle(vis, r, cv::Scalar(255, 0, 255), 1);
    }
    std::string name = frame.sequence.empty() ? "frame" : frame.sequence;
    std::replace(name.begin(), name.end(), '/', '_');
    char index[16];
    std::snprintf(index, sizeof(index), "_%06u.png", frame.frame);
    const std::string path = config_.debug_dir + "/" + name + index;
    bool written = false;
    try {
      written = cv::imwrite(path, vis);
    } catch (const cv::Exception& e) {
      usvt::log::get().debug("classic debug image: {}", e.what());
    }
    if (!written && debug_failures_++ % 100 == 0)
      usvt::log::get().warn("classic debug image '{}' not written ({} failures so far)", path,
                            debug_failures_);
  }

  ClassicConfig config_;
  std::uint64_t debug_failures_ = 0;
  cv::Mat work_, water_, deviation_, mask_, labels_, blob_stats_, centroids_;
  std::vector<Colour> row_median_, row_inv_sigma_;
  std::vector<std::uint8_t> row_has_water_;
  std::vector<int> top_, shore_, scratch_;
  std::vector<Colour> band_colour_;
  std::vector<std::uint8_t> band_valid_;
  int water_top_row_ = 0;
  double water_brightness_ = 0.0;  // largest channel median of the bottom rows
};

}  // namespace

Expected<std::unique_ptr<DetectorBackend>> make_classic_backend(const ClassicConfig& config) {
  return std::unique_ptr<DetectorBackend>(std::make_unique<ClassicBackend>(config));
}

}  // namespace usvt::detect
