#include "usvt/eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace usvt::eval {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buffer[40];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buffer, sizeof buffer, "%.0f", v);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
  }
  return buffer;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void json_array(std::ostringstream& out, const AlphaArray& a) {
  out << '[';
  for (std::size_t k = 0; k < a.size(); ++k)
    out << (k ? "," : "") << number(a[k]);
  out << ']';
}

void json_metrics(std::ostringstream& out, const MetricSet& m, const std::string& indent) {
  out << "{\n";
  for (const NamedValue& f : summary_fields(m))
    out << indent << "  " << quoted(f.name) << ": " << number(f.value) << ",\n";
  const HotaResult& h = m.hota;
  const std::pair<const char*, const AlphaArray*> arrays[] = {
      {"HOTA", &h.hota},    {"DetA", &h.det_a},   {"AssA", &h.ass_a},   {"DetRe", &h.det_re},
      {"DetPr", &h.det_pr}, {"AssRe", &h.ass_re}, {"AssPr", &h.ass_pr}, {"LocA", &h.loc_a},
      {"OWTA", &h.owta},    {"HOTA_TP", &h.tp},   {"HOTA_FN", &h.fn},   {"HOTA_FP", &h.fp}};
  out << indent << "  \"alpha\": {";
  bool first = true;
  for (const auto& [name, values] : arrays) {
    out << (first ? "" : ", ") << quoted(name) << ": ";
    json_array(out, *values);
    first = false;
  }
  out << "}\n" << indent << "}";
}

std::string percent(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", 100.0 * v);
  return buffer;
}

std::string integer(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f", v);
  return buffer;
}

struct Column {
  const char* name;
  bool is_percent;
};
constexpr Column kTableColumns[] = {{"HOTA", true},    {"DetA", true},    {"AssA", true},   {"LocA", true},
                                    {"HOTA(0)", true}, {"MOTA", true},    {"MOTP", true},   {"IDF1", true},
                                    {"IDSW", false},   {"Frag", false},   {"MT", false},    {"ML", false},
                                    {"CLR_TP", false}, {"CLR_FN", false}, {"CLR_FP", false}};

double field(const std::vector<NamedValue>& fields, const std::string& name) {
  for (const NamedValue& f : fields) {
    if (f.name == name) return f.value;
  }
  return std::nan("");
}

void table_block(std::ostringstream& out, const std::string& title,
                 const std::vector<std::pair<std::string, const MetricSet*>>& rows) {
  std::size_t name_width = 14;
  for (const auto& row : rows)
    name_width = std::max(name_width, row.first.size());
  out << title << '\n';
  char cell[64];
  std::snprintf(cell, sizeof cell, "%-*s", static_cast<int>(name_width), "sequence");
  out << cell;
  for (const Column& c : kTableColumns) {
    std::snprintf(cell, sizeof cell, " %8s", c.name);
    out << cell;
  }
  out << '\n';
  for (const auto& [name, metrics] : rows) {
    const std::vector<NamedValue> fields = summary_fields(*metrics);
    std::snprintf(cell, sizeof cell, "%-*s", static_cast<int>(name_width), name.c_str());
    out << cell;
    for (const Column& c : kTableColumns) {
      const double v = field(fields, c.name);
      std::snprintf(cell, sizeof cell, " %8s", (c.is_percent ? percent(v) : integer(v)).c_str());
      out << cell;
    }
    out << '\n';
  }
  out << '\n';
}

}  // namespace

std::string format_table(const EvaluationResult& result, const ReportInfo& info) {
  std::ostringstream out;
  out << "usvt-eval: tracker " << info.tracker_name << ", " << result.sequences.size()
      << " sequence(s), classes " << info.class_mode << ", preprocessing "
      << (info.preprocessing ? "on" : "off")
      << " (scores in %, HOTA family averaged over alpha 0.05..0.95)\n\n";
  for (const ClassResult& cr : result.classes) {
    std::vector<std::pair<std::string, const MetricSet*>> rows;
    for (std::size_t s = 0; s < result.sequences.size(); ++s)
      rows.emplace_back(result.sequences[s], &cr.per_sequence[s]);
    rows.emplace_back("COMBINED_SEQ", &cr.combined);
    table_block(out, "class " + cr.name, rows);
  }
  if (result.has_class_combinations) {
    std::vector<std::pair<std::string, const MetricSet*>> rows;
    for (const ClassResult& cr : result.classes)
      rows.emplace_back(cr.name, &cr.combined);
    rows.emplace_back("cls_comb_cls_av", &result.class_averaged);
    rows.emplace_back("cls_comb_det_av", &result.detection_averaged);
    table_block(out, "classes combined (all sequences)", rows);
  }
  return out.str();
}

std::string format_json(const EvaluationResult& result, const ReportInfo& info) {
  std::ostringstream out;
  out << "{\n  \"tool\": \"usvt-eval\",\n  \"tracker\": " << quoted(info.tracker_name)
      << ",\n  \"class_mode\": " << quoted(info.class_mode)
      << ",\n  \"preprocessing\": " << (info.preprocessing ? "true" : "false") << ",\n  \"sequences\": [";
  for (std::size_t s = 0; s < result.sequences.size(); ++s)
    out << (s ? ", " : "") << quoted(result.sequences[s]);
  out << "],\n  \"classes\": {\n";
  for (std::size_t c = 0; c < result.classes.size(); ++c) {
    const ClassResult& cr = result.classes[c];
    out << "    " << quoted(cr.name) << ": {\n";
    for (std::size_t s = 0; s < result.sequences.size(); ++s) {
      out << "      " << quoted(result.sequences[s]) << ": ";
      json_metrics(out, cr.per_sequence[s], "      ");
      out << ",\n";
    }
    out << "      \"COMBINED_SEQ\": ";
    json_metrics(out, cr.combined, "      ");
    out << "\n    }" << (c + 1 < result.classes.size() ? "," : "") << "\n";
  }
  out << "  }";
  if (result.has_class_combinations) {
    out << ",\n  \"cls_comb_cls_av\": ";
    json_metrics(out, result.class_averaged, "  ");
    out << ",\n  \"cls_comb_det_av\": ";
    json_metrics(out, result.detection_averaged, "  ");
  }
  out << "\n}\n";
  return out.str();
}

std::string format_csv(const EvaluationResult& result) {
  std::ostringstream out;
  const MetricSet empty;
  out << "class,sequence";
  for (const NamedValue& f : summary_fields(empty))
    out << ',' << f.name;
  out << '\n';
  auto row = [&](const std::string& cls, const std::string& seq, const MetricSet& m) {
    out << cls << ',' << seq;
    for (const NamedValue& f : summary_fields(m))
      out << ',' << number(f.value);
    out << '\n';
  };
  for (const ClassResult& cr : result.classes) {
    for (std::size_t s = 0; s < result.sequences.size(); ++s)
      row(cr.name, result.sequences[s], cr.per_sequence[s]);
    row(cr.name, "COMBINED_SEQ", cr.combined);
  }
  if (result.has_class_combinations) {
    row("cls_comb_cls_av", "COMBINED_SEQ", result.class_averaged);
    row("cls_comb_det_av", "COMBINED_SEQ", result.detection_averaged);
  }
  return out.str();
}

Status write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return error(StatusCode::kIoError, "cannot write " + path);
  out << text;
  out.close();
  if (!out) return error(StatusCode::kIoError, "cannot write " + path);
  return Status::ok();
}

}  // namespace usvt::eval
