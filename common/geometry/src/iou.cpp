#include "usvt/geometry/iou.hpp"

#include <algorithm>

namespace usvt::geometry {

BoxTlbr to_tlbr(const BoxTlwh& box) {
  return {box.left, box.top, box.left + box.width, box.top + box.height};
}

BoxTlwh to_tlwh(const BoxTlbr& box) {
  return {box.x1, box.y1, box.x2 - box.x1, box.y2 - box.y1};
}

double iou_pixel_inclusive(const BoxTlbr& a, const BoxTlbr& b) {
  const double inter_w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1) + 1.0;
  if (!(inter_w > 0.0)) return 0.0;
  const double inter_h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1) + 1.0;
  if (!(inter_h > 0.0)) return 0.0;
  const double area_b = (b.x2 - b.x1 + 1.0) * (b.y2 - b.y1 + 1.0);
  const double union_area = (a.x2 - a.x1 + 1.0) * (a.y2 - a.y1 + 1.0) + area_b - inter_w * inter_h;
  return inter_w * inter_h / union_area;
}

double iou_plain(const BoxTlbr& a, const BoxTlbr& b) {
  const double w = std::max(0.0, std::min(a.x2, b.x2) - std::max(a.x1, b.x1));
  const double h = std::max(0.0, std::min(a.y2, b.y2) - std::max(a.y1, b.y1));
  const double inter = w * h;
  return inter / ((a.x2 - a.x1) * (a.y2 - a.y1) + (b.x2 - b.x1) * (b.y2 - b.y1) - inter);
}

double iou_height_modulated(const BoxTlbr& a, const BoxTlbr& b) {
  const double overlap = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  const double extent = std::max(a.y2, b.y2) - std::min(a.y1, b.y1);
  return iou_plain(a, b) * (overlap / extent);
}

}  // namespace usvt::geometry
