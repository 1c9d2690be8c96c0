// YOLO layout decisions, decoding, letterbox geometry and NMS on plain buffers.
#include <catch2/catch.hpp>

#include <vector>

#include "usvt/detect/yolo_decode.hpp"

using usvt::BoxTlwh;
using usvt::Detection;
using usvt::detect::YoloLayout;

TEST_CASE("layout is decided from the output shape", "[detect][decode]") {
  using usvt::detect::decide_layout;
  SECTION("YOLOv8 COCO export [1, 84, 8400]") {
    auto d = decide_layout({1, 84, 8400}, YoloLayout::kAuto, 3);
    REQUIRE(d.has_value());
    CHECK(d->layout == YoloLayout::kV8);
    CHECK(d->num_boxes == 8400);
    CHECK(d->num_classes == 80);
  }
  SECTION("YOLOv5 COCO export [1, 25200, 85]") {
    auto d = decide_layout({1, 25200, 85}, YoloLayout::kAuto, 3);
    REQUIRE(d.has_value());
    CHECK(d->layout == YoloLayout::kV5);
    CHECK(d->num_boxes == 25200);
    CHECK(d->num_classes == 80);
  }
  SECTION("short axes: the class count of the class map decides") {
    auto v8 = decide_layout({1, 8, 7}, YoloLayout::kAuto, 4);
    REQUIRE(v8.has_value());
    CHECK(v8->layout == YoloLayout::kV8);
    auto v5 = decide_layout({1, 7, 9}, YoloLayout::kAuto, 4);
    REQUIRE(v5.has_value());
    CHECK(v5->layout == YoloLayout::kV5);
  }
  SECTION("forced layout wins, or is refused when it cannot fit") {
    auto forced = decide_layout({1, 84, 8400}, YoloLayout::kV5, 3);
    REQUIRE(forced.has_value());
    CHECK(forced->layout == YoloLayout::kV5);
    CHECK(forced->num_boxes == 84);
    auto refused = decide_layout({1, 4, 8400}, YoloLayout::kV8, 3);
    CHECK_FALSE(refused.has_value());
  }
  SECTION("shapes with no YOLO reading are errors naming the shape") {
    for (const std::vector<int>& shape :
         {std::vector<int>{1, 2, 3}, std::vector<int>{1, 3, 4, 5}, std::vector<int>{6}}) {
      auto d = decide_layout(shape, YoloLayout::kAuto, 3);
      REQUIRE_FALSE(d.has_value());
      CHECK_THAT(d.status().message(), Catch::Contains(usvt::detect::shape_to_string(shape)));
    }
  }
}

TEST_CASE("letterbox centres the image and un-mapping inverts it", "[detect][decode]") {
  const auto lb = usvt::detect::make_letterbox(1920, 1080, 640, 640);
  CHECK(lb.resized_width == 640);
  CHECK(lb.resized_height == 360);
  CHECK(lb.pad_x == 0.0);
  CHECK(lb.pad_y == 140.0);
  const BoxTlwh in{100, 200, 64, 32};
  const BoxTlwh out = usvt::detect::unletterbox(in, lb, 1920, 1080);
  CHECK(out.left == Approx(300));
  CHECK(out.top == Approx(180));
  CHECK(out.width == Approx(192));
  CHECK(out.height == Approx(96));
  SECTION("boxes in the padding are clipped to the image") {
    const BoxTlwh clipped = usvt::detect::unletterbox(BoxTlwh{-10, 100, 50, 60}, lb, 1920, 1080);
    CHECK(clipped.left == 0.0);
    CHECK(clipped.top == 0.0);
    CHECK(clipped.width == Approx(120));
    CHECK(clipped.height == Approx(60));
  }
}

TEST_CASE("decoding takes the best class, multiplies objectness and skips bad boxes", "[detect][decode]") {
  // v5 rows: cx, cy, w, h, obj, c0, c1.
  const std::vector<float> v5{
      10, 10, 4,  4, 0.5F, 0.2F, 0.9F,   // boat 0.45
      20, 20, 4,  4, 0.9F, 0.1F, 0.05F,  // ship 0.09 < 0.1
      30, 30, -1, 4, 1.0F, 1.0F, 0.0F,   // negative width: skipped
      40, 40, 2,  2, 1.0F, 0.6F, 0.0F,   // ship 0.6
  };
  usvt::detect::LayoutDecision layout{YoloLayout::kV5, 4, 2};
  usvt::detect::DecodeParams params;
  params.class_map = {0, 1};
  const auto dets = usvt::detect::decode_yolo(v5.data(), layout, params);
  REQUIRE(dets.size() == 2);
  CHECK(dets[0].class_id == 1);
  CHECK(dets[0].score == Approx(0.45));
  CHECK(dets[0].box.left == Approx(8));
  CHECK(dets[1].class_id == 0);
  CHECK(dets[1].score == Approx(0.6));
}

TEST_CASE("NMS suppresses only overlapping boxes of the same class", "[detect][decode]") {
  std::vector<Detection> boxes{
      {BoxTlwh{0, 0, 10, 10}, 0, 0.9}, {BoxTlwh{1, 0, 10, 10}, 0, 0.8},   // IoU 0.82 -> second dropped
      {BoxTlwh{1, 0, 10, 10}, 1, 0.7}, {BoxTlwh{20, 0, 10, 10}, 0, 0.6},  // other class / no overlap: kept
      {BoxTlwh{5, 0, 10, 10}, 0, 0.5},                                    // IoU 0.33 with first: kept
  };
  const auto kept = usvt::detect::nms_class_aware(boxes, 0.45, 100);
  REQUIRE(kept.size() == 4);
  CHECK(kept[0].score == 0.9);
  CHECK(kept[1].score == 0.7);
  CHECK(kept[2].score == 0.6);
  CHECK(kept[3].score == 0.5);
  CHECK(usvt::detect::nms_class_aware(boxes, 0.45, 2).size() == 2);
}
