#pragma once

// Scratch file paths for tests. Header-only, test code only.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace sgad::testing {

/// `name` inside the scratch folder <temp>/<prefix>_<pid> (created if missing), so that
/// concurrently running test processes never share a file. Thread-safe.
inline std::filesystem::path TestTempPath(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace sgad::testing
