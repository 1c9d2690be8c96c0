#include "usvt/dataset/seqinfo.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "text_util.hpp"

namespace usvt::dataset {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Status bad(const std::string& source, std::size_t line, const std::string& what) {
  return error(StatusCode::kParseError, detail::location(source, line) + ": " + what);
}

Status parse_dimension(std::string_view value, const std::string& key, const std::string& source,
                       std::size_t line, std::uint32_t& out) {
  std::int64_t n = 0;
  if (!detail::parse_int64(value, n) || n < 0 || n > std::numeric_limits<std::uint32_t>::max()) {
    return bad(source, line, key + ": '" + std::string(value) + "' is not a non-negative integer");
  }
  out = static_cast<std::uint32_t>(n);
  return Status::ok();
}

// "; keys not recognised: 'a', 'b'" for the keys kept in `extra`, or nothing.
std::string unrecognised_keys(const SeqInfo& info) {
  if (info.extra.empty()) return "";
  std::string out = "; keys not recognised: ";
  for (std::size_t i = 0; i < info.extra.size(); ++i)
    out += (i > 0 ? ", '" : "'") + info.extra[i].first + "'";
  return out;
}

}  // namespace

std::string seqinfo_key(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (const char c : key) {
    if (c == ' ' || c == '\t' || c == '_' || c == '-') continue;
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

std::size_t seqinfo_separator(std::string_view line) {
  return line.find_first_of("=:");
}

Expected<SeqInfo> parse_seqinfo(std::string_view text, const std::string& source) {
  SeqInfo info;
  detail::LineCursor cursor(text);
  std::string_view raw;
  bool in_sequence = false;
  bool seen_section = false;
  bool has_name = false;
  bool has_rate = false;
  bool has_length = false;
  std::vector<std::string> seen_keys;
  while (cursor.next(raw)) {
    const std::size_t line = cursor.line_number();
    const std::string_view t = detail::trim(raw);
    if (t.empty() || t.front() == '#' || t.front() == ';') continue;
    if (t.front() == '[') {
      if (t.back() != ']') return bad(source, line, "malformed section header '" + std::string(t) + "'");
      in_sequence = lower(detail::trim(t.substr(1, t.size() - 2))) == "sequence";
      seen_section = seen_section || in_sequence;
      continue;
    }
    const std::size_t eq = seqinfo_separator(t);
    if (eq == std::string_view::npos)
      return bad(source, line, "expected key=value, got '" + std::string(t) + "'");
    const std::string key_text(detail::trim(t.substr(0, eq)));
    const std::string_view value = detail::trim(t.substr(eq + 1));
    if (key_text.empty()) return bad(source, line, "empty key");
    if (!in_sequence) continue;  // other sections are not ours
    const std::string key = seqinfo_key(key_text);
    if (std::find(seen_keys.begin(), seen_keys.end(), key) != seen_keys.end()) {
      return bad(source, line, "duplicate key '" + key_text + "'");
    }
    seen_keys.push_back(key);
    if (key == "name") {
      info.name = std::string(value);
      has_name = !info.name.empty();
      if (!has_name) return bad(source, line, "name is empty");
    } else if (key == "imdir") {
      info.im_dir = std::string(value);
    } else if (key == "framerate") {
      double rate = 0.0;
      if (!detail::parse_double(value, rate) || !std::isfinite(rate) || rate <= 0.0) {
        return bad(source, line, "frameRate: '" + std::string(value) + "' is not a positive number");
      }
      info.frame_rate_hz = rate;
      has_rate = true;
    } else if (key == "seqlength") {
      USVT_RETURN_IF_ERROR(parse_dimension(value, "seqLength", source, line, info.seq_length));
      has_length = true;
    } else if (key == "imwidth") {
      USVT_RETURN_IF_ERROR(parse_dimension(value, "imWidth", source, line, info.im_width_px));
    } else if (key == "imheight") {
      USVT_RETURN_IF_ERROR(parse_dimension(value, "imHeight", source, line, info.im_height_px));
    } else if (key == "imext") {
      info.im_ext = std::string(value);
      if (!info.im_ext.empty() && info.im_ext.front() != '.') info.im_ext.insert(0, ".");
    } else {
      info.extra.emplace_back(key_text, std::string(value));
    }
  }
  if (!seen_section) {
    return error(StatusCode::kParseError, source + ": no [Sequence] section");
  }
  const char* missing = !has_name ? "name" : !has_rate ? "frameRate" : !has_length ? "seqLength" : nullptr;
  if (missing != nullptr) {
    return error(StatusCode::kParseError,
                 source + ": missing required key '" + missing + "' in [Sequence]" + unrecognised_keys(info));
  }
  return info;
}

Expected<SeqInfo> read_seqinfo(const std::string& path) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_seqinfo(*text, path);
}

std::string format_seqinfo(const SeqInfo& info) {
  std::string out = "[Sequence]\nname=" + info.name + "\nimDir=" + info.im_dir + "\nframeRate=";
  detail::append_double(out, info.frame_rate_hz);
  out += "\nseqLength=" + std::to_string(info.seq_length);
  out += "\nimWidth=" + std::to_string(info.im_width_px);
  out += "\nimHeight=" + std::to_string(info.im_height_px);
  out += "\nimExt=" + info.im_ext + "\n";
  for (const auto& [key, value] : info.extra)
    out += key + "=" + value + "\n";
  return out;
}

Status write_seqinfo(const std::string& path, const SeqInfo& info) {
  return detail::write_text_file(path, format_seqinfo(info));
}

}  // namespace usvt::dataset
