// libFuzzer target: the trainer's dataset loader on arbitrary file bytes (seeded with real
// recordings). Episodes or a DatasetError, never a crash of the caller: the file is
// parsed by libhdf5 in an isolated child, whose crashes come back as errors; what the
// child sends is checked again here.

#include <cstddef>
#include <cstdint>
#include <exception>

#include "tests/fuzz/fuzz_file_support.h"
#include "training/demo_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sgad::fuzz::AsFile(data, size, "dataset");
  try {
    (void)sgad::LoadRobomimicEpisodes(path, {"agent_pos", "keypoint"}, sgad::fuzz::kReaderLimits);
  } catch (const std::exception&) {
    // refused with a message: fine
  }
  return 0;
}
