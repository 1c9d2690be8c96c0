#include "usvt/eval/mot_input.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "usvt/dataset/fields.hpp"
#include "usvt/dataset/mot_rows.hpp"
#include "usvt/dataset/seqinfo.hpp"

namespace usvt::eval {
namespace {

namespace fs = std::filesystem;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0)
    s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0)
    s.remove_suffix(1);
  return s;
}

Status line_error(const std::string& source, std::size_t line, const std::string& what) {
  return error(StatusCode::kParseError, source + ":" + std::to_string(line) + ": " + what);
}

Expected<std::string> read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error(StatusCode::kNotFound, "cannot open " + path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return error(StatusCode::kIoError, "cannot read " + path);
  return text.str();
}

// One row of a MOT file, as read.
struct Row {
  int frame = 0;
  int id = 0;
  BoxTlwh box;
  int cls = 1;
  int zero_marked = 1;
  double confidence = 1.0;
};

constexpr std::int64_t kAnyInt = std::numeric_limits<int>::min();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

// TrackEval's policy on the fields of one row (at least the kind's minimum); false with `why` naming the
// column. The tokens and numbers are usvt::dataset's MOT rules.
bool parse_row(const dataset::MotLine& line, int seq_length, MotFileKind kind, Row& row, std::string& why) {
  dataset::MotHead head;
  if (!dataset::read_mot_head(line, head, why)) return false;
  row.frame = static_cast<int>(head.frame);  // 1..2^31-1
  if (row.frame > seq_length) {
    why = "frame " + std::to_string(row.frame) + " beyond seqLength " + std::to_string(seq_length);
    return false;
  }
  row.id = head.id;
  if (kind != MotFileKind::kDetection && row.id < 0) {
    why = "negative id " + std::to_string(row.id);
    return false;
  }
  row.box = head.box;
  if (line.fields.size() >= 8 && !dataset::mot_integer(line, 7, "class", kAnyInt, kIntMax, row.cls, why))
    return false;
  if (kind == MotFileKind::kGroundTruth)
    return dataset::mot_integer(line, 6, "active", kAnyInt, kIntMax, row.zero_marked, why);
  return line.fields.size() < 7 || dataset::mot_number(line, 6, "confidence", row.confidence, why);
}

void add_row(MotFile& file, const Row& row, std::size_t line_number) {
  MotFrame& f = file.frames[static_cast<std::size_t>(row.frame - 1)];
  f.ids.push_back(row.id);
  f.classes.push_back(row.cls);
  f.boxes.push_back(row.box);
  f.zero_marked.push_back(row.zero_marked);
  f.confidences.push_back(row.confidence);
  f.lines.push_back(static_cast<int>(line_number));
  ++file.rows;
}

// An id twice in one frame: reported at its second line.
Status check_unique_ids(const MotFile& file) {
  std::vector<std::pair<int, int>> id_lines;
  for (std::size_t t = 0; t < file.frames.size(); ++t) {
    const MotFrame& f = file.frames[t];
    if (f.ids.size() < 2) continue;
    id_lines.clear();
    for (std::size_t k = 0; k < f.ids.size(); ++k)
      id_lines.emplace_back(f.ids[k], f.lines[k]);
    std::sort(id_lines.begin(), id_lines.end());
    for (std::size_t k = 1; k < id_lines.size(); ++k) {
      if (id_lines[k].first == id_lines[k - 1].first) {
        return line_error(file.source, static_cast<std::size_t>(id_lines[k].second),
                          "id " + std::to_string(id_lines[k].first) + " appears twice in frame " +
                              std::to_string(t + 1) + " (first at line " +
                              std::to_string(id_lines[k - 1].second) + ")");
      }
    }
  }
  return Status::ok();
}

}  // namespace

Expected<MotFile> parse_mot_file(std::string_view text, const std::string& source, int seq_length,
                                 MotFileKind kind) {
  if (seq_length < 0) return error(StatusCode::kInvalidArgument, source + ": negative sequence length");
  const bool is_gt = kind == MotFileKind::kGroundTruth;
  const std::size_t min_fields = is_gt ? 8 : 6;
  MotFile file;
  file.source = source;
  file.frames.resize(static_cast<std::size_t>(seq_length));
  file.has_class_column = true;
  dataset::MotLineReader reader(text);
  dataset::MotLine line;
  std::string why;
  while (reader.next(line)) {
    if (!dataset::mot_has_fields(line, min_fields, why)) {
      return line_error(source, line.number,
                        why + (is_gt ? " (frame,id,left,top,width,height,active,class)"
                                     : " (frame,id,left,top,width,height)"));
    }
    Row row;
    if (!parse_row(line, seq_length, kind, row, why)) return line_error(source, line.number, why);
    if (line.fields.size() < 8) file.has_class_column = false;
    add_row(file, row, line.number);
  }
  if (file.rows == 0) file.has_class_column = false;
  if (kind != MotFileKind::kDetection) USVT_RETURN_IF_ERROR(check_unique_ids(file));
  return file;
}

Expected<MotFile> read_mot_file(const std::string& path, int seq_length, MotFileKind kind) {
  auto text = read_text(path);
  if (!text) return text.status();
  return parse_mot_file(*text, path, seq_length, kind);
}

namespace {

bool is_sequence_section(std::string_view line) {
  if (line.size() < 2 || line.back() != ']') return false;
  return dataset::seqinfo_key(trim(line.substr(1, line.size() - 2))) == "sequence";
}

// The seqLength value of a [Sequence] line, or a message naming file:line.
Expected<int> seq_length_value(std::string_view value, const std::string& source, std::size_t line_number) {
  std::int64_t length = 0;
  if (dataset::parse_integral(value, 0, 100000000, length) != dataset::IntegralStatus::kOk) {
    return line_error(source, line_number,
                      "seqLength '" + std::string(value) + "' is not a non-negative integer");
  }
  return static_cast<int>(length);
}

}  // namespace

Expected<int> parse_seq_length(std::string_view text, const std::string& source) {
  bool in_sequence = false;
  std::string keys;  // the keys of [Sequence], for the message when seqLength is absent
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[') {
      in_sequence = is_sequence_section(line);
      continue;
    }
    const std::size_t sep = dataset::seqinfo_separator(line);
    if (!in_sequence || sep == std::string_view::npos) continue;
    const std::string_view key = trim(line.substr(0, sep));
    if (dataset::seqinfo_key(key) == "seqlength") {
      return seq_length_value(trim(line.substr(sep + 1)), source, line_number);
    }
    keys += (keys.empty() ? "'" : ", '") + std::string(key) + "'";
  }
  return error(StatusCode::kParseError, source + ": no seqLength in a [Sequence] section" +
                                            (keys.empty() ? std::string() : " (keys there: " + keys + ")"));
}

Expected<int> read_seq_length(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.status();
  return parse_seq_length(*text, path);
}

Expected<std::vector<SequencePaths>> discover_sequences(const std::string& gt_root,
                                                        const std::string& tracker_dir,
                                                        const std::string& split,
                                                        const std::vector<std::string>& only) {
  std::error_code ec;
  if (!fs::is_directory(gt_root, ec)) return error(StatusCode::kNotFound, "gt folder not found: " + gt_root);
  if (!fs::is_directory(tracker_dir, ec)) {
    return error(StatusCode::kNotFound, "tracker folder not found: " + tracker_dir);
  }
  auto sequences_in = [](const fs::path& root) {
    std::vector<std::string> names;
    std::error_code iter_ec;
    for (const auto& entry : fs::directory_iterator(root, iter_ec)) {
      if (entry.is_directory() && fs::is_regular_file(entry.path() / "gt" / "gt.txt")) {
        names.push_back(entry.path().filename().string());
      }
    }
    std::sort(names.begin(), names.end());
    return names;
  };
  fs::path root(gt_root);
  std::vector<std::string> names = sequences_in(root);
  if (names.empty() && fs::is_directory(root / "images" / split, ec)) {
    root = root / "images" / split;
    names = sequences_in(root);
  }
  if (names.empty()) {
    return error(StatusCode::kNotFound, "no sequences (<seq>/gt/gt.txt) under " + gt_root + " or " +
                                            (fs::path(gt_root) / "images" / split).string());
  }
  if (!only.empty()) {
    for (const std::string& wanted : only) {
      if (std::find(names.begin(), names.end(), wanted) != names.end()) continue;
      if (fs::is_directory(root / wanted, ec)) {  // the folder is there: name the file it lacks
        return error(StatusCode::kNotFound, "sequence " + wanted + ": '" +
                                                (root / wanted / "gt" / "gt.txt").string() + "' is missing");
      }
      return error(StatusCode::kNotFound, "sequence " + wanted + " not found under " + root.string());
    }
    names = only;
    std::sort(names.begin(), names.end());
    names.erase(std::unique(names.begin(), names.end()), names.end());
  }
  std::vector<SequencePaths> out;
  for (const std::string& name : names) {
    SequencePaths paths;
    paths.name = name;
    paths.seqinfo = (root / name / "seqinfo.ini").string();
    paths.gt = (root / name / "gt" / "gt.txt").string();
    const fs::path direct = fs::path(tracker_dir) / (name + ".txt");
    const fs::path sub = fs::path(tracker_dir) / "data" / (name + ".txt");
    if (fs::is_regular_file(direct, ec)) {
      paths.tracker = direct.string();
    } else if (fs::is_regular_file(sub, ec)) {
      paths.tracker = sub.string();
    } else {
      return error(StatusCode::kNotFound,
                   "tracker file not found for sequence " + name + ": " + direct.string());
    }
    out.push_back(std::move(paths));
  }
  return out;
}

Expected<std::vector<SequenceInput>> load_sequences(const std::vector<SequencePaths>& paths,
                                                    MotFileKind results_kind) {
  std::vector<SequenceInput> out;
  out.reserve(paths.size());
  for (const SequencePaths& p : paths) {
    SequenceInput input;
    input.name = p.name;
    auto length = read_seq_length(p.seqinfo);
    if (!length) return length.status();
    input.num_frames = *length;
    auto gt = read_mot_file(p.gt, input.num_frames, MotFileKind::kGroundTruth);
    if (!gt) return gt.status();
    input.gt = std::move(*gt);
    auto tracker = read_mot_file(p.tracker, input.num_frames, results_kind);
    if (!tracker) return tracker.status();
    input.tracker = std::move(*tracker);
    out.push_back(std::move(input));
  }
  return out;
}

}  // namespace usvt::eval
