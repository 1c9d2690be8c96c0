#pragma once
// The USVTrack directory layout (MOT-challenge images plus per-frame radar), with the placements the public
// README leaves open fixed as follows (docs/dataset.md):
//   <root>/images/{train,test}/<seq>/seqinfo.ini
//   <root>/images/{train,test}/<seq>/img1/000001.jpg          (imDir and imExt from seqinfo.ini)
//   <root>/images/{train,test}/<seq>/img1/timestamps.csv      optional: "frame,timestamp_ns" camera stamps
//   <root>/images/{train,test}/<seq>/gt/gt.txt
//   <root>/images/{train,test}/<seq>/det/det.txt
//   <root>/radar/<seq>/000001.csv                             one per camera frame index; frames without
//   radar
//                                                             have no file
//   <root>/gps/<seq>.csv, <root>/imu/<seq>.csv
//   <root>/calib/<seq>.yaml                                   preferred, else
//   <root>/calib/<seq>/000001.txt                             WaterScenes text, one per frame
// Sequence names are unique across the two splits.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::dataset {

enum class Split { kTrain, kTest };
const char* to_string(Split split);  // "train", "test"

// "000042" for 42 (6 digits, more when needed).
std::string frame_file_stem(std::uint32_t frame);

// Every path of one sequence. Pure path arithmetic: nothing here checks that a file exists.
struct SequencePaths {
  std::string root;
  Split split = Split::kTrain;
  std::string name;

  std::string sequence_dir;   // images/<split>/<seq>
  std::string seqinfo;        // .../seqinfo.ini
  std::string image_dir;      // .../img1 (imDir default; see image_dir_for)
  std::string timestamps;     // .../img1/timestamps.csv
  std::string gt;             // .../gt/gt.txt
  std::string det;            // .../det/det.txt
  std::string radar_dir;      // radar/<seq>
  std::string gps;            // gps/<seq>.csv
  std::string imu;            // imu/<seq>.csv
  std::string calib_yaml;     // calib/<seq>.yaml
  std::string calib_txt_dir;  // calib/<seq>

  static SequencePaths make(const std::string& root, Split split, const std::string& name);

  [[nodiscard]] std::string image(std::uint32_t frame, const std::string& im_ext = ".jpg") const;
  [[nodiscard]] std::string image_in(const SeqInfo& info, std::uint32_t frame) const;  // honours imDir, imExt
  [[nodiscard]] std::string radar(std::uint32_t frame) const;
  [[nodiscard]] std::string calib_txt(std::uint32_t frame) const;

  // Creates the directories a writer needs (sequence dir, img1, gt, det, radar, gps, imu, calib). kIoError
  // names the directory that could not be made.
  [[nodiscard]] Status create_directories() const;
};

// A dataset root on disk.
class Dataset {
 public:
  // kNotFound if root/images does not exist. Sequences are the directories of images/train and images/test
  // that contain a seqinfo.ini, sorted by name; the others are listed by missing_seqinfo().
  static Expected<Dataset> open(const std::string& root);

  [[nodiscard]] const std::string& root() const { return root_; }
  [[nodiscard]] const std::vector<SequencePaths>& sequences() const { return sequences_; }
  [[nodiscard]] std::vector<SequencePaths> sequences(Split split) const;
  // kNotFound naming the sequence; when its folder exists without a seqinfo.ini, naming that file.
  [[nodiscard]] Expected<SequencePaths> sequence(const std::string& name) const;
  // The seqinfo.ini paths of the folders of images/train and images/test that lack one (not sequences).
  [[nodiscard]] const std::vector<std::string>& missing_seqinfo() const { return missing_seqinfo_; }

 private:
  std::string root_;
  std::vector<SequencePaths> sequences_;
  std::vector<std::string> missing_seqinfo_;
};

// Frame indices (sorted) that have a radar file radar/<seq>/NNNNNN.csv. Other files are ignored. Empty if the
// directory is missing.
std::vector<std::uint32_t> radar_frames(const SequencePaths& paths);

// Calibration of a sequence: calib/<seq>.yaml if present, else calib/<seq>/NNNNNN.txt of `frame` (or the
// lowest numbered .txt there when that frame has none). Image size is filled from `info` when the file has
// none. kNotFound names the paths tried.
Expected<Calibration> load_calibration(const SequencePaths& paths, const SeqInfo& info,
                                       std::uint32_t frame = 1);

// Camera stamps [ns] for frames 1..info.seq_length (index 0 = frame 1). From img1/timestamps.csv when present
// (rows "frame,timestamp_ns", header optional; frames it lacks are filled from their neighbours at frameRate;
// bad rows reported), else derived: t(frame) = start_ns + round((frame - 1) * 1e9 / frameRate).
Expected<std::vector<std::int64_t>> camera_timestamps(const SequencePaths& paths, const SeqInfo& info,
                                                      std::int64_t start_ns = 0,
                                                      ParseReport* report = nullptr);
std::vector<std::int64_t> derived_timestamps(const SeqInfo& info, std::int64_t start_ns = 0);
// Writes "frame,timestamp_ns" for frames 1..stamps.size().
Status write_camera_timestamps(const std::string& path, const std::vector<std::int64_t>& stamps);

// Whole-file helpers for images and other binary files.
Expected<std::vector<std::uint8_t>> read_file_bytes(const std::string& path);
Status write_file_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes);
// The JPEG (or other imExt) bytes of a frame as a CameraFrame (encoding kJpeg, size from seqinfo, stamp from
// `stamp_ns`).
Expected<CameraFrame> read_camera_frame(const SequencePaths& paths, const SeqInfo& info, std::uint32_t frame,
                                        std::int64_t stamp_ns);
// The same frame without pixels (data empty, nothing read): for consumers that need only the frame index,
// stamp and size, such as the file detector (det.txt boxes per frame).
CameraFrame camera_frame_without_pixels(const SequencePaths& paths, const SeqInfo& info, std::uint32_t frame,
                                        std::int64_t stamp_ns);
// Frame indices (sorted) that have an image NNNNNN<imExt> in imDir; empty if there is none (or no directory).
std::vector<std::uint32_t> image_frames(const SequencePaths& paths, const SeqInfo& info);

}  // namespace usvt::dataset
