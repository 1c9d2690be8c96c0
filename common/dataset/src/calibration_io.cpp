#include "usvt/dataset/calibration_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "text_util.hpp"

namespace usvt::dataset {

namespace {

Status bad(const std::string& source, std::size_t line, const std::string& what) {
  return error(StatusCode::kParseError, detail::location(source, line) + ": " + what);
}

// Numbers of a "label n1 n2 ..." line; a first token that is not a number is the label. `expected` is the
// count the line must have, or either of `expected` and `alternative` when that is not 0.
Status line_numbers(std::string_view line, const std::string& source, std::size_t line_number,
                    std::size_t expected, std::size_t alternative, const std::string& what,
                    std::vector<double>& out) {
  std::vector<std::string_view> tokens;
  detail::split_tokens(line, tokens);
  out.clear();
  std::size_t first = 0;
  double value = 0.0;
  if (!tokens.empty() && !detail::parse_double(tokens[0], value)) first = 1;  // the label
  for (std::size_t i = first; i < tokens.size(); ++i) {
    if (!detail::parse_double(tokens[i], value)) {
      return bad(source, line_number, what + ": '" + std::string(tokens[i]) + "' is not a number");
    }
    if (!std::isfinite(value)) {
      return bad(source, line_number, what + ": non-finite value '" + std::string(tokens[i]) + "'");
    }
    out.push_back(value);
  }
  if (out.size() != expected && (alternative == 0 || out.size() != alternative)) {
    const std::string counts =
        std::to_string(expected) + (alternative == 0 ? std::string() : " or " + std::to_string(alternative));
    return bad(source, line_number,
               what + ": expected " + counts + " numbers after the label, got " + std::to_string(out.size()));
  }
  return Status::ok();
}

bool is_rigid_last_row(const std::array<double, 16>& t) {
  constexpr double kTolerance = 1e-9;
  return std::fabs(t[12]) < kTolerance && std::fabs(t[13]) < kTolerance && std::fabs(t[14]) < kTolerance &&
         std::fabs(t[15] - 1.0) < kTolerance;
}

}  // namespace

std::array<double, 12> projection_matrix(const Calibration& calib) {
  const auto& k = calib.camera_matrix;
  return {k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0};
}

Status set_from_projection(const std::array<double, 12>& projection, Calibration& calib,
                           const std::string& source) {
  const double scale = projection[10];
  if (!(std::fabs(scale) > 1e-12)) {
    return error(StatusCode::kParseError, source + ": projection P[2][2] is 0, not a camera matrix");
  }
  std::array<double, 12> p{};
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = projection[i] / scale;
  // Left 3x3 must be K: upper triangular, last row (0, 0, 1), positive focal lengths.
  const double tolerance = 1e-9 * std::max({1.0, std::fabs(p[0]), std::fabs(p[5])});
  if (std::fabs(p[4]) > tolerance || std::fabs(p[8]) > tolerance || std::fabs(p[9]) > tolerance) {
    return error(StatusCode::kParseError,
                 source +
                     ": projection's left 3x3 is not an upper-triangular camera matrix (P = K [R | t] with a "
                     "rotation is not supported; give radar_to_camera the rotation)");
  }
  if (!(p[0] > 0.0) || !(p[5] > 0.0)) {
    return error(StatusCode::kParseError, source + ": projection has non-positive focal length");
  }
  calib.camera_matrix = {p[0], p[1], p[2], 0.0, p[5], p[6], 0.0, 0.0, 1.0};
  // P = K [I | t]: fold t = K^-1 p4 into the extrinsic (T' = [I | t] T), so K T' gives the same projection.
  const double p4x = p[3];
  const double p4y = p[7];
  const double p4z = p[11];
  if (p4x != 0.0 || p4y != 0.0 || p4z != 0.0) {
    const double fx = p[0];
    const double skew = p[1];
    const double cx = p[2];
    const double fy = p[5];
    const double cy = p[6];
    const double tz = p4z;
    const double ty = (p4y - cy * tz) / fy;
    const double tx = (p4x - skew * ty - cx * tz) / fx;
    auto& t = calib.radar_to_camera;
    t[3] += tx * t[15];
    t[7] += ty * t[15];
    t[11] += tz * t[15];
  }
  return Status::ok();
}

namespace {

// One non-empty line of a text calibration file.
struct CalibLine {
  std::string_view text;
  std::size_t number = 0;
  std::string label;  // first token without a trailing ':', empty when the line starts with a number
};

// Labels read by name, compared ignoring case. The first present one of each list is used.
constexpr const char* kExtrinsicLabels[] = {"Tr_radar_to_cam", "Tr_radar_to_camera", "Tr_velo_to_cam"};
constexpr const char* kProjectionLabels[] = {"P2", "P"};
constexpr const char* kRectificationLabel = "R0_rect";
// Labels that only KITTI-style files have: one of them (or an extrinsic label) selects reading by label.
constexpr const char* kKittiLabels[] = {"P0", "P1", "P2", "P3", "R0_rect", "Tr_imu_to_velo"};

bool same_label(const std::string& a, const char* b) {
  const std::size_t n = std::char_traits<char>::length(b);
  if (a.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

template <std::size_t N>
bool in_list(const std::string& label, const char* const (&labels)[N]) {
  return std::any_of(std::begin(labels), std::end(labels),
                     [&](const char* l) { return same_label(label, l); });
}

// The 3x4 (0 0 0 1 appended) or 4x4 radar-to-camera transform of `numbers`.
Status set_extrinsic(const std::vector<double>& numbers, const std::string& source, std::size_t line,
                     const std::string& what, Calibration& calib) {
  std::copy(numbers.begin(), numbers.end(), calib.radar_to_camera.begin());
  if (numbers.size() == 12) {
    calib.radar_to_camera[12] = 0.0;
    calib.radar_to_camera[13] = 0.0;
    calib.radar_to_camera[14] = 0.0;
    calib.radar_to_camera[15] = 1.0;
  } else if (!is_rigid_last_row(calib.radar_to_camera)) {
    return bad(source, line, what + ": last row is not 0 0 0 1");
  }
  return Status::ok();
}

Status set_projection(const std::vector<double>& numbers, const std::string& source, std::size_t line,
                      Calibration& calib) {
  std::array<double, 12> projection{};
  std::copy(numbers.begin(), numbers.end(), projection.begin());
  return set_from_projection(projection, calib, detail::location(source, line));
}

// KITTI-style: lines picked by label, every other labelled line ignored.
Expected<Calibration> parse_labelled(const std::vector<CalibLine>& lines, const std::string& source,
                                     Calibration calib) {
  std::vector<std::string> labels;
  for (const CalibLine& line : lines) {
    if (line.label.empty()) {
      return bad(source, line.number, "a line without a label in a file whose lines are read by label");
    }
    for (const CalibLine& earlier : lines) {
      if (&earlier == &line) break;
      if (same_label(earlier.label, line.label.c_str())) {
        return bad(
            source, line.number,
            "second '" + line.label + ":' line (first on line " + std::to_string(earlier.number) + ")");
      }
    }
    labels.push_back(line.label);
  }
  const auto find = [&](const char* label) -> const CalibLine* {
    for (const CalibLine& line : lines) {
      if (same_label(line.label, label)) return &line;
    }
    return nullptr;
  };
  const auto first_of = [&](const auto& list) -> const CalibLine* {
    for (const char* label : list) {
      if (const CalibLine* line = find(label)) return line;
    }
    return nullptr;
  };
  std::string found;
  for (const std::string& label : labels)
    found += (found.empty() ? "" : ", ") + label;
  const CalibLine* extrinsic = first_of(kExtrinsicLabels);
  if (extrinsic == nullptr) {
    return error(StatusCode::kParseError,
                 source +
                     ": no radar-to-camera line (Tr_radar_to_cam:, Tr_radar_to_camera: or Tr_velo_to_cam:); "
                     "labels found: " +
                     found);
  }
  const CalibLine* projection = first_of(kProjectionLabels);
  if (projection == nullptr) {
    return error(StatusCode::kParseError,
                 source + ": no projection line (P2: or P:); labels found: " + found);
  }
  std::vector<double> numbers;
  const std::string extrinsic_what = "radar-to-camera " + extrinsic->label + " (3x4 or 4x4)";
  USVT_RETURN_IF_ERROR(
      line_numbers(extrinsic->text, source, extrinsic->number, 12, 16, extrinsic_what, numbers));
  USVT_RETURN_IF_ERROR(set_extrinsic(numbers, source, extrinsic->number, extrinsic_what, calib));
  // KITTI's chain is P2 R0_rect Tr: the rectifying rotation goes into the extrinsic.
  if (const CalibLine* rect = find(kRectificationLabel)) {
    USVT_RETURN_IF_ERROR(line_numbers(rect->text, source, rect->number, 9, 0,
                                      "rectification " + rect->label + " 3x3", numbers));
    std::array<double, 16> t = calib.radar_to_camera;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 4; ++c) {
        t[r * 4 + c] = numbers[r * 3] * calib.radar_to_camera[c] +
                       numbers[r * 3 + 1] * calib.radar_to_camera[4 + c] +
                       numbers[r * 3 + 2] * calib.radar_to_camera[8 + c];
      }
    }
    calib.radar_to_camera = t;
  }
  USVT_RETURN_IF_ERROR(line_numbers(projection->text, source, projection->number, 12, 0,
                                    "projection " + projection->label + " 3x4", numbers));
  USVT_RETURN_IF_ERROR(set_projection(numbers, source, projection->number, calib));
  return calib;
}

// Composed and folded matrices can overflow on absurd input; refuse rather than project with inf.
Expected<Calibration> finite_or_error(Calibration calib, const std::string& source) {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!std::all_of(calib.radar_to_camera.begin(), calib.radar_to_camera.end(), finite) ||
      !std::all_of(calib.camera_matrix.begin(), calib.camera_matrix.end(), finite)) {
    return error(StatusCode::kParseError,
                 source + ": the calibration's matrices are not finite once composed");
  }
  return calib;
}

}  // namespace

Expected<Calibration> parse_calibration_txt(std::string_view text, const std::string& source) {
  Calibration calib;
  calib.source = source;
  detail::LineCursor cursor(text);
  std::string_view line;
  std::vector<CalibLine> lines;
  std::vector<std::string_view> tokens;
  bool by_label = false;
  while (cursor.next(line)) {
    if (detail::trim(line).empty()) continue;
    CalibLine entry;
    entry.text = line;
    entry.number = cursor.line_number();
    detail::split_tokens(line, tokens);
    double value = 0.0;
    if (!tokens.empty() && !detail::parse_double(tokens[0], value)) {
      std::string_view label = tokens[0];
      if (!label.empty() && label.back() == ':') label.remove_suffix(1);
      entry.label = std::string(label);
      by_label = by_label || in_list(entry.label, kExtrinsicLabels) || in_list(entry.label, kKittiLabels);
    }
    lines.push_back(std::move(entry));
  }
  if (by_label) {
    auto labelled = parse_labelled(lines, source, std::move(calib));
    if (!labelled) return labelled.status();
    return finite_or_error(std::move(*labelled), source);
  }
  // WaterScenes: the first two lines by position, whatever their labels.
  if (lines.empty())
    return error(StatusCode::kParseError, source + ": empty file, expected the 4x4 and 3x4 lines");
  if (lines.size() < 2) return error(StatusCode::kParseError, source + ": missing the 3x4 line");
  std::vector<double> numbers;
  const std::string extrinsic_what = "radar-to-camera 3x4 or 4x4";
  USVT_RETURN_IF_ERROR(line_numbers(lines[0].text, source, lines[0].number, 12, 16, extrinsic_what, numbers));
  USVT_RETURN_IF_ERROR(set_extrinsic(numbers, source, lines[0].number, extrinsic_what, calib));
  USVT_RETURN_IF_ERROR(
      line_numbers(lines[1].text, source, lines[1].number, 12, 0, "projection 3x4", numbers));
  USVT_RETURN_IF_ERROR(set_projection(numbers, source, lines[1].number, calib));
  return finite_or_error(std::move(calib), source);
}

Expected<Calibration> read_calibration_txt(const std::string& path) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_calibration_txt(*text, path);
}

std::string format_calibration_txt(const Calibration& calib) {
  std::string out = "Tr_radar_to_camera:";
  for (const double value : calib.radar_to_camera) {
    out += ' ';
    detail::append_double(out, value);
  }
  out += "\nP:";
  for (const double value : projection_matrix(calib)) {
    out += ' ';
    detail::append_double(out, value);
  }
  out += '\n';
  return out;
}

Status write_calibration_txt(const std::string& path, const Calibration& calib) {
  return detail::write_text_file(path, format_calibration_txt(calib));
}

namespace {

std::size_t line_of(const YAML::Node& node) {
  return static_cast<std::size_t>(node.Mark().line + 1);
}

template <std::size_t N>
Status read_numbers(const YAML::Node& map, const char* key, const std::string& source,
                    std::array<double, N>& out) {
  const YAML::Node node = map[key];
  if (!node.IsSequence() || node.size() != N) {
    return bad(source, line_of(node),
               std::string("'") + key + "' must be a list of " + std::to_string(N) + " numbers");
  }
  for (std::size_t i = 0; i < N; ++i) {
    const YAML::Node item = node[i];
    double value = 0.0;
    if (!item.IsScalar() || !detail::parse_double(detail::trim(item.Scalar()), value) ||
        !std::isfinite(value)) {
      return bad(source, line_of(item),
                 std::string("'") + key + "'[" + std::to_string(i) + "] is not a finite number");
    }
    out[i] = value;
  }
  return Status::ok();
}

Status read_unsigned(const YAML::Node& map, const char* key, const std::string& source, std::uint32_t& out) {
  const YAML::Node node = map[key];
  std::int64_t value = 0;
  if (!node.IsScalar() || !detail::parse_int64(detail::trim(node.Scalar()), value) || value < 0 ||
      value > std::numeric_limits<std::uint32_t>::max()) {
    return bad(source, line_of(node), std::string("'") + key + "' must be a non-negative integer");
  }
  out = static_cast<std::uint32_t>(value);
  return Status::ok();
}

// yaml-cpp recurses once per nesting level and can exhaust the stack on hostile input. A calibration file is
// a flat map of scalars and number lists, so refuse anything nested deeper than that before handing it to
// yaml-cpp.
Status check_nesting(std::string_view text, const std::string& source) {
  constexpr int kMaxFlowDepth = 8;
  constexpr std::size_t kMaxBlockColumn = 64;
  int depth = 0;
  detail::LineCursor cursor(text);
  std::string_view line;
  while (cursor.next(line)) {
    std::size_t column = 0;
    while (column < line.size() && (line[column] == ' ' || line[column] == '-' || line[column] == '\t'))
      ++column;
    if (column < line.size() && column > kMaxBlockColumn) {
      return bad(source, cursor.line_number(), "nesting too deep for a calibration file");
    }
    for (const char c : line) {
      if (c == '[' || c == '{') ++depth;
      if (c == ']' || c == '}') --depth;
      if (depth > kMaxFlowDepth)
        return bad(source, cursor.line_number(), "nesting too deep for a calibration file");
    }
  }
  return Status::ok();
}

}  // namespace

Expected<Calibration> parse_calibration_yaml(std::string_view text, const std::string& source) {
  USVT_RETURN_IF_ERROR(check_nesting(text, source));
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return bad(source, static_cast<std::size_t>(e.mark.line + 1), "YAML: " + e.msg);
  } catch (const std::exception& e) {
    return error(StatusCode::kParseError, source + ": YAML: " + e.what());
  }
  if (!root.IsMap())
    return error(StatusCode::kParseError, source + ": expected a YAML map of calibration keys");
  Calibration calib;
  calib.source = source;
  static const char* const kKeys[] = {"image_width", "image_height",    "camera_matrix",
                                      "distortion",  "radar_to_camera", "radar_time_offset_ns"};
  try {
    for (const auto& item : root) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : std::string("<non-scalar>");
      bool known = false;
      for (const char* k : kKeys)
        known = known || key == k;
      if (!known) return bad(source, line_of(item.first), "unknown key '" + key + "'");
    }
    for (const char* key : {"image_width", "image_height", "camera_matrix", "radar_to_camera"}) {
      if (!root[key]) return error(StatusCode::kParseError, source + ": missing required key '" + key + "'");
    }
    USVT_RETURN_IF_ERROR(read_unsigned(root, "image_width", source, calib.image_width_px));
    USVT_RETURN_IF_ERROR(read_unsigned(root, "image_height", source, calib.image_height_px));
    USVT_RETURN_IF_ERROR(read_numbers(root, "camera_matrix", source, calib.camera_matrix));
    if (root["distortion"]) USVT_RETURN_IF_ERROR(read_numbers(root, "distortion", source, calib.distortion));
    USVT_RETURN_IF_ERROR(read_numbers(root, "radar_to_camera", source, calib.radar_to_camera));
    if (!is_rigid_last_row(calib.radar_to_camera)) {
      return bad(source, line_of(root["radar_to_camera"]), "'radar_to_camera' last row is not 0 0 0 1");
    }
    if (root["radar_time_offset_ns"]) {
      const YAML::Node node = root["radar_time_offset_ns"];
      std::int64_t offset = 0;
      if (!node.IsScalar() || !detail::parse_int64(detail::trim(node.Scalar()), offset)) {
        return bad(source, line_of(node), "'radar_time_offset_ns' must be an integer");
      }
      calib.radar_time_offset_ns = offset;
    }
  } catch (const YAML::Exception& e) {
    return bad(source, static_cast<std::size_t>(e.mark.line + 1), "YAML: " + e.msg);
  } catch (const std::exception& e) {
    return error(StatusCode::kParseError, source + ": YAML: " + e.what());
  }
  return calib;
}

Expected<Calibration> read_calibration_yaml(const std::string& path) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_calibration_yaml(*text, path);
}

std::string format_calibration_yaml(const Calibration& calib) {
  const auto list = [](const auto& values) {
    std::string out = "[";
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) out += ", ";
      detail::append_double(out, values[i]);
    }
    return out + "]";
  };
  std::string out;
  out += "image_width: " + std::to_string(calib.image_width_px) + "\n";
  out += "image_height: " + std::to_string(calib.image_height_px) + "\n";
  out += "camera_matrix: " + list(calib.camera_matrix) + "  # row-major K [px]\n";
  out += "distortion: " + list(calib.distortion) + "  # k1, k2, p1, p2, k3\n";
  out += "radar_to_camera: " + list(calib.radar_to_camera) + "  # row-major 4x4, radar -> camera [m]\n";
  out += "radar_time_offset_ns: " + std::to_string(calib.radar_time_offset_ns) + "\n";
  return out;
}

Status write_calibration_yaml(const std::string& path, const Calibration& calib) {
  return detail::write_text_file(path, format_calibration_yaml(calib));
}

}  // namespace usvt::dataset
