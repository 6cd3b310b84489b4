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
    p2 += RunExpertEpisode(task, expert, 500 + i, 600 + i) ? 1 : 0;
    ++modes[expert.Mode()];
  }
  CHECK(p2 >= 11);
  CHECK(modes["block_first"] >= 2);
  CHECK(modes["block2_first"] >= 2);
}

}  // namespace
}  // namespace sgad
