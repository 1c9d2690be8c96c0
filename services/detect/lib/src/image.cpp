#include <algorithm>
#include <cstring>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "backend.hpp"
#include "usvt/common/jpeg_header.hpp"

namespace usvt::detect {

namespace {

int reduced_flag(int reduction, DecodeColour colour) {
  const bool grey = colour == DecodeColour::kGrey;
  switch (reduction) {
    case 2:
      return grey ? cv::IMREAD_REDUCED_GRAYSCALE_2 : cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return grey ? cv::IMREAD_REDUCED_GRAYSCALE_4 : cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return grey ? cv::IMREAD_REDUCED_GRAYSCALE_8 : cv::IMREAD_REDUCED_COLOR_8;
    default:
      return grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  }
}

std::string where(const CameraFrame& frame) {
  return frame.sequence + ":" + std::to_string(frame.frame);
}

std::string size_text(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool size_allowed(std::uint32_t width, std::uint32_t height) {
  return width <= kMaxImageSidePx && height <= kMaxImageSidePx &&
         static_cast<std::uint64_t>(width) * height <= kMaxImagePixels;
}

std::string size_limits() {
  return "at most " + std::to_string(kMaxImageSidePx) + " px a side and " + std::to_string(kMaxImagePixels) +
         " px";
}

struct EncodedSize {
  const char* format = "JPEG";
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
};

std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24U) | (static_cast<std::uint32_t>(p[1]) << 16U) |
         (static_cast<std::uint32_t>(p[2]) << 8U) | p[3];
}

// The coded size of a JPEG (its markers checked as ingest does) or a PNG (the IHDR chunk that must follow the
// signature), without decoding; anything else is refused.
Expected<EncodedSize> encoded_size(const std::vector<std::uint8_t>& data) {
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (data.size() >= 2 && data[0] == 0xFF && data[1] == 0xD8) {
    auto jpeg = check_jpeg(data.data(), data.size());
    if (!jpeg) return Status(StatusCode::kParseError, "not a complete JPEG: " + jpeg.status().message());
    return EncodedSize{"JPEG", jpeg->width_px, jpeg->height_px};
  }
  if (data.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, data.begin())) {
    if (data.size() < 24 || std::memcmp(data.data() + 12, "IHDR", 4) != 0)
      return Status(StatusCode::kParseError, "not a complete PNG: no IHDR chunk after the signature");
    return EncodedSize{"PNG", be32(data.data() + 16), be32(data.data() + 20)};
  }
  return Status(StatusCode::kParseError, "neither a JPEG (FF D8) nor a PNG signature at the start");
}

}  // namespace

Expected<DecodedImage> decode_frame(const CameraFrame& frame, int reduction, DecodeColour colour,
                                    bool& decode_failure) {
  decode_failure = false;
  DecodedImage out;
  reduction = std::max(reduction, 1);
  if (!size_allowed(frame.width_px, frame.height_px)) {
    return Status(StatusCode::kInvalidArgument, where(frame) + ": frame size " +
                                                    size_text(frame.width_px, frame.height_px) +
                                                    " is over the limit (" + size_limits() + ")");
  }
  std::uint32_t coded_width = frame.width_px;
  std::uint32_t coded_height = frame.height_px;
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
    if (colour == DecodeColour::kGrey) {
      cv::cvtColor(out.bgr, out.grey, cv::COLOR_BGR2GRAY);
      out.bgr.release();
    }
  } else {
    if (frame.data.empty()) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": JPEG decode failed (0 bytes)");
    }
    // The header first: truncated or foreign bytes, and sizes that disagree with the frame's metadata, are
    // refused before the decoder allocates anything.
    auto header = encoded_size(frame.data);
    if (!header) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": " + header.status().message() + " (" +
                                                 std::to_string(frame.data.size()) + " bytes)");
    }
    if (!size_allowed(header->width_px, header->height_px) || header->height_px == 0) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": " + header->format + " header size " +
                                                 size_text(header->width_px, header->height_px) +
                                                 " is not decodable (" + size_limits() + ")");
    }
    if ((frame.width_px > 0 && frame.width_px != header->width_px) ||
        (frame.height_px > 0 && frame.height_px != header->height_px)) {
      return Status(StatusCode::kInvalidArgument, where(frame) + ": " + header->format + " is " +
                                                      size_text(header->width_px, header->height_px) +
                                                      " but the frame says " +
                                                      size_text(frame.width_px, frame.height_px));
    }
    coded_width = header->width_px;
    coded_height = header->height_px;
    const cv::Mat buffer(1, static_cast<int>(frame.data.size()), CV_8UC1,
                         const_cast<std::uint8_t*>(frame.data.data()));
    cv::Mat& pixels = colour == DecodeColour::kGrey ? out.grey : out.bgr;
    try {
      // The sensor's pixel grid, as the header gives it: an EXIF orientation tag must not turn the image.
      pixels = cv::imdecode(buffer, reduced_flag(reduction, colour) | cv::IMREAD_IGNORE_ORIENTATION);
    } catch (const cv::Exception& e) {
      pixels.release();
    }
    if (pixels.empty()) {
      decode_failure = true;
      return Status(StatusCode::kParseError, where(frame) + ": " + header->format + " decode failed (" +
                                                 std::to_string(frame.data.size()) + " bytes)");
    }
  }
  out.full_width = static_cast<int>(coded_width);
  out.full_height = static_cast<int>(coded_height);
  const cv::Mat& pixels = out.bgr.empty() ? out.grey : out.bgr;
  out.to_full_x = static_cast<double>(out.full_width) / pixels.cols;
  out.to_full_y = static_cast<double>(out.full_height) / pixels.rows;
  return out;
}

}  // namespace usvt::detect
