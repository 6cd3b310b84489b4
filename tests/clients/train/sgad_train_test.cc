// The sgad-train executable end to end: train on a robomimic file, resume, load the
// model back and sample; bad input exits non-zero with a message.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "model/checkpoint.h"
#include "model/policy.h"
#include "tests/support/toy_demos.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;

const std::string kTrain = SGAD_BINARY_DIR "/bin/sgad-train";
const std::string kSmoke = SGAD_SOURCE_DIR "/configs/policy/smoke.yaml";

fs::path TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sgad_train_cli_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

/// Runs a shell command; returns its exit status and fills *output with stdout+stderr.
int Run(const std::string& cmd, std::string* output) {
  std::FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(pipe);
  char buf[4096];
  output->clear();
  while (size_t n = std::fread(buf, 1, sizeof(buf), pipe)) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_CASE("sgad-train trains, resumes, and writes a model that loads and samples") {
  const std::string demos = testing::WriteCircleDemos(TempPath("demos.hdf5").string(), 8, 40);
  const std::string model = TempPath("model.h5").string(), resumed = TempPath("resumed.h5").string();
  std::string out;
  REQUIRE(Run(kTrain + " --dataset " + demos + " --config " + kSmoke + " --out " + model +
                  " --set train.num_steps=60 --set train.val_every=30",
              &out) == 0);
  INFO(out);
  CHECK_THAT(out, Catch::Contains("steps/s") && Catch::Contains("ETA") && Catch::Contains("val "));
  REQUIRE(Run(kTrain + " --dataset " + demos + " --config " + kSmoke + " --out " + resumed +
                  " --resume " + model + " --set train.num_steps=80 --quiet",
              &out) == 0);
  const Checkpoint ckpt = LoadCheckpoint(resumed);
  REQUIRE(ckpt.train_state);
  CHECK(ckpt.train_state->step == 80);

  const Policy policy = Policy::Load(resumed);
  CHECK(policy.config().obs_dim == 20);  // keypoint (18) + agent_pos (2)
  Eigen::MatrixXd hist(20, 2);
  for (int k = 0; k < 10; ++k) hist.block(2 * k, 0, 2, 2) << 356, 355, 256, 271;
  const auto chunks = policy.Sample({hist, hist}, {1, 1});
  REQUIRE(chunks[0].cols() == 8);
  CHECK(chunks[0] == chunks[1]);
  CHECK(chunks[0].allFinite());
}

TEST_CASE("sgad-train reports bad input and exits non-zero") {
  const std::string demos = testing::WriteCircleDemos(TempPath("demos_bad.hdf5").string(), 3, 20);
  std::string out;
  CHECK(Run(kTrain + " --dataset " + demos + " --config " + kSmoke + " --out " +
                TempPath("x.h5").string() + " --set policy.obs_keys=[agent_pos,velocity]",
            &out) != 0);
  CHECK_THAT(out, Catch::Contains("no obs/velocity"));
  CHECK(Run(kTrain + " --dataset " + demos + " --config " + kSmoke + " --out " +
                TempPath("x.h5").string() + " --set train.batch_size=0",
            &out) != 0);
  CHECK_THAT(out, Catch::Contains("train.batch_size"));
  CHECK(Run(kTrain + " --config " + kSmoke, &out) != 0);
  CHECK_THAT(out, Catch::Contains("--dataset and --out are required"));
  CHECK(Run(kTrain + " --help", &out) == 0);
}

}  // namespace
}  // namespace sgad
