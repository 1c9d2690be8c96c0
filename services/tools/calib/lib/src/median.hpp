#pragma once
// The upper median (the element at index size / 2 once sorted) of a non-empty sample, taken by value.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace usvt::calib {

inline double upper_median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace usvt::calib
