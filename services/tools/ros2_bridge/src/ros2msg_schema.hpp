#pragma once
// ROS 2 message definitions as MCAP's "ros2msg" schema encoding stores them: the type's .msg text, then every
// type it uses after a line of 80 '=' and "MSG: pkg/Name". The .msg texts are those of deploy/ros2 (the
// published definitions of std_msgs, builtin_interfaces, geometry_msgs, vision_msgs, and usvt_msgs), embedded
// at build time.

#include <string>

#include "usvt/common/status.hpp"

namespace usvt::ros2_bridge {

// `type` as "vision_msgs/msg/Detection2DArray" or "vision_msgs/Detection2DArray". kNotFound naming the type
// (or a type it uses) when no definition is embedded.
[[nodiscard]] Expected<std::string> ros2msg_schema(const std::string& type);

}  // namespace usvt::ros2_bridge
