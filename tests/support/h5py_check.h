#pragma once

// Reading our HDF5 files back the way other tools do: a Python snippet with h5py and
// numpy, run by the test. Header-only, test code only.

#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace sgad {
namespace testing {

/// True if /usr/bin/python3 imports h5py and numpy.
inline bool HaveH5py() {
  return std::system("/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") == 0;
}

/// What a Python run printed (stdout and stderr) and its exit status.
struct PythonRun {
  int status = -1;     ///< exit status (0: success)
  std::string output;  ///< combined stdout and stderr
};

/// Runs `script` as `python3 <script file> <arg>`: sys.argv[1] is `arg` (a path, quoted
/// for the shell here). The script is written to a temporary file first.
inline PythonRun RunPython(const std::string& script, const std::string& arg) {
  const std::string file =
      std::string(SGAD_BINARY_DIR) + "/h5py_check_" + std::to_string(getpid()) + ".py";
  {
    std::ofstream out(file);
    out << script;
  }
  std::string quoted = "'";
  for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  PythonRun run;
  const std::string cmd = "/usr/bin/python3 " + file + " " + quoted + " 2>&1";
  if (std::FILE* pipe = popen(cmd.c_str(), "r")) {
    std::array<char, 4096> buf;
    size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) run.output.append(buf.data(), n);
    const int status = pclose(pipe);
    run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::remove(file.c_str());
  return run;
}

}  // namespace testing
}  // namespace sgad
