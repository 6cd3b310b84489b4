// libFuzzer target: the policy checkpoint reader on arbitrary file bytes (seeded with
// real checkpoints). A checkpoint or a CheckpointError/exception, never a crash.

#include <cstddef>
#include <cstdint>
#include <exception>

#include "model/checkpoint.h"
#include "tests/fuzz/fuzz_file_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sgad::fuzz::AsFile(data, size, "checkpoint");
  try {
    (void)sgad::LoadCheckpoint(path, sgad::fuzz::kReaderLimits);
  } catch (const std::exception&) {
    // refused with a message: fine
  }
  return 0;
}
