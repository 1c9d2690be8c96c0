// libFuzzer target: YOLO output decoding on arbitrary tensors (`decide_layout`, `decode_yolo`,
// `nms_class_aware`, `unletterbox`), as the onnx backend runs them on whatever a model outputs. Every box
// that comes out is finite, of positive size, at or above the threshold, of a mapped class; NMS keeps at
// most its cap, sorted, with no two boxes of one class overlapping more than its IoU; un-letterboxed boxes
// lie in the image.
//
// Input: bytes 0-1 the output shape [1, A, B] (A = 1 + byte 0 % 96, B = 1 + byte 1 % 128), byte 2 the
// requested layout (auto / v5 / v8) and the class-map length (1-4), bytes 3-6 image and input sizes, byte 7
// the NMS IoU, bytes 8-9 the NMS and candidate caps; the rest are the tensor's floats (missing ones are 0).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_common.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace {

bool finite_box(const usvt::BoxTlwh& b) {
  return std::isfinite(b.left) && std::isfinite(b.top) && std::isfinite(b.width) && std::isfinite(b.height);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using usvt::detect::YoloLayout;
  constexpr std::size_t kHeader = 10;
  if (size < kHeader) return 0;
  const int a = 1 + data[0] % 96;
  const int b = 1 + data[1] % 128;
  const YoloLayout requested = data[2] % 3 == 0   ? YoloLayout::kAuto
                               : data[2] % 3 == 1 ? YoloLayout::kV5
                                                  : YoloLayout::kV8;
  const int classes = 1 + (data[2] / 3) % 4;
  const int image_width = 1 + data[3] * 8, image_height = 1 + data[4] * 8;
  const int input_width = 32 * (1 + data[5] % 20), input_height = 32 * (1 + data[6] % 20);
  const double iou = 0.05 + 0.9 * (data[7] / 255.0);

  const std::vector<int> shape = {1, a, b};
  auto layout = usvt::detect::decide_layout(shape, requested, classes);
  if (!layout) {
    USVT_FUZZ_CHECK(!layout.status().message().empty());
    return 0;
  }
  USVT_FUZZ_CHECK(layout->num_boxes > 0 && layout->num_classes > 0);
  USVT_FUZZ_CHECK(static_cast<std::int64_t>(layout->num_boxes) *
                      (layout->num_classes + 4 + (layout->layout == YoloLayout::kV5)) ==
                  static_cast<std::int64_t>(a) * b);
  std::vector<float> tensor(static_cast<std::size_t>(a) * static_cast<std::size_t>(b), 0.0F);
  std::memcpy(tensor.data(), data + kHeader,
              std::min((size - kHeader) / sizeof(float), tensor.size()) * sizeof(float));

  usvt::detect::DecodeParams params;
  params.score_threshold = 0.1;
  for (int c = 0; c < classes; ++c)
    params.class_map.push_back(c == 3 ? -1 : c);  // the last of four classes is ignored
  params.max_candidates = 1 + data[9] % 200;
  const auto candidates = usvt::detect::decode_yolo(tensor.data(), *layout, params);
  USVT_FUZZ_CHECK(static_cast<int>(candidates.size()) <= params.max_candidates);
  for (const auto& d : candidates) {
    USVT_FUZZ_CHECK(finite_box(d.box) && d.box.width > 0.0 && d.box.height > 0.0);
    USVT_FUZZ_CHECK(std::isfinite(d.score) && d.score >= params.score_threshold);
    USVT_FUZZ_CHECK(d.class_id >= 0 && d.class_id <= 2);
  }

  const int max_out = 1 + data[8] % 50;
  const auto kept = usvt::detect::nms_class_aware(candidates, iou, max_out);
  USVT_FUZZ_CHECK(static_cast<int>(kept.size()) <= max_out && kept.size() <= candidates.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (i > 0) USVT_FUZZ_CHECK(kept[i - 1].score >= kept[i].score);
    for (std::size_t j = 0; j < i; ++j) {
      if (kept[i].class_id == kept[j].class_id)
        USVT_FUZZ_CHECK(usvt::detect::box_iou(kept[i].box, kept[j].box) <= iou);
    }
  }

  const auto letterbox = usvt::detect::make_letterbox(image_width, image_height, input_width, input_height);
  USVT_FUZZ_CHECK(letterbox.scale > 0.0 && letterbox.resized_width <= input_width &&
                  letterbox.resized_height <= input_height);
  for (const auto& d : kept) {
    const auto box = usvt::detect::unletterbox(d.box, letterbox, image_width, image_height);
    USVT_FUZZ_CHECK(finite_box(box) && box.width >= 0.0 && box.height >= 0.0);
    USVT_FUZZ_CHECK(box.left >= 0.0 && box.top >= 0.0);
    USVT_FUZZ_CHECK(box.left + box.width <= image_width + 1e-6 &&
                    box.top + box.height <= image_height + 1e-6);
  }
  return 0;
}
