#include "file_backend.hpp"

#include <fstream>
#include <map>
#include <sstream>

#include "usvt/common/log.hpp"
#include "usvt/dataset/mot.hpp"

namespace usvt::detect {

namespace {

class FileBackend final : public DetectorBackend {
 public:
  FileBackend(const FileConfig& config, std::map<std::uint32_t, std::vector<Detection>> by_frame,
              std::size_t rows, std::size_t skipped)
      : config_(config), by_frame_(std::move(by_frame)), rows_(rows), skipped_(skipped) {}

  [[nodiscard]] int decode_reduction(int /*full_width*/, int /*full_height*/) const override { return 0; }

  [[nodiscard]] Expected<std::vector<Detection>> run(const CameraFrame& frame,
                                                     const DecodedImage& /*image*/) override {
    const auto it = by_frame_.find(frame.frame);
    if (it == by_frame_.end()) return std::vector<Detection>{};
    return it->second;
  }

  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "file backend: '" << config_.det_path << "', " << rows_ << " rows over " << by_frame_.size()
        << " frames (" << skipped_ << " malformed rows skipped), class " << config_.class_id
        << " for rows without a class field";
    return out.str();
  }

 private:
  FileConfig config_;
  std::map<std::uint32_t, std::vector<Detection>> by_frame_;
  std::size_t rows_ = 0;
  std::size_t skipped_ = 0;
};

}  // namespace

Expected<std::unique_ptr<DetectorBackend>> make_file_backend(const FileConfig& config) {
  if (!std::ifstream(config.det_path).good()) {
    return Status(StatusCode::kNotFound, "det file '" + config.det_path + "': not found or unreadable");
  }
  dataset::ParseReport report;
  auto det = dataset::read_det(config.det_path, &report);
  if (!det) return det.status();
  std::map<std::uint32_t, std::vector<Detection>> by_frame;
  for (const auto& row : det->rows) {
    // The row's class (det.txt 11th field) when it has one, else the configured class.
    by_frame[row.frame].push_back(
        Detection{row.box, row.class_id >= 0 ? row.class_id : config.class_id, row.confidence});
  }
  auto backend =
      std::make_unique<FileBackend>(config, std::move(by_frame), det->rows.size(), report.bad_rows());
  if (report.bad_rows() > 0) usvt::log::get().warn("det file '{}': {}", config.det_path, report.summary());
  usvt::log::get().info("{}", backend->describe());
  return std::unique_ptr<DetectorBackend>(std::move(backend));
}

}  // namespace usvt::detect
