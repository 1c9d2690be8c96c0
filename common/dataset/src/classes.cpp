#include "usvt/dataset/classes.hpp"

#include <algorithm>
#include <cctype>

namespace usvt::dataset {

const char* to_string(ClassNumbering numbering) {
  switch (numbering) {
    case ClassNumbering::kAuto:
      return "auto";
    case ClassNumbering::kZeroBased:
      return "zero_based";
    case ClassNumbering::kOneBased:
      return "one_based";
  }
  return "unknown";
}

std::optional<ClassNumbering> class_numbering_from_string(const std::string& text) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "auto") return ClassNumbering::kAuto;
  if (lower == "zero_based" || lower == "0") return ClassNumbering::kZeroBased;
  if (lower == "one_based" || lower == "1") return ClassNumbering::kOneBased;
  return std::nullopt;
}

NumberingDecision detect_class_numbering(const std::vector<int>& file_ids) {
  const bool has_zero = std::find(file_ids.begin(), file_ids.end(), 0) != file_ids.end();
  const bool has_three = std::find(file_ids.begin(), file_ids.end(), kNumObjectClasses) != file_ids.end();
  if (has_zero) return {ClassNumbering::kZeroBased, false};
  if (has_three) return {ClassNumbering::kOneBased, false};
  return {ClassNumbering::kOneBased, true};
}

std::optional<int> class_from_file(int file_id, ClassNumbering numbering) {
  if (file_id == -1) return -1;
  const int internal = numbering == ClassNumbering::kZeroBased ? file_id : file_id - 1;
  if (internal < 0 || internal >= kNumObjectClasses) return std::nullopt;
  return internal;
}

int class_to_file(int internal_id, ClassNumbering numbering) {
  if (internal_id < 0 || internal_id >= kNumObjectClasses) return internal_id;
  return numbering == ClassNumbering::kZeroBased ? internal_id : internal_id + 1;
}

}  // namespace usvt::dataset
