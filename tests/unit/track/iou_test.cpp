// Box overlap conventions of the reference trackers.
#include <catch2/catch.hpp>

#include "usvt/geometry/iou.hpp"

using usvt::geometry::BoxTlbr;

TEST_CASE("Pixel-inclusive IoU counts both end pixels (cython_bbox)", "[track][iou]") {
  const BoxTlbr a{0, 0, 9, 9};   // 10 x 10 pixels
  const BoxTlbr b{5, 0, 14, 9};  // overlap 5 x 10
  CHECK(usvt::geometry::iou_pixel_inclusive(a, b) == Approx(50.0 / 150.0));
  SECTION("boxes touching at one pixel column overlap, one pixel apart do not") {
    CHECK(usvt::geometry::iou_pixel_inclusive(a, BoxTlbr{9, 0, 18, 9}) > 0.0);
    CHECK(usvt::geometry::iou_pixel_inclusive(a, BoxTlbr{10, 0, 19, 9}) == 0.0);
  }
}

TEST_CASE("Plain IoU and height-modulated IoU", "[track][iou]") {
  const BoxTlbr a{0, 0, 10, 10};
  const BoxTlbr b{5, 0, 15, 10};
  CHECK(usvt::geometry::iou_plain(a, b) == Approx(50.0 / 150.0));
  CHECK(usvt::geometry::iou_plain(a, BoxTlbr{10, 0, 20, 10}) == 0.0);
  SECTION("equal heights leave the IoU unchanged, a vertical offset scales it by the height overlap") {
    CHECK(usvt::geometry::iou_height_modulated(a, b) == Approx(50.0 / 150.0));
    const BoxTlbr c{0, 5, 10, 15};
    CHECK(usvt::geometry::iou_height_modulated(a, c) == Approx((50.0 / 150.0) * (5.0 / 15.0)));
  }
}
