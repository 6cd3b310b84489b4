#pragma once

// Capturing what code writes to stderr (e.g. a library's error stack). Header-only, test
// code only.

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace sgad::testing {

/// Runs `f` with file descriptor 2 redirected to the scratch file `file` and returns what
/// was written there (the file is removed). Not thread-safe: stderr is process-wide.
template <typename F>
std::string CaptureStderr(const std::string& file, F&& f) {
  std::fflush(stderr);
  const int saved = dup(2);
  const int fd = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  dup2(fd, 2);
  close(fd);
  f();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(file.c_str());
  return text.str();
}

}  // namespace sgad::testing
