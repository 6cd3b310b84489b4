// libFuzzer target: the robomimic dataset readers (the trainer's loader and the reader)
// on arbitrary file bytes (seeded with real recordings). Data or an exception, never a
// crash.

#include <cstddef>
#include <cstdint>
#include <exception>

#include "common/robomimic/robomimic.h"
#include "tests/fuzz/fuzz_file_support.h"
#include "training/demo_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sgad::fuzz::AsFile(data, size, "dataset");
  try {
    sgad::RobomimicReader reader(path);
    for (const std::string& demo : reader.DemoNames()) (void)reader.ReadEpisode(demo);
  } catch (const std::exception&) {
  }
  try {
    (void)sgad::LoadRobomimicEpisodes(path, {});
  } catch (const std::exception&) {
  }
  return 0;
}
