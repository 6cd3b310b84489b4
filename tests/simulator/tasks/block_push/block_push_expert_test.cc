#include "simulator/tasks/block_push/block_push_expert.h"

#include <map>

#include <catch2/catch.hpp>

#include "tests/simulator/mujoco_test_support.h"

namespace sgad {
namespace {

TEST_CASE_METHOD(MujocoWarningFixture, "BlockPush expert pushes both blocks in either order",
                 "[block_push][expert]") {
  BlockPush task;
  BlockPushExpert expert(task, ExpertConfig{});
  std::map<std::string, int> modes;
  int p2 = 0;
  for (int i = 0; i < 12; ++i) {
    const bool success = RunExpertEpisode(task, expert, 500 + i, 600 + i);
    p2 += success ? 1 : 0;
    ++modes[expert.Mode()];
    if (success) {  // each block in the target on its own side
      for (int b = 0; b < 2; ++b) {
        CHECK((task.BlockPose(b).head<2>() - task.TargetPosition(b)).norm() < kBlockPushTolerance);
      }
    }
  }
  CHECK(p2 >= 11);
  CHECK(modes["block_first"] >= 2);
  CHECK(modes["block2_first"] >= 2);
}

}  // namespace
}  // namespace sgad
