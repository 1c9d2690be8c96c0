#pragma once
#include <memory>

#include "backend.hpp"
#include "usvt/detect/config.hpp"

namespace usvt::detect {

// Public detections: every det.txt row of a frame is published for that frame, none for others.
Expected<std::unique_ptr<DetectorBackend>> make_file_backend(const FileConfig& config);

}  // namespace usvt::detect
