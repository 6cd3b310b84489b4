#include "common/robomimic/robomimic.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "tests/support/capture_stderr.h"

#include "tests/support/h5py_check.h"

namespace sgad {
namespace {

std::string TempPath(const std::string& name) { return std::string(SGAD_BINARY_DIR) + "/" + name; }

RobomimicEpisode MakeEpisode(int n, double offset) {
  RobomimicEpisode e;
  e.actions = RowMatrix::Constant(n, 2, offset);
  e.rewards = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  e.dones.assign(n, 0);
  e.dones.back() = 1;
  e.states = RowMatrix::Random(n, 4);
  RowMatrix pos(n + 1, 3);
  for (int i = 0; i <= n; ++i) pos.row(i) << i + offset, 2.0 * i, -i;
  e.obs["pos"] = pos.topRows(n);
  e.next_obs["pos"] = pos.bottomRows(n);
  e.obs["flag"] = RowMatrix::Ones(n, 1);
  e.next_obs["flag"] = RowMatrix::Ones(n, 1);
  e.extras["chunks"]["actions"] = RowMatrix::Random(3, 32);
  e.extras["latency"]["ms"] = RowMatrix::Constant(n, 1, 4.5);
  e.attributes["mode"] = "left";
  return e;
}

TEST_CASE("robomimic files round-trip episodes, extras, masks and attributes", "[robomimic]") {
  const std::string path = TempPath("robomimic_roundtrip.h5");
  const RobomimicEpisode a = MakeEpisode(5, 0.0), b = MakeEpisode(7, 10.0);
  {
    RobomimicWriter writer(path, "{\"env_name\": \"test\", \"type\": 2, \"env_kwargs\": {}}");
    CHECK(writer.Append(a) == "demo_0");
    CHECK(writer.Append(b) == "demo_1");
    CHECK(writer.TotalSamples() == 12);
    writer.WriteMask("train", {"demo_0"});
    writer.WriteMask("valid", {"demo_1"});
    writer.WriteMask("valid", {"demo_1", "demo_0"});  // replaces
    writer.SetDataAttribute("generator", "unit test");
    CHECK_THROWS_AS(writer.WriteMask("bad", {"demo_9"}), std::invalid_argument);
    CHECK_THROWS_AS(writer.SetDataAttribute("total", "3"), std::invalid_argument);
    writer.Close();
    CHECK_THROWS_AS(writer.Append(a), std::logic_error);
  }
  RobomimicReader reader(path);
  CHECK(reader.EnvArgs() == "{\"env_name\": \"test\", \"type\": 2, \"env_kwargs\": {}}");
  CHECK(reader.Total() == 12);
  CHECK(reader.DemoNames() == std::vector<std::string>{"demo_0", "demo_1"});
  CHECK(reader.MaskNames() == std::vector<std::string>{"train", "valid"});
  CHECK(reader.Mask("train") == std::vector<std::string>{"demo_0"});
  CHECK(reader.Mask("valid") == std::vector<std::string>{"demo_1", "demo_0"});
  CHECK_THROWS_WITH(reader.Mask("test"), Catch::Contains("no mask 'test'"));
  const RobomimicEpisode r = reader.ReadEpisode("demo_1");
  CHECK(r.NumSamples() == 7);
  CHECK(r.actions == b.actions);
  CHECK(r.rewards == b.rewards);
  CHECK(r.dones == b.dones);
  CHECK(r.states == b.states);
  CHECK(r.obs.at("pos") == b.obs.at("pos"));
  CHECK(r.next_obs.at("pos") == b.next_obs.at("pos"));
  CHECK(r.obs.at("flag") == b.obs.at("flag"));
  CHECK(r.extras.at("chunks").at("actions") == b.extras.at("chunks").at("actions"));
  CHECK(r.extras.at("latency").at("ms") == b.extras.at("latency").at("ms"));
  CHECK(r.attributes == b.attributes);
  CHECK_THROWS_WITH(reader.ReadEpisode("demo_7"), Catch::Contains("demo_7"));
  std::remove(path.c_str());
}

TEST_CASE("robomimic datasets have h5py-compatible types", "[robomimic]") {
  const std::string path = TempPath("robomimic_layout.h5");
  {
    RobomimicWriter writer(path, "{}");
    writer.Append(MakeEpisode(3, 0.0));
    writer.WriteMask("train", {"demo_0"});
  }
  // h5dump is the reference reader here: check dtypes and shapes as robomimic expects.
  const std::string cmd = "h5dump -H " + path + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof(buf), pipe) != nullptr) out += buf;
  const int status = pclose(pipe);
  if (status != 0 && out.find("not found") != std::string::npos) {
    WARN("h5dump unavailable; layout check skipped");
    return;
  }
  REQUIRE(status == 0);
  CHECK_THAT(out, Catch::Contains("DATASET \"actions\"") && Catch::Contains("( 3, 2 )"));
  CHECK_THAT(out, Catch::Contains("H5T_IEEE_F64LE"));
  CHECK_THAT(out, Catch::Contains("DATASET \"dones\"") && Catch::Contains("H5T_STD_I64LE"));
  CHECK_THAT(out, Catch::Contains("ATTRIBUTE \"num_samples\""));
  CHECK_THAT(out, Catch::Contains("ATTRIBUTE \"total\""));
  CHECK_THAT(out, Catch::Contains("ATTRIBUTE \"env_args\""));
  CHECK_THAT(out, Catch::Contains("STRPAD H5T_STR_NULLPAD"));
  std::remove(path.c_str());
}

TEST_CASE("robomimic episodes are validated", "[robomimic]") {
  RobomimicWriter writer(TempPath("robomimic_invalid.h5"), "{}");
  RobomimicEpisode e = MakeEpisode(4, 0.0);
  SECTION("reward count") {
    e.rewards.resize(3);
    CHECK_THROWS_WITH(writer.Append(e), Catch::Contains("rewards"));
  }
  SECTION("next_obs keys") {
    e.next_obs.erase("pos");
    CHECK_THROWS_WITH(writer.Append(e), Catch::Contains("next_obs"));
  }
  SECTION("reserved extra group") {
    e.extras["obs"]["x"] = RowMatrix::Ones(1, 1);
    CHECK_THROWS_WITH(writer.Append(e), Catch::Contains("reserved"));
  }
  SECTION("empty") {
    CHECK_THROWS_AS(writer.Append(RobomimicEpisode{}), std::invalid_argument);
  }
  CHECK(writer.DemoNames().empty());
  writer.Close();
  std::remove(TempPath("robomimic_invalid.h5").c_str());
}

TEST_CASE("Demo names sort numerically", "[robomimic]") {
  const std::string path = TempPath("robomimic_order.h5");
  {
    RobomimicWriter writer(path, "{}");
    for (int i = 0; i < 12; ++i) writer.Append(MakeEpisode(2, i));
  }
  RobomimicReader reader(path);
  const std::vector<std::string> names = reader.DemoNames();
  REQUIRE(names.size() == 12);
  CHECK(names[2] == "demo_2");
  CHECK(names[10] == "demo_10");
  CHECK(reader.ReadEpisode("demo_11").actions(0, 0) == 11.0);
  std::remove(path.c_str());
}

TEST_CASE("A crash loses at most the episode in progress", "[robomimic]") {
  const std::string path = TempPath("robomimic_crash.h5");
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Child: append two episodes, then die without closing the file or unwinding.
    RobomimicWriter* writer = new RobomimicWriter(path, "{}");
    writer->Append(MakeEpisode(3, 0.0));
    writer->Append(MakeEpisode(4, 1.0));
    _exit(0);
  }
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  RobomimicReader reader(path);
  CHECK(reader.DemoNames() == std::vector<std::string>{"demo_0", "demo_1"});
  CHECK(reader.Total() == 7);
  CHECK(reader.ReadEpisode("demo_1").NumSamples() == 4);
  std::remove(path.c_str());
}

TEST_CASE("TrainValidSplit partitions deterministically", "[robomimic]") {
  std::vector<std::string> demos;
  for (int i = 0; i < 20; ++i) demos.push_back("demo_" + std::to_string(i));
  std::mt19937_64 r1(4), r2(4);
  const auto a = TrainValidSplit(demos, 0.1, r1);
  const auto b = TrainValidSplit(demos, 0.1, r2);
  CHECK(a == b);
  CHECK(a.at("valid").size() == 2);
  CHECK(a.at("train").size() == 18);
  std::set<std::string> all(a.at("train").begin(), a.at("train").end());
  all.insert(a.at("valid").begin(), a.at("valid").end());
  CHECK(all.size() == 20);
  std::mt19937_64 r3(4);
  CHECK(TrainValidSplit({"demo_0", "demo_1"}, 0.1, r3).at("valid").size() == 1);
  CHECK_THROWS_AS(TrainValidSplit(demos, 1.0, r3), std::invalid_argument);
}

}  // namespace
TEST_CASE("tables and data attributes sit beside the demos", "[robomimic]") {
  const std::string path = TempPath("robomimic_tables_" + std::to_string(getpid()) + ".h5");
  {
    RobomimicWriter writer(path, "{}");
    writer.Append(MakeEpisode(3, 0.0));
    RowMatrix status(2, 3);
    status << 1, 2, 3, 4, 5, 6;
    writer.WriteTable("status", "heartbeats", status.topRows(1));
    writer.WriteTable("status", "heartbeats", status);  // replaced, not appended
    writer.SetDataAttribute("config:sgad-sim:sim0", "lcm: {}\n");
    CHECK_THROWS_AS(writer.WriteTable("data", "x", status), std::invalid_argument);
    CHECK_THROWS_AS(writer.WriteTable("mask", "x", status), std::invalid_argument);
  }
  const RobomimicReader reader(path);
  const RowMatrix status = reader.ReadTable("status", "heartbeats");
  REQUIRE(status.rows() == 2);
  CHECK(status(1, 2) == 6.0);
  CHECK(reader.DataAttribute("config:sgad-sim:sim0") == "lcm: {}\n");
  const std::vector<std::string> names = reader.DataAttributeNames();
  CHECK(std::find(names.begin(), names.end(), "env_args") != names.end());
  CHECK_THROWS_AS(reader.ReadTable("status", "missing"), std::runtime_error);
  CHECK(reader.DemoNames().size() == 1);
  std::remove(path.c_str());
}

TEST_CASE("typed attributes and masks read as h5py and robomimic's readers take them",
          "[robomimic]") {
  const std::string path = TempPath("robomimic_typed_" + std::to_string(getpid()) + ".h5");
  {
    RobomimicWriter writer(path, "{\"env_name\": \"test\", \"type\": 2, \"env_kwargs\": {}}");
    RobomimicEpisode e = MakeEpisode(4, 0.0);
    e.attributes["seed"] = int64_t{42};
    e.attributes["task_seed"] = uint64_t{18446744073709551615ULL};
    e.attributes["score"] = 0.875;
    e.attributes["success"] = false;
    e.attributes["label"] = "a literal";
    writer.Append(e);
    e.attributes["success"] = true;
    writer.Append(e);
    writer.Append(e);
    std::mt19937_64 rng(1);
    for (const auto& [name, demos] : TrainValidSplit(writer.DemoNames(), 0.34, rng)) {
      writer.WriteMask(name, demos);
    }
    writer.SetDataAttribute("episodes", int64_t{3});
  }
  // Read back in C++: the same types.
  const RobomimicReader reader(path);
  const RobomimicEpisode back = reader.ReadEpisode("demo_0");
  CHECK(back.attributes.at("seed") == AttributeValue(int64_t{42}));
  CHECK(back.attributes.at("task_seed") == AttributeValue(uint64_t{18446744073709551615ULL}));
  CHECK(back.attributes.at("score") == AttributeValue(0.875));
  CHECK(back.attributes.at("success") == AttributeValue(false));
  CHECK(back.attributes.at("label") == AttributeValue(std::string("a literal")));
  CHECK(reader.TypedDataAttribute("episodes") == AttributeValue(int64_t{3}));
  CHECK(AttributeText(back.attributes.at("score")) == "0.875");

  if (!testing::HaveH5py()) {
    WARN("python3 with h5py and numpy is not installed; skipping the h5py half");
    std::remove(path.c_str());
    return;
  }
  const testing::PythonRun run = testing::RunPython(R"(
import sys, h5py, numpy
f = h5py.File(sys.argv[1], "r")
a = f["data/demo_0"].attrs
assert isinstance(a["success"], numpy.bool_) and not a["success"], repr(a["success"])
assert f["data/demo_1"].attrs["success"], "demo_1 succeeded"
assert isinstance(a["seed"], numpy.int64) and a["seed"] == 42, repr(a["seed"])
assert isinstance(a["task_seed"], numpy.uint64) and a["task_seed"] == 2**64 - 1, repr(a["task_seed"])
assert isinstance(a["score"], numpy.float64) and a["score"] == 0.875, repr(a["score"])
assert isinstance(a["num_samples"], numpy.int64) and a["num_samples"] == 4
assert a["label"] == "a literal", repr(a["label"])
# A robomimic-format reader selects demos by filter key: decode each byte string of the mask.
train = [d.decode("utf-8") for d in f["mask/train"][:]]
valid = [d.decode("utf-8") for d in f["mask/valid"][:]]
assert all(isinstance(d, bytes) for d in f["mask/train"][:])
assert sorted(train + valid) == ["demo_0", "demo_1", "demo_2"], (train, valid)
assert len(valid) == 1, valid
assert f["data"].attrs["total"] == 12
print("ok")
)",
                                                    path);
  INFO(run.output);
  CHECK(run.status == 0);
  CHECK(run.output == "ok\n");
  std::remove(path.c_str());
}

}  // namespace sgad

namespace sgad {
namespace {

/// Runs `f` with stderr sent to a scratch file; returns what was written there.
template <typename F>
std::string CaptureStderr(F&& f) {
  return testing::CaptureStderr(TempPath("robomimic_stderr_" + std::to_string(getpid()) + ".txt"), f);
}

TEST_CASE("a recording whose dataset claims compact data it does not hold is refused", "[robomimic]") {
  // Found by the dataset fuzz target: in a logger recording, one byte turns the layout of
  // data/demo_0/sim/held from contiguous into compact with 0 bytes of data for its 12
  // elements; libhdf5 1.10 then copied the elements from a null buffer.
  const std::string path =
      std::string(SGAD_SOURCE_DIR) + "/tests/common/robomimic/data/fuzz_crash_compact_size0.hdf5";
  std::string error;
  const std::string printed = CaptureStderr([&] {
    try {
      RobomimicReader reader(path);
      for (const std::string& demo : reader.DemoNames()) (void)reader.ReadEpisode(demo);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  INFO(error);
  CHECK(error.find(path) != std::string::npos);
  CHECK(error.find("/data/demo_0/sim/held") != std::string::npos);
  CHECK(error.find("holds 0 bytes of compact data where its 12 elements need 96") != std::string::npos);
  CHECK(printed.empty());
}

}  // namespace
}  // namespace sgad
