#pragma once

// An untrained PushT-sized policy checkpoint (O=20, A=2, one 32-wide block, DDIM 10):
// fast to sample, and enough to exercise the processes and the pipeline. Test code only.

#include <string>

namespace sgad {
namespace testing {

/// Writes the tiny checkpoint to /tmp/<stem>_<pid>.h5 and returns its path (the pid keeps
/// test processes that ctest runs in parallel apart). Not thread-safe (HDF5).
std::string WriteTinyCheckpoint(const std::string& stem);

}  // namespace testing
}  // namespace sgad
