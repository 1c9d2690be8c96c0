#include "usvt/eval/mot_input.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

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

// Comma-separated when the line has a comma (spaces around fields allowed), else whitespace-separated.
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  if (line.find(',') != std::string_view::npos) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(
          trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (!fields.empty() && fields.back().empty()) fields.pop_back();  // trailing separator
    return;
  }
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i])) != 0)
      ++i;
    const std::size_t start = i;
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i])) == 0)
      ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
}

bool parse_double(std::string_view token, double& out) {
  if (token.empty() || token.size() > 64) return false;
  char buffer[72];
  std::copy(token.begin(), token.end(), buffer);
  buffer[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  out = std::strtod(buffer, &end);
  return end == buffer + token.size() && errno != ERANGE && std::isfinite(out);
}

// numpy's astype(int) truncates toward zero.
bool parse_truncated_int(std::string_view token, int& out) {
  double value = 0;
  if (!parse_double(token, value) || std::fabs(value) >= 2147483648.0) return false;
  out = static_cast<int>(std::trunc(value));
  return true;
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
  std::vector<std::string_view> fields;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) {
      if (end == text.size()) break;
      continue;
    }
    split_fields(line, fields);
    if (fields.size() < min_fields) {
      return line_error(source, line_number,
                        std::to_string(fields.size()) + " fields, need at least " +
                            std::to_string(min_fields) +
                            (is_gt ? " (frame,id,left,top,width,height,active,class)"
                                   : " (frame,id,left,top,width,height)"));
    }
    const std::string_view frame_token = fields[0];
    const bool canonical = !frame_token.empty() && frame_token.size() <= 9 && frame_token[0] != '0' &&
                           std::all_of(frame_token.begin(), frame_token.end(), [](char c) {
                             return std::isdigit(static_cast<unsigned char>(c)) != 0;
                           });
    if (!canonical) {
      return line_error(
          source, line_number,
          "frame '" + std::string(frame_token) + "' is not a positive integer without leading zeros");
    }
    const int frame = std::atoi(std::string(frame_token).c_str());
    if (frame > seq_length) {
      return line_error(source, line_number,
                        "frame " + std::to_string(frame) + " beyond seqLength " + std::to_string(seq_length));
    }
    int id = 0;
    if (!parse_truncated_int(fields[1], id)) {
      return line_error(source, line_number, "id '" + std::string(fields[1]) + "' is not a number");
    }
    const bool check_ids = kind != MotFileKind::kDetection;
    if (check_ids && id < 0) return line_error(source, line_number, "negative id " + std::to_string(id));
    double box[4];
    for (int k = 0; k < 4; ++k) {
      if (!parse_double(fields[static_cast<std::size_t>(2 + k)], box[k])) {
        return line_error(source, line_number,
                          "box field " + std::to_string(3 + k) + " '" +
                              std::string(fields[static_cast<std::size_t>(2 + k)]) +
                              "' is not a finite number");
      }
    }
    MotFrame& f = file.frames[static_cast<std::size_t>(frame - 1)];
    int cls = 1;
    if (fields.size() >= 8) {
      if (!parse_truncated_int(fields[7], cls)) {
        return line_error(source, line_number, "class '" + std::string(fields[7]) + "' is not a number");
      }
    } else {
      file.has_class_column = false;
    }
    int zero_marked = 1;
    double confidence = 1.0;
    if (is_gt) {
      if (!parse_truncated_int(fields[6], zero_marked)) {
        return line_error(source, line_number,
                          "active flag '" + std::string(fields[6]) + "' is not a number");
      }
    } else if (fields.size() >= 7 && !parse_double(fields[6], confidence)) {
      return line_error(source, line_number, "confidence '" + std::string(fields[6]) + "' is not a number");
    }
    f.ids.push_back(id);
    f.classes.push_back(cls);
    f.boxes.push_back(BoxTlwh{box[0], box[1], box[2], box[3]});
    f.zero_marked.push_back(zero_marked);
    f.confidences.push_back(confidence);
    f.lines.push_back(static_cast<int>(line_number));
    ++file.rows;
    if (end == text.size()) break;
  }
  if (file.rows == 0) file.has_class_column = false;
  if (kind != MotFileKind::kDetection) {
    // An id twice in one frame: reported at its second line.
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
          return line_error(source, static_cast<std::size_t>(id_lines[k].second),
                            "id " + std::to_string(id_lines[k].first) + " appears twice in frame " +
                                std::to_string(t + 1) + " (first at line " +
                                std::to_string(id_lines[k - 1].second) + ")");
        }
      }
    }
  }
  return file;
}

Expected<MotFile> read_mot_file(const std::string& path, int seq_length, MotFileKind kind) {
  auto text = read_text(path);
  if (!text) return text.status();
  return parse_mot_file(*text, path, seq_length, kind);
}

Expected<int> parse_seq_length(std::string_view text, const std::string& source) {
  bool in_sequence = false;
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
      in_sequence = line == "[Sequence]";
      continue;
    }
    if (!in_sequence) continue;
    const std::size_t sep = line.find_first_of("=:");
    if (sep == std::string_view::npos) continue;
    std::string key(trim(line.substr(0, sep)));
    std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
    if (key != "seqlength") continue;
    const std::string value(trim(line.substr(sep + 1)));
    char* parse_end = nullptr;
    const long length = std::strtol(value.c_str(), &parse_end, 10);
    if (value.empty() || *parse_end != '\0' || length < 0 || length > 100000000) {
      return line_error(source, line_number, "seqLength '" + value + "' is not a non-negative integer");
    }
    return static_cast<int>(length);
  }
  return error(StatusCode::kParseError, source + ": no seqLength in a [Sequence] section");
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
      if (std::find(names.begin(), names.end(), wanted) == names.end()) {
        return error(StatusCode::kNotFound, "sequence " + wanted + " not found under " + root.string());
      }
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
