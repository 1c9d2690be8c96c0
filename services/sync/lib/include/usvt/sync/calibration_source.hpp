#pragma once
// Calibration checks and a file loader that notices when the file changes (the process reloads on SIGHUP or
// when reload_if_changed() reports a new calibration). There is no fallback: a missing or bad file is an
// error naming the file and the field, never an identity matrix.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"

namespace usvt::sync {

// Every number finite; image size > 0; K upper triangular with fx, fy > 0 and last row (0, 0, 1); the
// extrinsic's last row (0, 0, 0, 1) and its 3x3 a rotation (orthonormal within 1e-3, determinant +1).
// kInvalidArgument "<source>: <field>: <why>".
[[nodiscard]] Status validate_calibration(const Calibration& calib);

class CalibrationFile {
 public:
  struct Options {
    // Used when the file has no image size (the WaterScenes text form); 0 = none given.
    std::uint32_t image_width_px = 0;
    std::uint32_t image_height_px = 0;
  };

  // `path` ends in .yaml/.yml (YAML form) or .txt (WaterScenes text form).
  explicit CalibrationFile(std::string path, Options options);
  explicit CalibrationFile(std::string path) : CalibrationFile(std::move(path), Options{}) {}

  // Reads and validates the file now. kNotFound (missing file), kParseError (malformed; file, line and key
  // named by the reader) or kInvalidArgument (validate_calibration).
  [[nodiscard]] Expected<Calibration> load();
  // An empty optional when the file's modification time and size are unchanged since the last load(); the
  // new calibration when changed and good; an error when changed and bad (the caller keeps the previous one).
  [[nodiscard]] Expected<std::optional<Calibration>> reload_if_changed();
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct FileStamp {
    std::filesystem::file_time_type mtime;
    std::uintmax_t size = 0;
    bool operator==(const FileStamp& o) const { return mtime == o.mtime && size == o.size; }
  };
  [[nodiscard]] std::optional<FileStamp> stamp() const;

  std::string path_;
  Options options_;
  std::optional<FileStamp> loaded_stamp_;
};

}  // namespace usvt::sync
