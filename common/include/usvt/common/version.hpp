#pragma once
// The project version: CMake's project(VERSION ...), the same one the recorder stamps into MCAP metadata as
// usvt_version.

namespace usvt {

[[nodiscard]] const char* version();

}  // namespace usvt
