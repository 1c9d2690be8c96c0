#pragma once
// ParseReport: what a reader skipped and why. Readers return Expected<...> for fatal problems (missing file,
// missing header column) and put every corrupt row here instead of failing: the row is skipped and counted,
// and the first `max_messages` messages are kept as "file:line: what". Stages copy the counts into their
// health counters.

#include <cstddef>
#include <string>
#include <vector>

namespace usvt::dataset {

struct FileParseCounts {
  std::string file;
  std::size_t good_rows = 0;
  std::size_t bad_rows = 0;
  std::size_t warnings = 0;  // accepted rows with a dropped field (e.g. an unknown class label)
};

class ParseReport {
 public:
  explicit ParseReport(std::size_t max_messages = 20) : max_messages_(max_messages) {}

  void add_good(const std::string& file, std::size_t rows = 1);
  // A skipped row: counted, message "file:line: what" kept while fewer than max_messages are stored.
  void add_bad(const std::string& file, std::size_t line, const std::string& what);
  // An accepted row or file with something ignored (unknown column, out-of-range optional field).
  void add_warning(const std::string& file, std::size_t line, const std::string& what);
  // Adds another report's counts and messages (up to this report's max_messages).
  void merge(const ParseReport& other);

  [[nodiscard]] std::size_t good_rows() const;
  [[nodiscard]] std::size_t bad_rows() const;
  [[nodiscard]] std::size_t warnings() const;
  [[nodiscard]] std::size_t suppressed_messages() const { return suppressed_; }
  [[nodiscard]] const std::vector<FileParseCounts>& files() const { return files_; }
  [[nodiscard]] const std::vector<std::string>& messages() const { return messages_; }
  [[nodiscard]] bool clean() const { return bad_rows() == 0 && warnings() == 0; }
  // One line: "N files, G good rows, B bad rows, W warnings" followed by the kept messages, one per line.
  [[nodiscard]] std::string summary() const;

 private:
  FileParseCounts& counts_for(const std::string& file);
  void keep_message(std::string message);

  std::size_t max_messages_;
  std::size_t suppressed_ = 0;
  std::vector<FileParseCounts> files_;
  std::vector<std::string> messages_;
};

}  // namespace usvt::dataset
