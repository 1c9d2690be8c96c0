#pragma once
// MOT-challenge text rows, comma separated, one object per line:
//   gt.txt      frame,id,bb_left,bb_top,bb_width,bb_height,active,class_id,visibility
//   det.txt     frame,-1,bb_left,bb_top,bb_width,bb_height,conf,x,y,z[,class_id]
//   results     frame,id,bb_left,bb_top,bb_width,bb_height,score,class_id,-1,-1
// Readers tolerate extra trailing fields, spaces around fields, CRLF, blank lines and '#' comment lines.
// Missing trailing fields take the defaults below (gt: at least 6 fields, det and results: at least 7).
// Integer fields (frame, id, active, class) also accept integral decimals ("1.000000", "1e0"; the rule of
// usvt/dataset/fields.hpp). A row with too few fields, a non-numeric or non-finite field, a non-integral or
// out-of-range integer field (frame 1..2^31-1), or a class id not valid in the numbering is skipped and
// reported ("file:line: column: what", e.g. "gt.txt:3: frame (column 1): '1.5' is not an integer"). An empty
// file is valid and yields no rows.
// det.txt class: an optional 11th field after the MOT columns, in the README's one-based numbering (-1 or
// absent: no class), so that MOT tools reading the first 7 or 10 columns are not affected. It is written only
// when some row has a class.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/types/geometry.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::dataset {

struct GtRow {
  std::uint32_t frame = 0;  // 1-based
  int id = 0;
  BoxTlwh box;
  bool active = true;       // "active"/"consider" flag: 0 rows are ignored by evaluation
  int class_id = -1;        // 0-based internal class, -1 none
  double visibility = 1.0;  // 0..1
};

struct DetRow {
  std::uint32_t frame = 0;
  BoxTlwh box;
  double confidence = 1.0;
  double x = -1.0, y = -1.0, z = -1.0;  // world coordinates, -1 when unknown
  int class_id = -1;                    // 0-based internal class, -1 none (11th field, one-based in the file)
};

struct TrackRow {
  std::uint32_t frame = 0;
  int id = 0;
  BoxTlwh box;
  double score = 1.0;
  int class_id = -1;  // 0-based internal class, -1 none
};

// The results row of a tracker output in `frame`.
inline TrackRow track_row(std::uint32_t frame, const TrackOutput& track) {
  TrackRow row;
  row.frame = frame;
  row.id = static_cast<int>(track.id);
  row.box = track.box;
  row.score = track.score;
  row.class_id = track.class_id;
  return row;
}

template <typename Row>
struct MotFile {
  std::vector<Row> rows;
  ClassNumbering numbering = ClassNumbering::kOneBased;  // numbering used to read class ids (kAuto resolved)
};

// `source` names the text in messages. `report` may be null: skipped rows are then logged as warnings.
Expected<MotFile<GtRow>> parse_gt(std::string_view text, const std::string& source,
                                  ClassNumbering numbering = ClassNumbering::kAuto,
                                  ParseReport* report = nullptr);
Expected<MotFile<DetRow>> parse_det(std::string_view text, const std::string& source,
                                    ParseReport* report = nullptr);
Expected<MotFile<TrackRow>> parse_tracks(std::string_view text, const std::string& source,
                                         ClassNumbering numbering = ClassNumbering::kAuto,
                                         ParseReport* report = nullptr);

// kNotFound naming the path when the file cannot be opened.
Expected<MotFile<GtRow>> read_gt(const std::string& path, ClassNumbering numbering = ClassNumbering::kAuto,
                                 ParseReport* report = nullptr);
Expected<MotFile<DetRow>> read_det(const std::string& path, ParseReport* report = nullptr);
Expected<MotFile<TrackRow>> read_tracks(const std::string& path,
                                        ClassNumbering numbering = ClassNumbering::kAuto,
                                        ParseReport* report = nullptr);

// Writers emit the shortest decimal text that reads back to the same double. `numbering` must not be kAuto
// (treated as kOneBased). Parent directories must exist (kIoError otherwise).
std::string format_gt(const std::vector<GtRow>& rows, ClassNumbering numbering = ClassNumbering::kOneBased);
std::string format_det(const std::vector<DetRow>& rows);
std::string format_tracks(const std::vector<TrackRow>& rows,
                          ClassNumbering numbering = ClassNumbering::kOneBased);
Status write_gt(const std::string& path, const std::vector<GtRow>& rows,
                ClassNumbering numbering = ClassNumbering::kOneBased);
Status write_det(const std::string& path, const std::vector<DetRow>& rows);
Status write_tracks(const std::string& path, const std::vector<TrackRow>& rows,
                    ClassNumbering numbering = ClassNumbering::kOneBased);

}  // namespace usvt::dataset
