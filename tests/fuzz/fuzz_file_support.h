#pragma once

// Fuzz-target helper: the input bytes as a file, for readers that take a path. One file
// per process (the fuzzer runs inputs one at a time). Test code only.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "common/isolate/isolate.h"

namespace sgad::fuzz {

/// The isolated readers' bounds under fuzzing: a child still busy after 5 s is stopped
/// and refused (an error, the property under test), well inside libFuzzer's -timeout.
inline const IsolationLimits kReaderLimits = [] {
  IsolationLimits l;
  l.timeout_s = 5.0;
  return l;
}();

/// Writes `data` to a per-process file under /dev/shm (or /tmp) and returns its path.
inline std::string AsFile(const uint8_t* data, size_t size, const char* name) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/sgad_fuzz_" + name + "_" + std::to_string(getpid()) + ".h5";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace sgad::fuzz
