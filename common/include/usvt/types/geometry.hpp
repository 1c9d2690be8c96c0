#pragma once
// Plain geometry value types shared by every stage library.

namespace usvt {

// Image box: left/top corner and size [px], as in MOT rows.
struct BoxTlwh {
  double left = 0.0;
  double top = 0.0;
  double width = 0.0;
  double height = 0.0;

  [[nodiscard]] double right() const { return left + width; }
  [[nodiscard]] double bottom() const { return top + height; }
  [[nodiscard]] double center_x() const { return left + 0.5 * width; }
  [[nodiscard]] double center_y() const { return top + 0.5 * height; }
  [[nodiscard]] double area() const { return width * height; }
};

// Object classes, 0-based as in the dataset authors' evaluation code. The dataset README numbers them 1/2/3.
enum class ObjectClass : int { kNone = -1, kShip = 0, kBoat = 1, kVessel = 2 };
inline constexpr int kNumObjectClasses = 3;

const char* to_string(ObjectClass c);

}  // namespace usvt
