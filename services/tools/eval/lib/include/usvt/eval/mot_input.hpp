#pragma once
// MOT-challenge input for evaluation, read the way TrackEval's MotChallenge2DBox reads it.
//
//   gt.txt:       frame,id,bb_left,bb_top,bb_width,bb_height,zero_marked,class,visibility   (>= 8 fields)
//   tracker.txt:  frame,id,bb_left,bb_top,bb_width,bb_height,conf[,class,...]             (>= 6 fields)
// Lines, fields and numbers are read by usvt::dataset's MOT row reader (usvt/dataset/mot_rows.hpp), the one
// every tool uses: fields separated by commas (a line without a comma: by white space), spaces around fields,
// CRLF, blank lines, '#' comment lines and trailing separators ignored; the frame (1..seqLength), id,
// zero_marked flag and class are integers, also written as integral decimals ("1.000000", "1e0", as BoxMOT
// writes them; TrackEval reads the frame as int(float(text))), and a non-integral value ("1.5") is refused,
// not truncated. This reader adds TrackEval's policy: the minimum fields, class 1 for tracker rows without a
// class, the frame range, ids, and that any problem fails the whole file with a kParseError "file:line: what"
// naming the column: malformed or non-finite fields, too few fields, frames outside 1..seqLength, negative
// ids, an id given twice in one frame.

#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/geometry.hpp"

namespace usvt::eval {

// The rows of one frame, in file order.
struct MotFrame {
  std::vector<int> ids;
  std::vector<int> classes;  // class column; tracker files without one get 1 (as TrackEval)
  std::vector<BoxTlwh> boxes;
  std::vector<int> zero_marked;     // gt: the "active" column as an integer; tracker: unused
  std::vector<double> confidences;  // tracker: column 7
  std::vector<int> lines;           // 1-based line of each row, for messages
};

struct MotFile {
  std::string source;
  std::vector<MotFrame> frames;  // frames[t] holds frame t+1; size = seqLength
  std::size_t rows = 0;
  bool has_class_column = false;  // every row had at least 8 fields
};

// kDetection: like kTracker, but ids (usually -1) are neither checked nor used.
enum class MotFileKind { kGroundTruth, kTracker, kDetection };

[[nodiscard]] Expected<MotFile> parse_mot_file(std::string_view text, const std::string& source,
                                               int seq_length, MotFileKind kind);
// kNotFound naming the path when it cannot be opened.
[[nodiscard]] Expected<MotFile> read_mot_file(const std::string& path, int seq_length, MotFileKind kind);

// seqLength from the [Sequence] section of a seqinfo.ini. Keys match as usvt::dataset matches them (case,
// spaces, '_' and '-' ignored: "seq length", "SeqLength"); '=' or ':' separates. Without the key, the message
// lists the keys that the section has.
[[nodiscard]] Expected<int> parse_seq_length(std::string_view text, const std::string& source);
[[nodiscard]] Expected<int> read_seq_length(const std::string& path);

// One sequence to evaluate.
struct SequenceInput {
  std::string name;
  int num_frames = 0;
  MotFile gt;
  MotFile tracker;
};

// Where the files of one sequence are.
struct SequencePaths {
  std::string name;
  std::string seqinfo;
  std::string gt;
  std::string tracker;
};

// Finds the sequences under `gt_root`, sorted by name (TrackEval evaluates them in sorted order). Accepted
// layouts:
//   <gt_root>/<seq>/{seqinfo.ini,gt/gt.txt}                       (MOT challenge)
//   <gt_root>/images/<split>/<seq>/{seqinfo.ini,gt/gt.txt}        (USVTrack dataset root)
// Tracker results are <tracker_dir>/<seq>.txt, or <tracker_dir>/data/<seq>.txt (TrackEval's sub-folder).
// `only` (if non-empty) restricts to the named sequences. kNotFound naming what is missing.
[[nodiscard]] Expected<std::vector<SequencePaths>> discover_sequences(
    const std::string& gt_root, const std::string& tracker_dir, const std::string& split = "test",
    const std::vector<std::string>& only = {});

// Reads seqinfo, gt and result files of each sequence; results are read as `results_kind`
// (kTracker/kDetection).
[[nodiscard]] Expected<std::vector<SequenceInput>> load_sequences(
    const std::vector<SequencePaths>& paths, MotFileKind results_kind = MotFileKind::kTracker);

}  // namespace usvt::eval
