#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "backend.hpp"
#include "usvt/common/jpeg_header.hpp"

namespace usvt::detect {

namespace {

int reduced_flag(int reduction) {
  switch (reduction) {
    case 2:
      return cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return cv::IMREAD_REDUCED_COLOR_8;
    default:
      return cv::IMREAD_COLOR;
  }
}

std::string where(const CameraFrame& frame) {
  return frame.sequence + ":" + std::to_string(frame.frame);
}

std::string size_text(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

Expected<DecodedImage> decode_frame(const CameraFrame& frame, int reduction, bool& decode_failure) {
  decode_failure = false;
  DecodedImage out;
  reduction = std::max(reduction, 1);
  if (frame.width_px > kMaxImageSidePx || frame.height_px > kMaxImageSidePx) {
    return Status(StatusCode::kInvalidArgument, where(frame) + ": frame size " +
                                                    size_text(frame.width_px, frame.height_px) + " exceeds " +
                                                    std::to_string(kMaxImageSidePx) + " px a side");
  }
  if (frame.encoding == ImageEncoding::kBgr8) {
    const std::size_t expected = static_cast<std::size_t>(frame.width_px) * frame.height_px * 3U;
    if (frame.width_px == 0 || frame.height_px == 0 || frame.data.size() != expected) {
      return Status(StatusCode::kInvalidArgument,
                    where(frame) + ": BGR8 frame " + std::to_string(frame.width_px) + "x" +
                        std::to_string(frame.height_px) + " needs " + std::to_string(expected) +
                        " bytes, has " + std::to_string(frame.data.size()));
    }
    // The frame's bytes are not modified: the header only wraps them for reading.
    const cv::Mat full(static_cast<int>(frame.height_px), static_cast<int>(frame.width_px), CV_8UC3,
                       const_cast<std::uint8_t*>(frame.data.data()));
    if (reduction == 1) {
      out.bgr = full;
    } else {
      cv::resize(full, out.bgr,
                 cv::Size((full.cols + reduction - 1) / reduction, (full.rows + reduction - 1) / reduction),
                 0, 0, cv::INTER_AREA);
    }
  } else {
    if (frame.data.empty()) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": JPEG decode failed (0 bytes)");
    }
    // The header first: truncated or foreign bytes, and sizes that disagree with the frame's metadata, are
    // refused before the decoder allocates anything.
    auto header = check_jpeg(frame.data.data(), frame.data.size());
    if (!header) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": not a complete JPEG (" +
                                                 std::to_string(frame.data.size()) +
                                                 " bytes): " + header.status().message());
    }
    if (header->height_px == 0 || header->width_px > kMaxImageSidePx || header->height_px > kMaxImageSidePx) {
      decode_failure = true;
      return Status(StatusCode::kParseError,
                    where(frame) + ": JPEG header size " + size_text(header->width_px, header->height_px) +
                        " is not decodable (1 to " + std::to_string(kMaxImageSidePx) + " px a side)");
    }
    if ((frame.width_px > 0 && frame.width_px != header->width_px) ||
        (frame.height_px > 0 && frame.height_px != header->height_px)) {
      return Status(StatusCode::kInvalidArgument,
                    where(frame) + ": JPEG is " + size_text(header->width_px, header->height_px) +
                        " but the frame says " + size_text(frame.width_px, frame.height_px));
    }
    const cv::Mat buffer(1, static_cast<int>(frame.data.size()), CV_8UC1,
                         const_cast<std::uint8_t*>(frame.data.data()));
    try {
      out.bgr = cv::imdecode(buffer, reduced_flag(reduction));
    } catch (const cv::Exception& e) {
      out.bgr.release();
    }
    if (out.bgr.empty()) {
      decode_failure = true;
      return Status(StatusCode::kParseError,
                    where(frame) + ": JPEG decode failed (" + std::to_string(frame.data.size()) + " bytes)");
    }
  }
  // Full size from the frame metadata when given (JPEG reduced sizes round up), else from the reduction.
  out.full_width = frame.width_px > 0 ? static_cast<int>(frame.width_px) : out.bgr.cols * reduction;
  out.full_height = frame.height_px > 0 ? static_cast<int>(frame.height_px) : out.bgr.rows * reduction;
  out.to_full_x = static_cast<double>(out.full_width) / out.bgr.cols;
  out.to_full_y = static_cast<double>(out.full_height) / out.bgr.rows;
  return out;
}

}  // namespace usvt::detect
