#pragma once
// Box overlap conventions used by the trackers. Boxes here are corner boxes (x1, y1, x2, y2) [px]; each
// convention is reproduced exactly as its reference tracker computes it, so results agree to the last bit
// where the operation order allows.

#include "usvt/types/geometry.hpp"

namespace usvt::geometry {

// Corner box: left, top, right, bottom [px].
struct BoxTlbr {
  double x1 = 0.0;
  double y1 = 0.0;
  double x2 = 0.0;
  double y2 = 0.0;
};

// tlwh -> tlbr (x2 = left + width, y2 = top + height).
BoxTlbr to_tlbr(const BoxTlwh& box);
// tlbr -> tlwh (width = x2 - x1, height = y2 - y1).
BoxTlwh to_tlwh(const BoxTlbr& box);

// Pixel-inclusive IoU of the Faster R-CNN / cython_bbox convention (ByteTrack, BoT-SORT): sides are
// x2 - x1 + 1, the intersection sides also + 1, and the overlap counts only when both are > 0. 0 otherwise.
double iou_pixel_inclusive(const BoxTlbr& a, const BoxTlbr& b);

// Plain IoU (SORT / OC-SORT): intersection sides clamped at 0, divided by area(a) + area(b) - intersection.
// Degenerate boxes give what the division gives (NaN for 0 / 0), as the reference does; callers decide.
double iou_plain(const BoxTlbr& a, const BoxTlbr& b);

// Height-modulated IoU (Hybrid-SORT): plain IoU times the vertical overlap ratio
// (min(y2) - max(y1)) / (max(y2) - min(y1)).
double iou_height_modulated(const BoxTlbr& a, const BoxTlbr& b);

}  // namespace usvt::geometry
