// NanoDet decoding on plain buffers: distribution expectation, cell centres, class table, centre warp and
// the output-shape check. No model needed.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "usvt/detect/nanodet_decode.hpp"

namespace {

using usvt::detect::NanodetLevel;
using usvt::detect::NanodetParams;

constexpr int kBins = 11;        // reg_max 10
constexpr float kSharp = 40.0F;  // a logit this far above the others makes a one-hot softmax

// One stride-8 level over a 32x32 input (4x4 cells), 3 classes, all scores 0 and distances flat.
struct Level {
  std::vector<float> scores = std::vector<float>(16 * 3, 0.0F);
  std::vector<float> distances = std::vector<float>(16 * 4 * kBins, 0.0F);

  // Cell `cell`'s side s (left, top, right, bottom) peaks at bin k.
  void peak(int cell, int side, int k) {
    distances[static_cast<std::size_t>((cell * 4 + side) * kBins + k)] = kSharp;
  }
  [[nodiscard]] NanodetLevel view() const { return NanodetLevel{8, 4, 4, scores.data(), distances.data()}; }
};

NanodetParams params() {
  NanodetParams p;
  p.num_classes = 3;
  p.reg_max = kBins - 1;
  p.input_width = 32;
  p.input_height = 32;
  p.score_threshold = 0.3;
  p.class_map = {-1, 1, 0};  // model class 0 dropped, 1 -> boat, 2 -> ship
  return p;
}

}  // namespace

TEST_CASE("distribution expectation is the softmax-weighted bin index", "[detect][nanodet]") {
  std::vector<float> logits(kBins, 0.0F);
  CHECK(usvt::detect::distribution_expectation(logits.data(), kBins) == Approx(5.0));  // uniform: the middle
  logits[3] = kSharp;
  CHECK(usvt::detect::distribution_expectation(logits.data(), kBins) == Approx(3.0).margin(1e-9));
  std::vector<float> two(kBins, -1e30F);
  two[2] = 1000.0F;  // huge logits: no overflow, two equal peaks average
  two[4] = 1000.0F;
  CHECK(usvt::detect::distribution_expectation(two.data(), kBins) == Approx(3.0));
}

TEST_CASE("nanodet box is the expectations times the stride from the cell centre", "[detect][nanodet]") {
  Level level;
  const int cell = 5;  // column 1, row 1: centre (12, 12)
  level.scores[cell * 3 + 1] = 0.8F;
  level.peak(cell, 0, 1);  // left 8
  level.peak(cell, 1, 0);  // top 0
  level.peak(cell, 2, 2);  // right 16
  level.peak(cell, 3, 1);  // bottom 8
  const auto dets = usvt::detect::decode_nanodet({level.view()}, params());
  REQUIRE(dets.size() == 1);
  CHECK(dets[0].box.left == Approx(4.0).margin(1e-6));
  CHECK(dets[0].box.top == Approx(12.0).margin(1e-6));
  CHECK(dets[0].box.width == Approx(24.0).margin(1e-6));
  CHECK(dets[0].box.height == Approx(8.0).margin(1e-6));
  CHECK(dets[0].class_id == 1);
  CHECK(dets[0].score == Approx(0.8));
}

TEST_CASE("nanodet boxes are clipped to the network input", "[detect][nanodet]") {
  Level level;
  level.scores[0 * 3 + 2] = 0.9F;  // cell 0, centre (4, 4), class 2 -> ship
  for (int side = 0; side < 4; ++side)
    level.peak(0, side, 10);  // 80 px each way
  const auto dets = usvt::detect::decode_nanodet({level.view()}, params());
  REQUIRE(dets.size() == 1);
  CHECK(dets[0].box.left == 0.0);
  CHECK(dets[0].box.top == 0.0);
  CHECK(dets[0].box.width == Approx(32.0));
  CHECK(dets[0].box.height == Approx(32.0));
  CHECK(dets[0].class_id == 0);
}

TEST_CASE("nanodet keeps mapped classes at or above the threshold, and the model's own with raw classes",
          "[detect][nanodet]") {
  Level level;
  level.scores[2 * 3 + 0] = 0.95F;  // model class 0: dropped by the table
  level.scores[2 * 3 + 1] = 0.31F;  // boat, just above 0.3
  level.scores[7 * 3 + 2] = 0.29F;  // below the threshold
  level.scores[9 * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  auto dets = usvt::detect::decode_nanodet({level.view()}, params());
  REQUIRE(dets.size() == 1);
  CHECK(dets[0].class_id == 1);
  CHECK(dets[0].score == Approx(0.31));

  NanodetParams raw = params();
  raw.raw_classes = true;
  dets = usvt::detect::decode_nanodet({level.view()}, raw);
  REQUIRE(dets.size() == 2);  // one cell, two classes: the same box twice
  CHECK(dets[0].class_id == 0);
  CHECK(dets[1].class_id == 1);
  CHECK(dets[0].box.left == dets[1].box.left);
}

TEST_CASE("nanodet decode of empty or degenerate levels yields nothing", "[detect][nanodet]") {
  CHECK(usvt::detect::decode_nanodet({}, params()).empty());
  Level level;
  level.scores[0] = 1.0F;
  NanodetLevel bad = level.view();
  bad.scores = nullptr;
  CHECK(usvt::detect::decode_nanodet({bad}, params()).empty());
  bad = level.view();
  bad.grid_width = 0;
  CHECK(usvt::detect::decode_nanodet({bad}, params()).empty());
}

TEST_CASE("centre warp splits the border evenly and unwarp inverts it", "[detect][nanodet]") {
  // dog.jpg's size into 416x416: scale 416/768, the photo 312 px high, 52 px of border above and below.
  const auto w = usvt::detect::make_center_warp(768, 576, 416, 416);
  CHECK(w.scale == Approx(416.0 / 768.0));
  CHECK(w.offset_x == Approx(0.0).margin(1e-9));
  CHECK(w.offset_y == Approx(52.0));
  // An odd border stays fractional (NanoDet's warp), unlike the padded letterbox's whole pixels.
  const auto odd = usvt::detect::make_center_warp(100, 99, 100, 100);
  CHECK(odd.offset_y == Approx(0.5));
  const usvt::BoxTlwh in{100.0, 60.0, 50.0, 40.0};
  const auto back = usvt::detect::unwarp(in, w, 768, 576);
  CHECK(back.left == Approx(100.0 * 768.0 / 416.0));
  CHECK(back.top == Approx((60.0 - 52.0) * 768.0 / 416.0));
  CHECK(back.width == Approx(50.0 * 768.0 / 416.0));
  const auto clipped = usvt::detect::unwarp(usvt::BoxTlwh{0.0, 0.0, 416.0, 40.0}, w, 768, 576);
  CHECK(clipped.top == 0.0);  // the border above the photo maps outside it: clipped
}

TEST_CASE("nanodet output shapes are checked per stride with the tensor named", "[detect][nanodet]") {
  const std::vector<std::string> names{"cls_8", "dis_8", "cls_16", "dis_16", "cls_32", "dis_32"};
  const std::vector<int> strides{8, 16, 32};
  std::vector<std::vector<int>> shapes{{1, 2704, 80}, {1, 2704, 44}, {1, 676, 80},
                                       {1, 676, 44},  {1, 169, 80},  {1, 169, 44}};
  auto ok = usvt::detect::check_nanodet_shapes(shapes, names, strides, 10, 416, 416);
  REQUIRE(ok.has_value());
  CHECK(ok->num_classes == 80);
  CHECK(ok->grid_width == std::vector<int>{52, 26, 13});

  SECTION("a distribution tensor of the wrong width names itself") {
    shapes[3] = {1, 676, 32};
    auto bad = usvt::detect::check_nanodet_shapes(shapes, names, strides, 10, 416, 416);
    REQUIRE_FALSE(bad.has_value());
    CHECK_THAT(bad.status().message(), Catch::Contains("dis_16") && Catch::Contains("[1, 676, 44]"));
  }
  SECTION("a score tensor for another input size names itself") {
    auto bad = usvt::detect::check_nanodet_shapes(shapes, names, strides, 10, 320, 320);
    REQUIRE_FALSE(bad.has_value());
    CHECK_THAT(bad.status().message(), Catch::Contains("cls_8"));
  }
  SECTION("a missing output is an error") {
    shapes.pop_back();
    CHECK_FALSE(usvt::detect::check_nanodet_shapes(shapes, names, strides, 10, 416, 416).has_value());
  }
}

TEST_CASE("the COCO table has 80 names with boat at index 8", "[detect][nanodet]") {
  const auto& names = usvt::detect::coco_class_names();
  REQUIRE(names.size() == 80);
  CHECK(names[0] == "person");
  CHECK(names[8] == "boat");
  CHECK(names[16] == "dog");
  CHECK(names[79] == "toothbrush");
}
