#pragma once
// JSON Schemas of the Foxglove well-known message schemas usvt writes (schema encoding "jsonschema", message
// encoding "json"): the fields usvt fills in, typed as Foxglove documents them; bytes are base64 strings.

#include <optional>
#include <string>

namespace usvt::foxglove {

// The JSON Schema text of "foxglove.CompressedImage", "foxglove.RawImage", "foxglove.ImageAnnotations",
// "foxglove.PointCloud", "foxglove.SceneUpdate" or "foxglove.FrameTransform"; nullopt for other names.
[[nodiscard]] std::optional<std::string> json_schema(const std::string& schema_name);

}  // namespace usvt::foxglove
