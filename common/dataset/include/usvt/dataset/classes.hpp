#pragma once
// Class ids in files. Inside usvt classes are 0-based (ObjectClass: ship 0, boat 1, vessel 2) and -1 is
// "none". The dataset README numbers them 1/2/3; the authors' evaluation code uses 0/1/2. Readers take a
// ClassNumbering; kAuto decides from the ids seen in the file (rule in detect_class_numbering) and logs the
// decision.

#include <optional>
#include <string>
#include <vector>

#include "usvt/types/geometry.hpp"

namespace usvt::dataset {

enum class ClassNumbering { kAuto, kZeroBased, kOneBased };

const char* to_string(ClassNumbering numbering);
// "auto", "zero_based"/"0", "one_based"/"1"; nullopt for anything else.
std::optional<ClassNumbering> class_numbering_from_string(const std::string& text);

// The decision of kAuto. Ids of -1 are ignored. A 0 means zero-based; otherwise a 3 means one-based; only 1s
// and 2s (or no ids at all) are ambiguous and resolve to one-based, the README's numbering (ambiguous =
// true).
struct NumberingDecision {
  ClassNumbering numbering = ClassNumbering::kOneBased;
  bool ambiguous = true;
};
NumberingDecision detect_class_numbering(const std::vector<int>& file_ids);

// File id -> 0-based internal id (-1 -> -1). nullopt if the id is not a class in that numbering.
// `numbering` must not be kAuto (kAuto is treated as kOneBased).
std::optional<int> class_from_file(int file_id, ClassNumbering numbering);
// 0-based internal id -> file id (-1 -> -1). Ids outside 0..2 are written unchanged.
int class_to_file(int internal_id, ClassNumbering numbering);

}  // namespace usvt::dataset
