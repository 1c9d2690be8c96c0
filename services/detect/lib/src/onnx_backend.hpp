#pragma once
#include <memory>

#include "backend.hpp"
#include "usvt/detect/config.hpp"

namespace usvt::detect {

// Loads the model and runs one probe forward pass to learn and check the output shape.
Expected<std::unique_ptr<DetectorBackend>> make_onnx_backend(const OnnxConfig& config,
                                                             double score_threshold);

}  // namespace usvt::detect
