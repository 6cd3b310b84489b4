// The logger over memq://, fed by scripted messages.

#include "logger/logger_node.h"

#include <unistd.h>

#include <cstdio>

#include <catch2/catch.hpp>

#include "common/transport/process_config.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"

namespace sgad {
namespace {

observation_t PushTObs(int step, bool done) {
  observation_t m{};
  m.utime = NowUtime();
  m.seq = step;
  m.client_id = "sim0";
  m.task = "push_t";
  m.episode_id = 0;
  m.step = step;
  m.sim_utime = 0;
  m.obs_dim = 20;
  m.obs.assign(20, 1.0 * step);
  m.num_obs_keys = 2;
  m.obs_keys = {"keypoint", "agent_pos"};
  m.obs_key_sizes = {18, 2};
  m.reward = 0.1 * step;
  m.success = false;
  m.done = done;
  m.wants_chunk = step == 0;
  m.action_dim = step > 0 ? 2 : 0;
  if (step > 0) m.action = {100.0 + step, 200.0};
  m.held = false;
  m.state_dim = 4;
  m.state.assign(4, 0.5 * step);
  m.drift_dim = 0;
  return m;
}

/// A logger's output path, an in-process transport and the logger's config. Removes the
/// output at the end.
struct LoggerSetup {
  explicit LoggerSetup(const std::string& name)
      : path("/tmp/sgad_logger_" + name + "_" + std::to_string(getpid()) + ".hdf5"),
        transport(Memq()) {
    config.out = path;
  }
  ~LoggerSetup() { std::remove(path.c_str()); }
  static LcmConfig Memq() {
    LcmConfig lcm;
    lcm.url = "memq://";
    return lcm;
  }
  std::string path;
  Transport transport;
  LoggerConfig config;
};

/// An END event of episode 0 of `client`.
episode_event_t End(const std::string& client, const std::string& task, int steps, int64_t seed) {
  episode_event_t end{};
  end.utime = NowUtime();
  end.client_id = client;
  end.task = task;
  end.episode_id = 0;
  end.event = episode_event_t::END;
  end.seed = seed;
  end.num_steps = steps;
  return end;
}

}  // namespace

TEST_CASE("finished episodes land in the HDF5 file with configs and status", "[logger]") {
  const std::string path = "/tmp/sgad_logger_test_" + std::to_string(getpid()) + ".hdf5";
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  LoggerConfig config;
  config.out = path;
  {
    LoggerNode node(config, transport, "out: here\n");
    PublishProcessConfig(transport, "SGAD_CONFIG", "sgad-policy", "policy0", "sampler: x\n", 0);
    for (int s = 0; s <= 4; ++s) transport.Publish("SGAD_OBS_sim0", PushTObs(s, s == 4));
    action_chunk_t c;
    c.utime = NowUtime();
    c.seq = 0;
    c.client_id = "sim0";
    c.episode_id = 0;
    c.obs_seq = 0;
    c.obs_step = 0;
    c.horizon = 3;
    c.action_dim = 2;
    c.start_index = 1;
    c.actions.assign(3, {1.0, 2.0});
    c.sampler.name = "random";
    c.num_candidates = 0;
    c.chosen_index = -1;
    c.latency_us = 800;
    transport.Publish("SGAD_ACT_sim0", c);
    policy_status_t st{};
    st.utime = NowUtime();
    st.service_id = "policy0";
    st.num_clients = 0;
    st.chunks_served = 1;
    transport.Publish("SGAD_POLICY_STATUS", st);
    episode_event_t end{};
    end.utime = NowUtime();
    end.client_id = "sim0";
    end.task = "push_t";
    end.episode_id = 0;
    end.event = episode_event_t::END;
    end.seed = 42;
    end.num_steps = 4;
    end.score = 0.25;
    transport.Publish("SGAD_EPISODE", end);
    for (int i = 0; i < 20 && node.episodes_written() == 0; ++i) {
      node.SpinOnce(std::chrono::milliseconds(10));
    }
    CHECK(node.episodes_written() == 1);
    CHECK(node.errors() == 0);
    // The file is complete on disk while the logger still runs.
    const RobomimicReader live(path);
    CHECK(live.DemoNames().size() == 1);
  }
  const RobomimicReader reader(path);
  REQUIRE(reader.DemoNames() == std::vector<std::string>{"demo_0"});
  CHECK(reader.Total() == 4);
  const RobomimicEpisode e = reader.ReadEpisode("demo_0");
  CHECK(e.NumSamples() == 4);
  CHECK(e.obs.count("keypoint") == 1);  // split by the keys the observations carry
  CHECK(e.obs.at("agent_pos").cols() == 2);
  CHECK(e.actions(0, 0) == 101.0);
  CHECK(e.attributes.at("seed") == "42");
  CHECK(e.attributes.at("sampler") == "random");
  CHECK(e.extras.at("chunks").at("latency_us")(0, 0) == 800.0);
  CHECK(reader.DataAttribute("config:sgad-policy:policy0") == "sampler: x\n");
  CHECK(reader.DataAttribute("config:sgad-logger:" + path) == "out: here\n");
  CHECK(reader.ReadTable("status", "policy").rows() == 1);
  CHECK(reader.EnvArgs().find("push_t") != std::string::npos);
  std::remove(path.c_str());
}

}  // namespace sgad

namespace sgad {

// A real robot publishing observation_t: a task no simulator knows, with its own keys.
TEST_CASE("observations of an unknown task are recorded with their named keys", "[logger]") {
  LoggerSetup setup("robot");
  Transport& transport = setup.transport;
  const std::vector<std::string> keys = {"joint_pos", "joint_vel", "gripper_width", "wrist_rgb_feat"};
  const std::vector<int32_t> sizes = {7, 7, 1, 5};
  {
    LoggerNode node(setup.config, transport, "out: here\n");
    for (int s = 0; s <= 3; ++s) {
      observation_t m = PushTObs(s, s == 3);
      m.client_id = "franka0";
      m.task = "franka_drawer_real";
      m.obs_dim = 20;
      for (int i = 0; i < 20; ++i) m.obs[static_cast<size_t>(i)] = 100.0 * s + i;
      m.num_obs_keys = 4;
      m.obs_keys = keys;
      m.obs_key_sizes = sizes;
      m.action_dim = s > 0 ? 7 : 0;
      m.action.assign(static_cast<size_t>(m.action_dim), 0.5);
      transport.Publish("SGAD_OBS_franka0", m);
    }
    transport.Publish("SGAD_EPISODE", End("franka0", "franka_drawer_real", 3, 5));
    for (int i = 0; i < 20 && node.episodes_written() == 0; ++i) node.SpinOnce(std::chrono::milliseconds(10));
    CHECK(node.episodes_written() == 1);
    CHECK(node.errors() == 0);
  }
  const RobomimicReader reader(setup.path);
  const RobomimicEpisode e = reader.ReadEpisode("demo_0");
  REQUIRE(e.obs.size() == keys.size());
  int offset = 0;
  for (size_t k = 0; k < keys.size(); ++k) {
    INFO("obs/" << keys[k]);
    REQUIRE(e.obs.count(keys[k]) == 1);
    CHECK(e.obs.at(keys[k]).cols() == sizes[k]);
    CHECK(e.obs.at(keys[k])(1, 0) == 100.0 + offset);  // step 1, first entry of the slice
    CHECK(e.next_obs.at(keys[k])(2, 0) == 300.0 + offset);
    offset += sizes[k];
  }
  CHECK(e.actions.cols() == 7);
  CHECK(e.attributes.at("task") == "franka_drawer_real");
  CHECK(reader.EnvArgs().find("franka_drawer_real") != std::string::npos);
}

TEST_CASE("observations whose key sizes do not add up are not recorded", "[logger]") {
  LoggerSetup setup("badkeys");
  Transport& transport = setup.transport;
  {
    LoggerNode node(setup.config, transport, "out: here\n");
    for (int s = 0; s <= 2; ++s) {
      observation_t m = PushTObs(s, s == 2);
      m.obs_key_sizes = {18, 3};  // 21 != obs_dim 20
      transport.Publish("SGAD_OBS_sim0", m);
    }
    transport.Publish("SGAD_EPISODE", End("sim0", "push_t", 2, 0));
    for (int i = 0; i < 5; ++i) node.SpinOnce(std::chrono::milliseconds(10));
    CHECK(node.episodes_written() == 0);  // no observation reached the episode
  }
}

}  // namespace sgad
