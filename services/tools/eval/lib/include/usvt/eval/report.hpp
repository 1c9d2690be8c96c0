#pragma once
// Output of evaluation results: a terminal table (percentages, as TrackEval prints), JSON and CSV (raw
// fractions and counts, 17 significant digits, so values compare exactly).

#include <string>

#include "usvt/common/status.hpp"
#include "usvt/eval/trackeval.hpp"

namespace usvt::eval {

struct ReportInfo {
  std::string tracker_name;
  std::string class_mode;  // "mot_challenge", "per_class", "class_agnostic"
  bool preprocessing = true;
};

// One block per class (rows: sequences and COMBINED_SEQ), then the class combinations.
std::string format_table(const EvaluationResult& result, const ReportInfo& info);
std::string format_json(const EvaluationResult& result, const ReportInfo& info);
// Header "class,sequence,<fields...>", one row per class and sequence plus COMBINED_SEQ rows.
std::string format_csv(const EvaluationResult& result);

// kIoError naming the path.
[[nodiscard]] Status write_text_file(const std::string& path, const std::string& text);

}  // namespace usvt::eval
