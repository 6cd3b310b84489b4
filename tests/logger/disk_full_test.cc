// A full disk, on a small tmpfs (needs root to mount it): the logger refuses the episodes
// that do not fit with one line naming the file and the episode, counts them, keeps
// running, and exits cleanly (no signal from HDF5's exit handlers); every demo it wrote
// stays readable by h5py and no partial demo is left. The writer's rollback is also
// checked with the free-space check off, where the disk fills part way through a demo.

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "common/robomimic/robomimic.h"
#include "logger/logger_node.h"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "tests/support/h5py_check.h"

namespace sgad {
namespace {

/// A tmpfs of `size` mounted at a fresh directory for the object's lifetime.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(const std::string& size)
      : dir_("/tmp/sgad_disk_full_" + std::to_string(getpid())) {
    std::filesystem::create_directories(dir_);
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  bool mounted() const { return mounted_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

observation_t Obs(int episode, int step, bool done) {
  observation_t m{};
  m.utime = NowUtime();
  m.seq = step;
  m.client_id = "sim0";
  m.task = "push_t";
  m.episode_id = episode;
  m.step = step;
  m.obs_dim = 20;
  m.obs.assign(20, 1.0 * step);
  m.num_obs_keys = 0;
  m.done = done;
  m.action_dim = step > 0 ? 2 : 0;
  if (step > 0) m.action = {100.0 + step, 200.0};
  m.state_dim = 200;  // a large state, so a few episodes fill the disk
  m.state.assign(200, 0.5 * step);
  return m;
}

/// Runs `body` in a child process that ends through exit(), so HDF5's exit handlers run;
/// returns its wait status.
template <typename F>
int InChild(F body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    int code = 3;
    try {
      code = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
    }
    std::exit(code);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

/// h5py: every member of data is a demo_<i> with all of its datasets readable; prints
/// the demo count.
constexpr const char* kReadAll = R"(
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    names = list(f["data"].keys())
    for n in names:
        assert n.startswith("demo_"), n
        def read(name, obj):
            if isinstance(obj, h5py.Dataset):
                obj[()]
        f["data"][n].visititems(read)
        assert f["data"][n].attrs["num_samples"] > 0
    print("demos", len(names))
)";

}  // namespace

TEST_CASE("the logger on a full tmpfs refuses, counts, keeps earlier demos, exits cleanly", "[logger]") {
  SmallTmpfs fs("1200k");
  REQUIRE(fs.mounted());
  const std::string out = fs.dir() + "/log.hdf5";
  const std::string counts = "/tmp/sgad_disk_full_counts_" + std::to_string(getpid());
  const int status = InChild([&] {
    LcmConfig lcm;
    lcm.url = "memq://";
    Transport transport(lcm);
    LoggerConfig config;
    config.out = out;
    LoggerNode node(config, transport, "out: here\n");
    for (int ep = 0; ep < 10; ++ep) {
      for (int s = 0; s <= 60; ++s) transport.Publish("SGAD_OBS_sim0", Obs(ep, s, s == 60));
      episode_event_t end{};
      end.utime = NowUtime();
      end.client_id = "sim0";
      end.task = "push_t";
      end.episode_id = ep;
      end.event = episode_event_t::END;
      end.num_steps = 60;
      transport.Publish("SGAD_EPISODE", end);
      node.SpinOnce(std::chrono::milliseconds(50));
      node.SpinOnce(std::chrono::milliseconds(0));
    }
    node.Stop();
    node.Run();
    std::ofstream(counts) << node.episodes_written() << " " << node.errors() << "\n";
    return 0;
  });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  int written = -1, errors = -1;
  std::ifstream(counts) >> written >> errors;
  std::remove(counts.c_str());
  INFO("written " << written << ", errors " << errors);
  CHECK(written >= 1);
  CHECK(written < 10);
  CHECK(errors >= 10 - written);
  if (!testing::HaveH5py()) {
    WARN("python3 with h5py is not installed; skipping the h5py read");
    return;
  }
  const testing::PythonRun run = testing::RunPython(kReadAll, out);
  INFO(run.output);
  CHECK(run.status == 0);
  CHECK(run.output.find("demos " + std::to_string(written)) != std::string::npos);
}

TEST_CASE("a demo the disk fills part way through is rolled back, not left half written", "[logger]") {
  SmallTmpfs fs("600k");
  REQUIRE(fs.mounted());
  const std::string out = fs.dir() + "/demos.hdf5";
  const std::string counts = "/tmp/sgad_disk_full_roll_" + std::to_string(getpid());
  const int status = InChild([&] {
    RobomimicWriter writer(out, "{}");
    writer.set_check_space(false);
    RobomimicEpisode e;
    const int n = 100;
    e.actions = RowMatrix::Constant(n, 2, 1.0);
    e.rewards = Eigen::VectorXd::Zero(n);
    e.dones.assign(n, 0);
    e.dones.back() = 1;
    e.states = RowMatrix::Constant(n, 100, 0.5);
    e.obs["obs"] = RowMatrix::Constant(n, 20, 2.0);
    e.next_obs["obs"] = RowMatrix::Constant(n, 20, 3.0);
    int ok = 0, failed = 0;
    for (int i = 0; i < 12; ++i) {
      try {
        writer.Append(e);
        ++ok;
      } catch (const std::exception& ex) {
        ++failed;
      }
    }
    try {
      writer.Close();
    } catch (const std::exception&) {
      // A close that cannot flush is reported; the earlier demos were flushed already.
    }
    std::ofstream(counts) << ok << " " << failed << "\n";
    return 0;
  });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  int ok = -1, failed = -1;
  std::ifstream(counts) >> ok >> failed;
  std::remove(counts.c_str());
  INFO("appended " << ok << ", failed " << failed);
  CHECK(ok >= 1);
  CHECK(failed >= 1);
  if (!testing::HaveH5py()) return;
  const testing::PythonRun run = testing::RunPython(kReadAll, out);
  INFO(run.output);
  CHECK(run.status == 0);
}

}  // namespace sgad
