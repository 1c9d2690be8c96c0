#include "usvt/dataset/mot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "text_util.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/mot_rows.hpp"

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

// An optional integer column of usvt's row types: any int.
bool int_field(const MotLine& line, std::size_t index, const char* name, int& out, std::string& why) {
  return mot_integer(line, index, name, kIntMin, kIntMax, out, why);
}

// frame, id and the box: the first six fields every MOT row has; boxes of usvt's rows have no negative size.
bool common_fields(const MotLine& line, std::uint32_t& frame, int& id, BoxTlwh& box, std::string& why) {
  MotHead head;
  if (!read_mot_head(line, head, why)) return false;
  if (head.box.width < 0.0 || head.box.height < 0.0) {
    why = "negative box size";
    return false;
  }
  frame = head.frame;
  id = head.id;
  box = head.box;
  return true;
}

// Reads every data line, hands it to `parse_row` (returns false and sets `why` for a bad row).
template <typename Row, typename ParseRow>
std::vector<Pending<Row>> parse_rows(std::string_view text, std::size_t min_fields, detail::ReportSink& sink,
                                     ParseRow parse_row) {
  std::vector<Pending<Row>> pending;
  MotLineReader reader(text);
  MotLine line;
  std::string why;
  while (reader.next(line)) {
    why.clear();
    Pending<Row> item;
    item.line = line.number;
    if (!mot_has_fields(line, min_fields, why) || !parse_row(line, item, why)) {
      sink.bad(line.number, why);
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
  auto pending =
      parse_rows<GtRow>(text, 6, sink, [](const MotLine& line, Pending<GtRow>& item, std::string& why) {
        GtRow& row = item.row;
        if (!common_fields(line, row.frame, row.id, row.box, why)) return false;
        int active = 1;
        if (line.fields.size() > 6 && !int_field(line, 6, "active", active, why)) return false;
        row.active = active != 0;
        if (line.fields.size() > 7 && !int_field(line, 7, "class_id", item.file_class, why)) return false;
        if (line.fields.size() > 8 && !mot_number(line, 8, "visibility", row.visibility, why)) return false;
        return true;
      });
  return map_classes(pending, numbering, source, sink);
}

Expected<MotFile<DetRow>> parse_det(std::string_view text, const std::string& source, ParseReport* report) {
  detail::ReportSink sink(report, source);
  auto pending =
      parse_rows<DetRow>(text, 7, sink, [](const MotLine& line, Pending<DetRow>& item, std::string& why) {
        DetRow& row = item.row;
        int id = 0;
        if (!common_fields(line, row.frame, id, row.box, why)) return false;
        if (!mot_number(line, 6, "conf", row.confidence, why)) return false;
        if (line.fields.size() > 7 && !mot_number(line, 7, "x", row.x, why)) return false;
        if (line.fields.size() > 8 && !mot_number(line, 8, "y", row.y, why)) return false;
        if (line.fields.size() > 9 && !mot_number(line, 9, "z", row.z, why)) return false;
        if (line.fields.size() > 10 && !int_field(line, 10, "class_id", item.file_class, why)) return false;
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
  auto pending =
      parse_rows<TrackRow>(text, 7, sink, [](const MotLine& line, Pending<TrackRow>& item, std::string& why) {
        TrackRow& row = item.row;
        if (!common_fields(line, row.frame, row.id, row.box, why)) return false;
        if (!mot_number(line, 6, "score", row.score, why)) return false;
        if (line.fields.size() > 7 && !int_field(line, 7, "class_id", item.file_class, why)) return false;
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
