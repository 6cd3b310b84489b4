#include "simulator/mujoco_model.h"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include <catch2/catch.hpp>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "tests/simulator/mujoco_test_support.h"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

const char* kFallingBall = R"(
<mujoco model="ball">
  <option timestep="0.002"/>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.5">
      <freejoint/>
      <geom type="sphere" size="0.05" mass="0.1"/>
    </body>
  </worldbody>
</mujoco>)";

TEST_CASE_METHOD(MujocoWarningFixture, "LoadModelFromString compiles inline MJCF", "[mujoco]") {
  MjModelPtr model = LoadModelFromString(kFallingBall, "ball.xml");
  REQUIRE(model);
  CHECK(model->nq == 7);
  CHECK(model->nv == 6);
  MjDataPtr data = MakeData(*model);
  for (int i = 0; i < 1000; ++i) mj_step(model.get(), data.get());
  // After 2 s the ball rests on the plane: its centre sits one radius above it.
  CHECK(data->qpos[2] == Approx(0.05).margin(0.005));
  CheckData(*data);
}

TEST_CASE_METHOD(MujocoWarningFixture, "LoadModelFromString reports compile errors", "[mujoco]") {
  try {
    LoadModelFromString("<mujoco><worldbody><geom type='sphere'/></worldbody>", "broken.xml");
    FAIL("expected a compile error");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("broken.xml"));
  }
  CHECK_THROWS_WITH(LoadModelFromString("<mujoco><worldbody><geom type='nosuch'/></worldbody></mujoco>"),
                    Catch::Contains("failed to compile"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "LoadModelFromStrings resolves includes in memory", "[mujoco]") {
  const std::map<std::string, std::string> files = {
      {"main.xml", "<mujoco><worldbody><include file=\"ball.xml\"/></worldbody></mujoco>"},
      {"ball.xml", "<mujoco><body name=\"ball\"><freejoint/><geom type=\"sphere\" size=\"0.1\"/></body></mujoco>"}};
  MjModelPtr model = LoadModelFromStrings("main.xml", files);
  CHECK(mj_name2id(model.get(), mjOBJ_BODY, "ball") >= 0);
  CHECK_THROWS_WITH(LoadModelFromStrings("other.xml", files), Catch::Contains("other.xml"));
  CHECK_THROWS_WITH(LoadModelFromStrings("main.xml", {{"main.xml", files.at("main.xml")}}),
                    Catch::Contains("failed to compile"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "LoadModelFromFile loads a model from disk", "[mujoco]") {
  MjModelPtr model = LoadModelFromFile(SGAD_SOURCE_DIR "/simulator/tasks/push_t/push_t.xml");
  CHECK(model->nq == 5);
  CHECK_THROWS_WITH(LoadModelFromFile("/nonexistent/model.xml"), Catch::Contains("/nonexistent/model.xml"));
}

TEST_CASE_METHOD(MujocoWarningFixture, "MuJoCo warnings are counted and reported", "[mujoco]") {
  MjModelPtr model = LoadModelFromString(kFallingBall, "ball.xml");
  MjDataPtr data = MakeData(*model);
  CHECK(WarningCount(*data) == 0);
  CHECK_NOTHROW(ThrowOnWarnings(*data, "clean"));
  data->qpos[0] = std::numeric_limits<double>::quiet_NaN();
  mj_step(model.get(), data.get());
  CHECK(WarningCount(*data) > 0);
  CHECK_THROWS_WITH(ThrowOnWarnings(*data, "ctx"), Catch::Contains("ctx") && Catch::Contains("bad qpos"));
  // The fixture's hook saw MuJoCo's message too; consume it, this test provoked it.
  const std::vector<std::string> seen = ExpectWarnings();
  REQUIRE(seen.size() == 1);
  CHECK_THAT(seen[0], Catch::Contains("qpos", Catch::CaseSensitive::No));
}

TEST_CASE("MuJoCo's warnings go to the log, not to stdout or MUJOCO_LOG.TXT", "[mujoco]") {
  // No fixture here: this checks the hook a process gets by default.
  const auto previous_hook = mju_user_warning;
  mju_user_warning = nullptr;
  RouteMujocoWarningsToLog();
  REQUIRE(mju_user_warning != nullptr);

  std::ostringstream captured;
  auto logger = std::make_shared<spdlog::logger>(
      "mujoco_capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(captured));
  const auto previous_logger = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  const std::filesystem::path dir = testing::TestTempPath("mujoco_log", "cwd");
  std::filesystem::create_directories(dir);
  const std::filesystem::path previous_cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);

  MjModelPtr model = LoadModelFromString(kFallingBall, "ball.xml");
  MjDataPtr data = MakeData(*model);
  data->qpos[0] = std::numeric_limits<double>::quiet_NaN();
  mj_step(model.get(), data.get());

  std::filesystem::current_path(previous_cwd);
  spdlog::set_default_logger(previous_logger);
  mju_user_warning = previous_hook;
  CHECK(WarningCount(*data) > 0);
  CHECK_THAT(captured.str(), Catch::Contains("MuJoCo: ") &&
                                 Catch::Contains("qpos", Catch::CaseSensitive::No));
  CHECK_FALSE(std::filesystem::exists(dir / "MUJOCO_LOG.TXT"));
  std::filesystem::remove_all(dir.parent_path());
}

TEST_CASE("RouteMujocoWarningsToLog keeps a hook already installed", "[mujoco]") {
  const auto previous_hook = mju_user_warning;
  static int calls = 0;
  mju_user_warning = [](const char*) { ++calls; };
  const auto installed = mju_user_warning;
  RouteMujocoWarningsToLog();
  CHECK(mju_user_warning == installed);
  mju_user_warning = previous_hook;
}

}  // namespace
}  // namespace sgad
