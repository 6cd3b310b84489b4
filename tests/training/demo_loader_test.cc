// The dataset loader: a real recording read through the isolated child equals the
// in-process read bit for bit; damaged files are refused with the file named.

#include "training/demo_loader.h"

#include <string>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"

namespace sgad {
namespace {

const std::string kRecording = std::string(SGAD_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_dataset/rec_session.hdf5";

TEST_CASE("a recording comes back through the isolated reader exactly as read in-process") {
  const EpisodeDataset data = LoadRobomimicEpisodes(kRecording, {"agent_pos", "keypoint"});
  const RobomimicReader reader(kRecording);
  const std::vector<std::string> demos = reader.DemoNames();
  REQUIRE(data.episodes.size() == demos.size());
  REQUIRE(!demos.empty());
  // The keys' widths come back in the order asked for.
  CHECK(data.obs_key_dims ==
        std::vector<int>{static_cast<int>(reader.ReadEpisode(demos[0]).obs.at("agent_pos").cols()),
                         static_cast<int>(reader.ReadEpisode(demos[0]).obs.at("keypoint").cols())});
  for (size_t i = 0; i < demos.size(); ++i) {
    const RobomimicEpisode ep = reader.ReadEpisode(demos[i]);
    const Episode& e = data.episodes[i];
    CHECK(e.name == demos[i]);
    const RowMatrix& pos = ep.obs.at("agent_pos");
    const RowMatrix& kp = ep.obs.at("keypoint");
    REQUIRE(e.obs.rows() == pos.cols() + kp.cols());
    REQUIRE(e.obs.cols() == pos.rows());
    CHECK(e.obs.topRows(pos.cols()) == pos.transpose());
    CHECK(e.obs.bottomRows(kp.cols()) == kp.transpose());
    CHECK(e.actions == ep.actions.transpose());
  }
}

TEST_CASE("the loader's messages name the file and what is missing") {
  CHECK_THROWS_WITH(LoadRobomimicEpisodes(kRecording, {"agent_pos", "velocity"}),
                    Catch::Contains("has no obs/velocity (it has: agent_pos, keypoint)"));
  CHECK_THROWS_AS(LoadRobomimicEpisodes(kRecording + ".absent", {"agent_pos"}), DatasetError);
}

// A fuzzed recording (one attribute message of data/demo_0 overwritten) on which libhdf5
// 1.10.8 dereferences a null pointer while it lists the group's attributes: the child
// crashes, the caller gets an error.
TEST_CASE("a recording that crashes libhdf5 is refused and the caller goes on") {
  const std::string crash = std::string(SGAD_SOURCE_DIR) + "/tests/training/data/fuzz_crash_attribute_table.hdf5";
  CHECK_THROWS_WITH(LoadRobomimicEpisodes(crash, {"agent_pos", "keypoint"}),
                    Catch::Contains("fuzz_crash_attribute_table.hdf5': the reader crashed") &&
                        Catch::Contains("the file is damaged"));
  CHECK(LoadRobomimicEpisodes(kRecording, {"agent_pos", "keypoint"}).episodes.size() > 0);
}

// A fuzzed recording on which libhdf5 1.10.8 spends minutes reading one variable-length
// string attribute from the global heap: the child is stopped at the time limit.
TEST_CASE("a recording that keeps libhdf5 busy is stopped at the time limit") {
  const std::string hang = std::string(SGAD_SOURCE_DIR) + "/tests/training/data/fuzz_hang_vlen_attribute.hdf5";
  IsolationLimits limits;
  limits.timeout_s = 2.0;
  try {
    (void)LoadRobomimicEpisodes(hang, {"agent_pos", "keypoint"}, limits);
    FAIL("the damaged recording loaded");
  } catch (const DatasetError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Catch::Contains("fuzz_hang_vlen_attribute.hdf5': ") && Catch::Contains("took longer than 2 s"));
  }
}

}  // namespace
}  // namespace sgad
