#include "usvt/dataset/mot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "text_util.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/fields.hpp"

namespace usvt::dataset {

namespace {

// A parsed row before its class id is mapped: row, raw class id, line.
template <typename Row>
struct Pending {
  Row row;
  int file_class = -1;
  std::size_t line = 0;
};

constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

// Reads field `index` (0-based) as a finite double; on failure records why in `why`, naming the column.
bool number_field(const std::vector<std::string_view>& fields, std::size_t index, const char* name,
                  double& out, std::string& why) {
  if (!detail::parse_double(fields[index], out)) {
    why = column_label(name, index + 1) + ": '" + std::string(fields[index]) + "' is not a number";
    return false;
  }
  if (!std::isfinite(out)) {
    why = column_label(name, index + 1) + ": non-finite value '" + std::string(fields[index]) + "'";
    return false;
  }
  return true;
}

// Reads field `index` as an integer in [min, max] (integral decimals such as "1.000000" accepted).
bool int_field(const std::vector<std::string_view>& fields, std::size_t index, const char* name, int& out,
               std::string& why, std::int64_t min = kIntMin, std::int64_t max = kIntMax) {
  return read_integral(fields[index], IntegralColumn{name, index + 1, min, max}, out, why);
}

// frame, id and the box: the first six fields every MOT row has.
bool common_fields(const std::vector<std::string_view>& fields, std::uint32_t& frame, int& id, BoxTlwh& box,
                   std::string& why) {
  int frame_value = 0;
  if (!int_field(fields, 0, "frame", frame_value, why, 1)) return false;
  frame = static_cast<std::uint32_t>(frame_value);
  if (!int_field(fields, 1, "id", id, why)) return false;
  if (!number_field(fields, 2, "bb_left", box.left, why) ||
      !number_field(fields, 3, "bb_top", box.top, why) ||
      !number_field(fields, 4, "bb_width", box.width, why) ||
      !number_field(fields, 5, "bb_height", box.height, why)) {
    return false;
  }
  if (box.width < 0.0 || box.height < 0.0) {
    why = "negative box size";
    return false;
  }
  return true;
}

// Splits every data line, hands the fields to `parse_row` (returns false and sets `why` for a bad row).
template <typename Row, typename ParseRow>
std::vector<Pending<Row>> parse_rows(std::string_view text, std::size_t min_fields, detail::ReportSink& sink,
                                     ParseRow parse_row) {
  std::vector<Pending<Row>> pending;
  detail::LineCursor cursor(text);
  std::string_view line;
  std::vector<std::string_view> fields;
  std::string why;
  while (cursor.next(line)) {
    if (detail::is_blank_or_comment(line)) continue;
    detail::split_fields(line, ',', fields);
    while (fields.size() > min_fields && fields.back().empty())
      fields.pop_back();  // trailing commas
    if (fields.size() < min_fields) {
      sink.bad(cursor.line_number(), "expected at least " + std::to_string(min_fields) + " fields, got " +
                                         std::to_string(fields.size()));
      continue;
    }
    Pending<Row> item;
    item.line = cursor.line_number();
    why.clear();
    if (!parse_row(fields, item, why)) {
      sink.bad(cursor.line_number(), why);
      continue;
    }
    pending.push_back(std::move(item));
  }
  return pending;
}

// Resolves the numbering (kAuto from the ids seen), maps class ids, and drops rows whose id is no class.
template <typename Row>
MotFile<Row> map_classes(std::vector<Pending<Row>>& pending, ClassNumbering numbering,
                         const std::string& source, detail::ReportSink& sink) {
  MotFile<Row> file;
  if (numbering == ClassNumbering::kAuto) {
    std::vector<int> ids;
    ids.reserve(pending.size());
    for (const auto& item : pending)
      ids.push_back(item.file_class);
    const NumberingDecision decision = detect_class_numbering(ids);
    numbering = decision.numbering;
    usvt::log::get().debug("{}: class ids read as {}{}", source, to_string(numbering),
                           decision.ambiguous ? " (ambiguous ids, README numbering assumed)" : " (detected)");
  }
  file.numbering = numbering;
  file.rows.reserve(pending.size());
  for (auto& item : pending) {
    const auto mapped = class_from_file(item.file_class, numbering);
    if (!mapped) {
      sink.bad(item.line, "class_id " + std::to_string(item.file_class) + " is not a class in " +
                              to_string(numbering) + " numbering");
      continue;
    }
    item.row.class_id = *mapped;
    file.rows.push_back(item.row);
  }
  sink.good(file.rows.size());
  return file;
}

}  // namespace

Expected<MotFile<GtRow>> parse_gt(std::string_view text, const std::string& source, ClassNumbering numbering,
                                  ParseReport* report) {
  detail::ReportSink sink(report, source);
  auto pending = parse_rows<GtRow>(
      text, 6, sink, [](const std::vector<std::string_view>& f, Pending<GtRow>& item, std::string& why) {
        GtRow& row = item.row;
        if (!common_fields(f, row.frame, row.id, row.box, why)) return false;
        int active = 1;
        if (f.size() > 6 && !int_field(f, 6, "active", active, why)) return false;
        row.active = active != 0;
        if (f.size() > 7 && !int_field(f, 7, "class_id", item.file_class, why)) return false;
        if (f.size() > 8 && !number_field(f, 8, "visibility", row.visibility, why)) return false;
        return true;
      });
  return map_classes(pending, numbering, source, sink);
}

Expected<MotFile<DetRow>> parse_det(std::string_view text, const std::string& source, ParseReport* report) {
  detail::ReportSink sink(report, source);
  auto pending = parse_rows<DetRow>(
      text, 7, sink, [](const std::vector<std::string_view>& f, Pending<DetRow>& item, std::string& why) {
        DetRow& row = item.row;
        int id = 0;
        if (!common_fields(f, row.frame, id, row.box, why)) return false;
        if (!number_field(f, 6, "conf", row.confidence, why)) return false;
        if (f.size() > 7 && !number_field(f, 7, "x", row.x, why)) return false;
        if (f.size() > 8 && !number_field(f, 8, "y", row.y, why)) return false;
        if (f.size() > 9 && !number_field(f, 9, "z", row.z, why)) return false;
        if (f.size() > 10 && !int_field(f, 10, "class_id", item.file_class, why)) return false;
        return true;
      });
  MotFile<DetRow> file;
  file.rows.reserve(pending.size());
  for (auto& item : pending) {
    const auto mapped = class_from_file(item.file_class, ClassNumbering::kOneBased);
    if (!mapped) {
      sink.bad(item.line,
               "class_id " + std::to_string(item.file_class) + " is not a class in one-based numbering");
      continue;
    }
    item.row.class_id = *mapped;
    file.rows.push_back(item.row);
  }
  sink.good(file.rows.size());
  return file;
}

Expected<MotFile<TrackRow>> parse_tracks(std::string_view text, const std::string& source,
                                         ClassNumbering numbering, ParseReport* report) {
  detail::ReportSink sink(report, source);
  auto pending = parse_rows<TrackRow>(
      text, 7, sink, [](const std::vector<std::string_view>& f, Pending<TrackRow>& item, std::string& why) {
        TrackRow& row = item.row;
        if (!common_fields(f, row.frame, row.id, row.box, why)) return false;
        if (!number_field(f, 6, "score", row.score, why)) return false;
        if (f.size() > 7 && !int_field(f, 7, "class_id", item.file_class, why)) return false;
        return true;
      });
  return map_classes(pending, numbering, source, sink);
}

Expected<MotFile<GtRow>> read_gt(const std::string& path, ClassNumbering numbering, ParseReport* report) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_gt(*text, path, numbering, report);
}

Expected<MotFile<DetRow>> read_det(const std::string& path, ParseReport* report) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_det(*text, path, report);
}

Expected<MotFile<TrackRow>> read_tracks(const std::string& path, ClassNumbering numbering,
                                        ParseReport* report) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_tracks(*text, path, numbering, report);
}

namespace {

ClassNumbering concrete(ClassNumbering numbering) {
  return numbering == ClassNumbering::kAuto ? ClassNumbering::kOneBased : numbering;
}

void append_box(std::string& out, const BoxTlwh& box) {
  detail::append_double(out, box.left);
  out += ',';
  detail::append_double(out, box.top);
  out += ',';
  detail::append_double(out, box.width);
  out += ',';
  detail::append_double(out, box.height);
}

}  // namespace

std::string format_gt(const std::vector<GtRow>& rows, ClassNumbering numbering) {
  numbering = concrete(numbering);
  std::string out;
  out.reserve(rows.size() * 48);
  for (const auto& row : rows) {
    detail::append_int(out, row.frame);
    out += ',';
    detail::append_int(out, row.id);
    out += ',';
    append_box(out, row.box);
    out += row.active ? ",1," : ",0,";
    detail::append_int(out, class_to_file(row.class_id, numbering));
    out += ',';
    detail::append_double(out, row.visibility);
    out += '\n';
  }
  return out;
}

std::string format_det(const std::vector<DetRow>& rows) {
  std::string out;
  out.reserve(rows.size() * 58);
  const bool with_class =
      std::any_of(rows.begin(), rows.end(), [](const DetRow& row) { return row.class_id >= 0; });
  for (const auto& row : rows) {
    detail::append_int(out, row.frame);
    out += ",-1,";
    append_box(out, row.box);
    out += ',';
    detail::append_double(out, row.confidence);
    out += ',';
    detail::append_double(out, row.x);
    out += ',';
    detail::append_double(out, row.y);
    out += ',';
    detail::append_double(out, row.z);
    if (with_class) {
      out += ',';
      detail::append_int(out, class_to_file(row.class_id, ClassNumbering::kOneBased));
    }
    out += '\n';
  }
  return out;
}

std::string format_tracks(const std::vector<TrackRow>& rows, ClassNumbering numbering) {
  numbering = concrete(numbering);
  std::string out;
  out.reserve(rows.size() * 56);
  for (const auto& row : rows) {
    detail::append_int(out, row.frame);
    out += ',';
    detail::append_int(out, row.id);
    out += ',';
    append_box(out, row.box);
    out += ',';
    detail::append_double(out, row.score);
    out += ',';
    detail::append_int(out, class_to_file(row.class_id, numbering));
    out += ",-1,-1\n";
  }
  return out;
}

Status write_gt(const std::string& path, const std::vector<GtRow>& rows, ClassNumbering numbering) {
  return detail::write_text_file(path, format_gt(rows, numbering));
}

Status write_det(const std::string& path, const std::vector<DetRow>& rows) {
  return detail::write_text_file(path, format_det(rows));
}

Status write_tracks(const std::string& path, const std::vector<TrackRow>& rows, ClassNumbering numbering) {
  return detail::write_text_file(path, format_tracks(rows, numbering));
}

}  // namespace usvt::dataset
