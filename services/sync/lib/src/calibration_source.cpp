#include "usvt/sync/calibration_source.hpp"

#include <cmath>
#include <system_error>

#include <Eigen/Core>
#include <Eigen/LU>

#include "usvt/dataset/calibration_io.hpp"
#include "usvt/geometry/camera_model.hpp"

namespace usvt::sync {

namespace {

Status invalid(const Calibration& c, const std::string& field, const std::string& why) {
  const std::string source = c.source.empty() ? "<calibration>" : c.source;
  return error(StatusCode::kInvalidArgument, source + ": " + field + ": " + why);
}

template <std::size_t N>
Status all_finite(const Calibration& c, const std::array<double, N>& values, const char* field) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(values[i]))
      return invalid(c, std::string(field) + "[" + std::to_string(i) + "]", "not finite");
  }
  return Status::ok();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Status validate_calibration(const Calibration& c) {
  USVT_RETURN_IF_ERROR(all_finite(c, c.camera_matrix, "camera_matrix"));
  USVT_RETURN_IF_ERROR(all_finite(c, c.distortion, "distortion"));
  USVT_RETURN_IF_ERROR(all_finite(c, c.radar_to_camera, "radar_to_camera"));
  if (c.image_width_px == 0 || c.image_height_px == 0) {
    return invalid(c, "image_width/image_height", "image size unknown (0)");
  }
  const auto& k = c.camera_matrix;
  if (!(k[0] > 0.0) || !(k[4] > 0.0)) return invalid(c, "camera_matrix", "fx and fy must be > 0");
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    return invalid(c, "camera_matrix", "must be upper triangular with last row (0, 0, 1)");
  }
  const auto& t = c.radar_to_camera;
  if (t[12] != 0.0 || t[13] != 0.0 || t[14] != 0.0 || t[15] != 1.0) {
    return invalid(c, "radar_to_camera", "last row must be (0, 0, 0, 1)");
  }
  Eigen::Matrix3d r;
  r << t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10];
  const double orthogonality_error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality_error > 1e-3) {
    return invalid(
        c, "radar_to_camera",
        "rotation part is not orthonormal (max |R^T R - I| = " + std::to_string(orthogonality_error) + ")");
  }
  if (r.determinant() < 0.0) return invalid(c, "radar_to_camera", "rotation part is a reflection (det < 0)");
  auto model = geometry::CameraModel::from_calibration(c);
  if (!model) return invalid(c, "camera model", model.status().message());
  return Status::ok();
}

CalibrationFile::CalibrationFile(std::string path, Options options)
    : path_(std::move(path)), options_(options) {}

std::optional<CalibrationFile::FileStamp> CalibrationFile::stamp() const {
  std::error_code ec;
  FileStamp s;
  s.mtime = std::filesystem::last_write_time(path_, ec);
  if (ec) return std::nullopt;
  s.size = std::filesystem::file_size(path_, ec);
  if (ec) return std::nullopt;
  return s;
}

Expected<Calibration> CalibrationFile::load() {
  const std::optional<FileStamp> before = stamp();
  if (!before) return error(StatusCode::kNotFound, path_ + ": calibration file not found");
  Expected<Calibration> calib = Status(StatusCode::kInternal, "unset");
  if (ends_with(path_, ".yaml") || ends_with(path_, ".yml")) {
    calib = dataset::read_calibration_yaml(path_);
  } else if (ends_with(path_, ".txt")) {
    calib = dataset::read_calibration_txt(path_);
  } else {
    return error(StatusCode::kInvalidArgument,
                 path_ + ": unknown calibration format (expected .yaml, .yml or .txt)");
  }
  // The stamp is taken before reading: a write during the read shows up as a change next time.
  loaded_stamp_ = before;
  if (!calib) return calib.status();
  if (calib->image_width_px == 0 && calib->image_height_px == 0) {
    calib->image_width_px = options_.image_width_px;
    calib->image_height_px = options_.image_height_px;
  }
  if (calib->source.empty()) calib->source = path_;
  USVT_RETURN_IF_ERROR(validate_calibration(*calib));
  return calib;
}

Expected<std::optional<Calibration>> CalibrationFile::reload_if_changed() {
  const std::optional<FileStamp> now = stamp();
  if (now && loaded_stamp_ && *now == *loaded_stamp_) return std::optional<Calibration>{};
  if (!now && !loaded_stamp_) return std::optional<Calibration>{};  // still missing: reported by load()
  Expected<Calibration> calib = load();
  if (!calib) return calib.status();
  return std::optional<Calibration>{std::move(*calib)};
}

}  // namespace usvt::sync
