#include "usvt/dataset/parse_report.hpp"

#include <utility>

namespace usvt::dataset {

FileParseCounts& ParseReport::counts_for(const std::string& file) {
  // Readers report one file at a time, so the last entry is almost always the one.
  if (!files_.empty() && files_.back().file == file) return files_.back();
  for (auto& counts : files_) {
    if (counts.file == file) return counts;
  }
  files_.push_back(FileParseCounts{file, 0, 0, 0});
  return files_.back();
}

void ParseReport::keep_message(std::string message) {
  if (messages_.size() < max_messages_) {
    messages_.push_back(std::move(message));
  } else {
    ++suppressed_;
  }
}

void ParseReport::add_good(const std::string& file, std::size_t rows) {
  counts_for(file).good_rows += rows;
}

void ParseReport::add_bad(const std::string& file, std::size_t line, const std::string& what) {
  ++counts_for(file).bad_rows;
  keep_message(file + ":" + std::to_string(line) + ": " + what);
}

void ParseReport::add_warning(const std::string& file, std::size_t line, const std::string& what) {
  ++counts_for(file).warnings;
  keep_message(file + ":" + std::to_string(line) + ": warning: " + what);
}

void ParseReport::merge(const ParseReport& other) {
  for (const auto& counts : other.files_) {
    auto& mine = counts_for(counts.file);
    mine.good_rows += counts.good_rows;
    mine.bad_rows += counts.bad_rows;
    mine.warnings += counts.warnings;
  }
  for (const auto& message : other.messages_)
    keep_message(message);
  suppressed_ += other.suppressed_;
}

std::size_t ParseReport::good_rows() const {
  std::size_t total = 0;
  for (const auto& counts : files_)
    total += counts.good_rows;
  return total;
}

std::size_t ParseReport::bad_rows() const {
  std::size_t total = 0;
  for (const auto& counts : files_)
    total += counts.bad_rows;
  return total;
}

std::size_t ParseReport::warnings() const {
  std::size_t total = 0;
  for (const auto& counts : files_)
    total += counts.warnings;
  return total;
}

std::string ParseReport::summary() const {
  std::string text = std::to_string(files_.size()) + " files, " + std::to_string(good_rows()) +
                     " good rows, " + std::to_string(bad_rows()) + " bad rows, " +
                     std::to_string(warnings()) + " warnings";
  for (const auto& message : messages_)
    text += "\n  " + message;
  if (suppressed_ > 0) text += "\n  (" + std::to_string(suppressed_) + " more messages not kept)";
  return text;
}

}  // namespace usvt::dataset
