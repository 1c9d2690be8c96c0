#include "usvt/viz/radar_uv.hpp"

namespace usvt::viz {

void UvFill::add(const UvFill& other) {
  from_file += other.from_file;
  projected += other.projected;
  behind_camera += other.behind_camera;
  outside_image += other.outside_image;
  no_calibration += other.no_calibration;
  if (calibration_problem.empty()) calibration_problem = other.calibration_problem;
}

std::string UvFill::summary() const {
  const std::size_t total = from_file + projected + behind_camera + outside_image + no_calibration;
  std::string out = std::to_string(total) + " radar points";
  std::string sep = ": ";
  const auto part = [&](std::size_t n, const std::string& what) {
    if (n == 0) return;
    out += sep + std::to_string(n) + " " + what;
    sep = ", ";
  };
  part(from_file, "with the CSV's u,v");
  part(projected, "projected with the calibration");
  part(behind_camera, "behind the camera");
  part(outside_image, "outside the image");
  part(no_calibration, "skipped (no calibration: " + calibration_problem + ")");
  return out;
}

UvFill fill_missing_uv(std::vector<RadarPoint>& points, const geometry::CameraModel* camera,
                       const std::string& calibration_problem) {
  UvFill fill;
  std::vector<RadarPoint> missing;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if ((points[i].flags & kPointHasUv) != 0) {
      ++fill.from_file;
      continue;
    }
    missing.push_back(points[i]);
    where.push_back(i);
  }
  if (missing.empty()) return fill;
  if (camera == nullptr) {
    fill.no_calibration = missing.size();
    fill.calibration_problem = calibration_problem.empty() ? "none given" : calibration_problem;
    return fill;
  }
  camera->project_points(missing);
  for (std::size_t k = 0; k < missing.size(); ++k) {
    const RadarPoint& p = missing[k];
    if ((p.flags & kPointBehindCamera) != 0) {
      ++fill.behind_camera;
    } else if ((p.flags & kPointOutsideImage) != 0) {
      ++fill.outside_image;
    } else {
      ++fill.projected;
    }
    points[where[k]] = p;
  }
  return fill;
}

Expected<geometry::CameraModel> sequence_camera(const dataset::SequencePaths& paths,
                                                const dataset::SeqInfo& info, std::uint32_t frame) {
  auto calib = dataset::load_calibration(paths, info, frame);
  if (!calib) return calib.status();
  return geometry::CameraModel::from_calibration(*calib);
}

}  // namespace usvt::viz
