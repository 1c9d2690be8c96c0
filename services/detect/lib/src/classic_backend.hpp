#pragma once
#include <memory>

#include "backend.hpp"
#include "usvt/detect/config.hpp"

namespace usvt::detect {

// Model-free water-scene detector (method in docs/detect.md).
Expected<std::unique_ptr<DetectorBackend>> make_classic_backend(const ClassicConfig& config);

}  // namespace usvt::detect
