// Checkpoint round trip, shape checks and corrupt-file handling; the documented h5py
// forward pass.

#include "model/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <hdf5.h>

#include "training/learner.h"
#include "common/hdf5/hdf5.h"
#include "model/policy.h"
#include "tests/support/gradcheck.h"
#include "tests/support/temp_path.h"

namespace sgad {
namespace {

namespace fs = std::filesystem;

fs::path TempPath(const std::string& name) {
  return testing::TestTempPath("sgad_checkpoint_test", name);
}

Checkpoint MakeCheckpoint() {
  Checkpoint c;
  PolicyConfig& p = c.config.policy;
  p.horizon = 4;
  p.obs_horizon = 2;
  p.action_horizon = 2;
  p.obs_dim = 3;
  p.action_dim = 2;
  p.obs_keys = {"agent_pos", "block"};
  p.network.hidden_dim = 16;
  p.network.num_blocks = 2;
  p.network.time_embed_dim = 8;
  p.scheduler.type = "ddim";
  c.config.train.num_steps = 7;
  auto net = MakeDenoiser<float>(p.network, ShapeOf(p), 1);
  c.params = net->params();
  c.ema = 0.5f * net->params();
  c.obs_normalizer = Normalizer(Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 10, 2));
  c.action_normalizer = Normalizer(Eigen::Vector2d(0, 0), Eigen::Vector2d(512, 512));
  c.train_state = TrainState{7, Vector::Constant(c.params.size(), 0.1f), Vector::Constant(c.params.size(), 0.2f)};
  return c;
}

std::vector<Eigen::MatrixXd> Obs() {
  Eigen::MatrixXd h(3, 2);
  h << 0.5, -0.5, 3, 4, 2, 2;
  return {h, h * 0.5};
}

/// Replaces dataset `path` of an existing file by a zero dataset of `dims`.
void ReplaceDataset(const fs::path& file, const std::string& path, std::vector<hsize_t> dims) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  REQUIRE(H5Ldelete(f, path.c_str(), H5P_DEFAULT) >= 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(f, path.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(ds >= 0);
  std::vector<float> zeros(64 * 64, 0.0f);
  H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data());
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
}

TEST_CASE("Checkpoint round trip keeps everything and gives identical outputs") {
  const Checkpoint c = MakeCheckpoint();
  const fs::path path = TempPath("roundtrip.h5");
  SaveCheckpoint(path.string(), c);
  const Checkpoint r = LoadCheckpoint(path.string());
  CHECK(ConfigToYaml(r.config) == ConfigToYaml(c.config));
  CHECK(r.params == c.params);
  CHECK(r.ema == c.ema);
  CHECK(r.obs_normalizer.min() == c.obs_normalizer.min());
  CHECK(r.action_normalizer.max() == c.action_normalizer.max());
  REQUIRE(r.train_state);
  CHECK(r.train_state->step == 7);
  CHECK(r.train_state->adam_v == c.train_state->adam_v);

  // The loaded policy samples exactly as one built from the same parts.
  const PolicyConfig& pc = c.config.policy;
  auto net = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  net->mutable_params() = c.ema;
  const Policy original(pc, c.obs_normalizer, c.action_normalizer, std::move(net));
  const Policy loaded = Policy::Load(path.string());
  const auto a = original.Sample(Obs(), {3, 4}), b = loaded.Sample(Obs(), {3, 4});
  CHECK(a[0] == b[0]);
  CHECK(a[1] == b[1]);
  // use_ema = false picks the raw weights: different outputs.
  const Policy raw = Policy::Load(path.string(), false);
  CHECK((raw.Sample(Obs(), {3, 4})[0] - a[0]).cwiseAbs().maxCoeff() > 1e-6);
}

TEST_CASE("A tensor of the wrong shape or a missing tensor is named") {
  const fs::path path = TempPath("shape.h5");
  SaveCheckpoint(path.string(), MakeCheckpoint());
  ReplaceDataset(path, "/ema/blocks/1/fc1/weight", {16, 15});
  CHECK_THROWS_WITH(LoadCheckpoint(path.string()),
                    Catch::Contains("/ema/blocks/1/fc1/weight") && Catch::Contains("(16, 15)") &&
                        Catch::Contains("expected (16, 16)"));
  SaveCheckpoint(path.string(), MakeCheckpoint());
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "/params/output/bias", H5P_DEFAULT);
    H5Fclose(f);
  }
  CHECK_THROWS_WITH(LoadCheckpoint(path.string()), Catch::Contains("missing tensor '/params/output/bias'"));
}

TEST_CASE("Truncated, foreign and missing files give errors, not crashes") {
  const fs::path good = TempPath("good.h5");
  SaveCheckpoint(good.string(), MakeCheckpoint());
  const auto size = fs::file_size(good);
  for (const double fraction : {0.9, 0.5, 0.1}) {
    const fs::path cut = TempPath("truncated.h5");
    fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, static_cast<uintmax_t>(static_cast<double>(size) * fraction));
    CHECK_THROWS_AS(LoadCheckpoint(cut.string()), CheckpointError);
  }
  const fs::path text = TempPath("text.h5");
  std::ofstream(text) << "not hdf5 at all\n";
  CHECK_THROWS_WITH(LoadCheckpoint(text.string()), Catch::Contains("not an HDF5 file"));
  const fs::path foreign = TempPath("foreign.h5");
  {
    const hid_t f = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t g = H5Gcreate2(f, "/data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(f);
  }
  CHECK_THROWS_WITH(LoadCheckpoint(foreign.string()), Catch::Contains("not an sgad policy checkpoint"));
  CHECK_THROWS_WITH(LoadCheckpoint(TempPath("absent.h5").string()), Catch::Contains("cannot open"));
}

// A fuzzed checkpoint (bytes of the root group's attribute messages overwritten) on which
// libhdf5 1.10.8 copies between overlapping buffers while it looks an attribute up: the
// sanitizers stop the reader there, a plain build reads garbage that the checks refuse.
// Either way the caller gets a CheckpointError and goes on.
TEST_CASE("A checkpoint that makes libhdf5 misbehave is refused and the caller goes on") {
  const std::string bad = std::string(SGAD_SOURCE_DIR) + "/tests/model/data/fuzz_crash_attribute_overlap.h5";
  try {
    (void)LoadCheckpoint(bad);
    FAIL("the damaged checkpoint loaded");
  } catch (const CheckpointError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Catch::StartsWith("checkpoint '" + bad + "': "));
  }
  const fs::path good = TempPath("after_bad.h5");
  SaveCheckpoint(good.string(), MakeCheckpoint());
  CHECK(LoadCheckpoint(good.string()).params == MakeCheckpoint().params);
}

TEST_CASE("A checkpoint whose config has num_train_steps 2000000000 is refused at load") {
  const fs::path path = TempPath("huge_steps.h5");
  SaveCheckpoint(path.string(), MakeCheckpoint());
  {
    hdf5::File f = hdf5::File::Open(path.string(), /*writable=*/true);
    std::string yaml = f.Root().ReadStringAttribute("config");
    const std::string key = "num_train_steps: ";
    const size_t at = yaml.find(key);
    REQUIRE(at != std::string::npos);
    const size_t end = yaml.find('\n', at);
    yaml.replace(at, end - at, key + "2000000000");
    f.Root().SetStringAttribute("config", yaml);
  }
  CHECK_THROWS_WITH(LoadCheckpoint(path.string()),
                    Catch::Contains("num_train_steps") && Catch::Contains(path.string()));
  fs::remove(path);
}

TEST_CASE("Saving checks the vectors against the config's network") {
  Checkpoint c = MakeCheckpoint();
  c.ema.resize(3);
  CHECK_THROWS_WITH(SaveCheckpoint(TempPath("bad.h5").string(), c), Catch::Contains("ema has 3 values"));
}

TEST_CASE("The documented h5py + numpy script reproduces the network's forward pass") {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") != 0) {
    WARN("python3 with h5py and numpy is not installed; skipping");
    return;
  }
  const Checkpoint c = MakeCheckpoint();
  const fs::path path = TempPath("forward.h5");
  SaveCheckpoint(path.string(), c);
  // Inputs: 3 samples, as (rows, B) row-major float64 datasets.
  const PolicyConfig& pc = c.config.policy;
  const DenoiserShape shape = ShapeOf(pc);
  Rng rng(8);
  const Eigen::MatrixXd x = testing::RandomMatrix(shape.sample_dim(), 3, rng);
  const Eigen::MatrixXd obs = testing::RandomMatrix(shape.cond_dim(), 3, rng);
  Eigen::VectorXd level(3);
  level << 0, 12, 99;
  const fs::path inputs = TempPath("forward_inputs.h5");
  {
    const hid_t f = H5Fcreate(inputs.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const auto write = [f](const char* name, const Eigen::MatrixXd& m) {
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
      const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
      const hid_t space = H5Screate_simple(2, dims, nullptr);
      const hid_t ds = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rm.data());
      H5Dclose(ds);
      H5Sclose(space);
    };
    write("x", x);
    write("obs", obs);
    write("level", level.transpose());
    H5Fclose(f);
  }
  const std::string cmd = "/usr/bin/python3 " SGAD_SOURCE_DIR "/docs/checkpoint_forward.py " +
                          path.string() + " " + inputs.string();
  std::FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  std::vector<double> values;
  double v;
  while (std::fscanf(pipe, "%lf", &v) == 1) values.push_back(v);
  REQUIRE(pclose(pipe) == 0);
  auto net = MakeDenoiser<float>(pc.network, shape, 0);
  net->mutable_params() = c.ema;
  Matrix out;
  net->Forward(x.cast<float>(), obs.cast<float>(), level.cast<float>(), &out, nullptr);
  REQUIRE(values.size() == static_cast<size_t>(out.size()));
  // The script prints the (A*H, B) output row by row.
  double worst = 0;
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    for (Eigen::Index b = 0; b < out.cols(); ++b) {
      worst = std::max(worst, std::abs(values[static_cast<size_t>(r * out.cols() + b)] - out(r, b)));
    }
  }
  CHECK(worst < 1e-4);
}

}  // namespace
}  // namespace sgad
