#pragma once
// Helpers shared by the dataset tests: a fresh scratch directory per test case.

#include <filesystem>
#include <string>

namespace usvt::dataset::testing {

// An empty directory under the build tree, named after `name`, removed first if it exists.
inline std::string scratch_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(USVT_BINARY_DIR) / "test-scratch" / "dataset" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace usvt::dataset::testing
