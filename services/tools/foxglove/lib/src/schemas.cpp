#include "usvt/foxglove/schemas.hpp"

#include <map>
#include <string>

namespace usvt::foxglove {

namespace {

// Shared definitions. The tables below name them as {"$ref":"#/$defs/<name>"}, and schema() writes each one
// out in place: Foxglove's own JSON Schemas spell every field's type out, and readers that walk a schema
// field by field (Foxglove Studio's among them) do not follow references, so a field with a "$ref" but no
// "type" makes them refuse the whole channel.
const std::map<std::string, std::string>& definitions() {
  static const std::map<std::string, std::string> all = {
      {"Time", R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},)"
               R"("nsec":{"type":"integer","minimum":0,"maximum":999999999}}})"},
      {"Color", R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},)"
                R"("b":{"type":"number"},"a":{"type":"number"}}})"},
      {"Point2", R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"}}})"},
      {"Vector3", R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},)"
                  R"("z":{"type":"number"}}})"},
      {"Quaternion", R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},)"
                     R"("z":{"type":"number"},"w":{"type":"number"}}})"},
      {"Pose", R"({"type":"object","properties":{"position":{"$ref":"#/$defs/Vector3"},)"
               R"("orientation":{"$ref":"#/$defs/Quaternion"}}})"},
  };
  return all;
}

// `text` with every {"$ref":"#/$defs/<name>"} replaced by the definition (definitions may refer to others).
std::string inline_definitions(std::string text) {
  static const std::string open = R"({"$ref":"#/$defs/)";
  for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at)) {
    const std::size_t name_end = text.find('"', at + open.size());
    const std::string name = text.substr(at + open.size(), name_end - at - open.size());
    text.replace(at, name_end + 2 - at, definitions().at(name));  // the reference ends with "}
  }
  return text;
}

std::string schema(const std::string& name, const std::string& properties) {
  return "{\"title\":\"" + name + "\",\"type\":\"object\",\"properties\":{" + inline_definitions(properties) +
         "}}";
}

const std::map<std::string, std::string>& schemas() {
  static const std::map<std::string, std::string> all = {
      {"foxglove.CompressedImage",
       schema("foxglove.CompressedImage",
              R"("timestamp":{"$ref":"#/$defs/Time"},"frame_id":{"type":"string"},)"
              R"("data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string"})")},
      {"foxglove.RawImage",
       schema("foxglove.RawImage",
              R"("timestamp":{"$ref":"#/$defs/Time"},"frame_id":{"type":"string"},)"
              R"("width":{"type":"integer","minimum":0},"height":{"type":"integer","minimum":0},)"
              R"("encoding":{"type":"string"},"step":{"type":"integer","minimum":0},)"
              R"("data":{"type":"string","contentEncoding":"base64"})")},
      {"foxglove.ImageAnnotations",
       schema(
           "foxglove.ImageAnnotations",
           R"("circles":{"type":"array","items":{"type":"object","properties":{)"
           R"("timestamp":{"$ref":"#/$defs/Time"},"position":{"$ref":"#/$defs/Point2"},)"
           R"("diameter":{"type":"number"},"thickness":{"type":"number"},)"
           R"("fill_color":{"$ref":"#/$defs/Color"},"outline_color":{"$ref":"#/$defs/Color"}}}},)"
           R"("points":{"type":"array","items":{"type":"object","properties":{)"
           R"("timestamp":{"$ref":"#/$defs/Time"},)"
           R"("type":{"type":"integer","description":"0 UNKNOWN, 1 POINTS, 2 LINE_LOOP, 3 LINE_STRIP, 4 LINE_LIST"},)"
           R"("points":{"type":"array","items":{"$ref":"#/$defs/Point2"}},)"
           R"("outline_color":{"$ref":"#/$defs/Color"},)"
           R"("outline_colors":{"type":"array","items":{"$ref":"#/$defs/Color"}},)"
           R"("fill_color":{"$ref":"#/$defs/Color"},"thickness":{"type":"number"}}}},)"
           R"("texts":{"type":"array","items":{"type":"object","properties":{)"
           R"("timestamp":{"$ref":"#/$defs/Time"},"position":{"$ref":"#/$defs/Point2"},)"
           R"("text":{"type":"string"},"font_size":{"type":"number"},)"
           R"("text_color":{"$ref":"#/$defs/Color"},"background_color":{"$ref":"#/$defs/Color"}}}})")},
      {"foxglove.PointCloud",
       schema("foxglove.PointCloud",
              R"("timestamp":{"$ref":"#/$defs/Time"},"frame_id":{"type":"string"},)"
              R"("pose":{"$ref":"#/$defs/Pose"},"point_stride":{"type":"integer","minimum":0},)"
              R"("fields":{"type":"array","items":{"type":"object","properties":{)"
              R"("name":{"type":"string"},"offset":{"type":"integer","minimum":0},)"
              R"("type":{"type":"integer","description":"NumericType: 1 UINT8 ... 7 FLOAT32, 8 FLOAT64"}}}},)"
              R"("data":{"type":"string","contentEncoding":"base64"})")},
      {"foxglove.SceneUpdate",
       schema(
           "foxglove.SceneUpdate",
           R"("deletions":{"type":"array","items":{"type":"object","properties":{)"
           R"("timestamp":{"$ref":"#/$defs/Time"},)"
           R"("type":{"type":"integer","description":"0 MATCHING_ID, 1 ALL"},"id":{"type":"string"}}}},)"
           R"("entities":{"type":"array","items":{"type":"object","properties":{)"
           R"("timestamp":{"$ref":"#/$defs/Time"},"frame_id":{"type":"string"},"id":{"type":"string"},)"
           R"("lifetime":{"$ref":"#/$defs/Time"},"frame_locked":{"type":"boolean"},)"
           R"("metadata":{"type":"array","items":{"type":"object","properties":{)"
           R"("key":{"type":"string"},"value":{"type":"string"}}}},)"
           R"("cubes":{"type":"array","items":{"type":"object","properties":{)"
           R"("pose":{"$ref":"#/$defs/Pose"},"size":{"$ref":"#/$defs/Vector3"},"color":{"$ref":"#/$defs/Color"}}}},)"
           R"("arrows":{"type":"array","items":{"type":"object","properties":{)"
           R"("pose":{"$ref":"#/$defs/Pose"},"shaft_length":{"type":"number"},"shaft_diameter":{"type":"number"},)"
           R"("head_length":{"type":"number"},"head_diameter":{"type":"number"},"color":{"$ref":"#/$defs/Color"}}}},)"
           R"("texts":{"type":"array","items":{"type":"object","properties":{)"
           R"("pose":{"$ref":"#/$defs/Pose"},"billboard":{"type":"boolean"},"font_size":{"type":"number"},)"
           R"("scale_invariant":{"type":"boolean"},"color":{"$ref":"#/$defs/Color"},"text":{"type":"string"}}}}}}})")},
      {"foxglove.FrameTransform",
       schema("foxglove.FrameTransform",
              R"("timestamp":{"$ref":"#/$defs/Time"},"parent_frame_id":{"type":"string"},)"
              R"("child_frame_id":{"type":"string"},"translation":{"$ref":"#/$defs/Vector3"},)"
              R"("rotation":{"$ref":"#/$defs/Quaternion"})")},
  };
  return all;
}

}  // namespace

std::optional<std::string> json_schema(const std::string& schema_name) {
  const auto it = schemas().find(schema_name);
  if (it == schemas().end()) return std::nullopt;
  return it->second;
}

}  // namespace usvt::foxglove
