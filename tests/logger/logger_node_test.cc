// The logger over memq://, fed by scripted messages.

#include "logger/logger_node.h"

#include <unistd.h>

#include <algorithm>
#include <thread>
#include <cstdio>

#include <catch2/catch.hpp>

#include "common/json/json.h"
#include "common/messages/translate.h"
#include "common/transport/process_config.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "tests/support/h5py_check.h"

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
  CHECK(e.attributes.at("seed") == AttributeValue(int64_t{42}));
  CHECK(e.attributes.at("sampler") == AttributeValue(std::string("random")));
  CHECK(e.extras.at("chunks").at("latency_us")(0, 0) == 800.0);
  CHECK(reader.DataAttribute("config:sgad-policy:policy0") == "sampler: x\n");
  CHECK(reader.DataAttribute("config:sgad-logger:" + path) == "out: here\n");
  CHECK(reader.ReadTable("status", "policy").rows() == 1);
  CHECK(reader.EnvArgs().find("push_t") != std::string::npos);
  std::remove(path.c_str());
}

namespace {

/// What a simulator publishes about itself as an episode starts (parts of its config).
std::string SimConfigYaml(int horizon) {
  return "client_id: sim0\ntask: push_t\ntask_config:\n  drift:\n    target: block\n"
         "    velocity_x: 1.5\n    velocity_y: -0.5\n  horizon: " +
         std::to_string(horizon) +
         "\n  control: position\naction_noise:\n  type: gaussian\n  sigma: 0.1\n  correlation: 0.9\n"
         "clock: lockstep\naction_horizon: 1\n";
}

/// Publishes one episode of sim0: its config, 4 steps of observations and the END event.
void PublishEpisode(Transport& transport, int64_t episode, int64_t seed, bool success, int horizon) {
  PublishProcessConfig(transport, "SGAD_CONFIG", "sgad-sim", "sim0", SimConfigYaml(horizon), episode);
  for (int s = 0; s <= 4; ++s) {
    observation_t o = PushTObs(s, s == 4);
    o.seq = episode * 10 + s;
    o.episode_id = episode;
    o.delay_steps = s == 0 ? 0 : static_cast<int32_t>(episode + s % 2);  // the delay the client measured
    transport.Publish("SGAD_OBS_sim0", o);
  }
  episode_event_t end{};
  end.utime = NowUtime();
  end.client_id = "sim0";
  end.task = "push_t";
  end.episode_id = episode;
  end.event = episode_event_t::END;
  end.seed = seed;
  end.num_steps = 4;
  end.score = 0.125 * static_cast<double>(episode + 1);
  end.success = success;
  transport.Publish("SGAD_EPISODE", end);
}

}  // namespace

TEST_CASE("the logger's file is typed, masked and true to the run for robomimic's readers",
          "[logger]") {
  const std::string path = "/tmp/sgad_logger_typed_" + std::to_string(getpid()) + ".hdf5";
  LcmConfig lcm;
  lcm.url = "memq://";
  Transport transport(lcm);
  LoggerConfig config;
  config.out = path;
  {
    LoggerNode node(config, transport, "out: here\n");
    PublishEpisode(transport, 0, 100000, false, 250);
    PublishEpisode(transport, 1, 100001, true, 250);
    PublishEpisode(transport, 2, 100002, false, 120);  // reconfigured between episodes
    for (int i = 0; i < 50 && node.episodes_written() < 3; ++i) {
      node.SpinOnce(std::chrono::milliseconds(10));
    }
    REQUIRE(node.episodes_written() == 3);
    CHECK(node.errors() == 0);
  }
  const RobomimicReader reader(path);
  const Json env_args = ParseJsonLine(reader.EnvArgs(), "env_args");
  CHECK(env_args.at("env_name") == "push_t");
  CHECK(env_args.at("env_kwargs").at("horizon") == 250);
  CHECK(env_args.at("env_kwargs").at("drift").at("target") == "block");
  CHECK(env_args.at("env_kwargs").at("drift").at("velocity_x") == 1.5);
  CHECK(env_args.at("env_kwargs").at("drift").at("velocity_y") == -0.5);
  CHECK(env_args.at("env_kwargs").at("action_noise").at("type") == "gaussian");
  CHECK(env_args.at("env_kwargs").at("control") == "position");
  const RobomimicEpisode first = reader.ReadEpisode("demo_0");
  CHECK(first.attributes.count("env_args") == 0);  // the file's env_args describe it
  CHECK(first.attributes.at("success") == AttributeValue(false));
  CHECK(first.attributes.at("episode_id") == AttributeValue(int64_t{0}));
  const RobomimicEpisode third = reader.ReadEpisode("demo_2");
  CHECK(ParseJsonLine(AttributeText(third.attributes.at("env_args")), "demo_2 env_args")
            .at("env_kwargs")
            .at("horizon") == 120);
  std::vector<std::string> masked = reader.Mask("train");
  const std::vector<std::string> valid = reader.Mask("valid");
  CHECK(valid.size() == 1);
  masked.insert(masked.end(), valid.begin(), valid.end());
  std::sort(masked.begin(), masked.end());
  CHECK(masked == std::vector<std::string>{"demo_0", "demo_1", "demo_2"});

  if (!testing::HaveH5py()) {
    WARN("python3 with h5py and numpy is not installed; skipping the h5py half");
    std::remove(path.c_str());
    return;
  }
  const testing::PythonRun run = testing::RunPython(R"(
import json, sys, h5py, numpy
f = h5py.File(sys.argv[1], "r")
d0, d1 = f["data/demo_0"].attrs, f["data/demo_1"].attrs
for k in ("success",):
    assert isinstance(d0[k], numpy.bool_), (k, repr(d0[k]))
assert not d0["success"] and d1["success"], (d0["success"], d1["success"])
for k in ("seed", "episode_id", "held_steps", "late_chunks", "num_samples"):
    assert isinstance(d0[k], numpy.integer), (k, repr(d0[k]))
assert d1["seed"] == 100001 and d1["episode_id"] == 1
assert isinstance(d0["score"], numpy.float64) and d1["score"] == 0.25, repr(d1["score"])
assert d0["client_id"] == "sim0"
# A robomimic-format reader with filter key "train" decodes each byte string of the mask:
train = [elem.decode("utf-8") for elem in numpy.array(f["mask/train"][:])]
valid = [elem.decode("utf-8") for elem in numpy.array(f["mask/valid"][:])]
assert sorted(train + valid) == ["demo_0", "demo_1", "demo_2"], (train, valid)
assert all(isinstance(elem, bytes) for elem in f["mask/train"][:])
env = json.loads(f["data"].attrs["env_args"])
assert env["env_name"] == "push_t" and env["type"] == 2, env
kw = env["env_kwargs"]
assert kw["horizon"] == 250 and kw["drift"] == {"target": "block", "velocity_x": 1.5, "velocity_y": -0.5}, kw
assert kw["action_noise"] == {"type": "gaussian", "sigma": 0.1, "correlation": 0.9}, kw
assert json.loads(f["data/demo_2"].attrs["env_args"])["env_kwargs"]["horizon"] == 120
assert f["data"].attrs["total"] == 12
# The delay each step's observation reported, a per-step dataset beside the robomimic ones:
d = f["data/demo_1/sim/delay_steps"][:]
assert d.shape == (4, 1) and list(d[:, 0]) == [0, 2, 1, 2], d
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
  CHECK(e.attributes.at("task") == AttributeValue(std::string("franka_drawer_real")));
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

namespace sgad {

TEST_CASE("open episodes are capped and expire without END", "[logger]") {
  LoggerSetup setup("bounded");
  setup.config.max_open_episodes = 2;
  setup.config.open_episode_timeout_s = 0.3;
  LoggerNode node(setup.config, setup.transport, "out: here\n");
  for (const char* client : {"a", "b", "c"}) {
    observation_t o = PushTObs(0, false);
    o.client_id = client;
    setup.transport.Publish(std::string("SGAD_OBS_") + client, o);
  }
  node.SpinOnce(std::chrono::milliseconds(50));
  CHECK(node.open_episodes() == 2);  // "c" refused at the cap
  CHECK(node.errors() == 1);
  // Silent for longer than the timeout: both expire, and a new episode is taken again.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  node.SpinOnce(std::chrono::milliseconds(0));
  CHECK(node.open_episodes() == 0);
  CHECK(node.errors() == 3);
  observation_t o = PushTObs(0, false);
  o.client_id = "c";
  setup.transport.Publish("SGAD_OBS_c", o);
  node.SpinOnce(std::chrono::milliseconds(50));
  CHECK(node.open_episodes() == 1);
}

}  // namespace sgad

// ---- Loss: the logger holds every episode whatever messages were lost ----

namespace sgad {
namespace {

/// Collects the logger's acknowledgements.
struct AckEar {
  explicit AckEar(Transport& t) {
    SubscribeMessages<EpisodeAck>(t, "SGAD_EPISODE_ACK", [this](const EpisodeAck& a, const MessageInfo&) {
      acks.push_back(a);
    });
  }
  std::vector<EpisodeAck> acks;
};

/// Spins `node` until `done()` or 3 s pass.
template <typename Done>
void SpinUntil(LoggerNode& node, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!done() && std::chrono::steady_clock::now() < deadline) node.SpinOnce(std::chrono::milliseconds(10));
}

}  // namespace

TEST_CASE("an episode whose END is lost is written once its done observation and all before it arrived",
          "[logger]") {
  LoggerSetup setup("end_lost");
  setup.config.end_timeout_s = 0.1;
  LoggerNode node(setup.config, setup.transport, "out: here\n");
  for (int step = 0; step <= 4; ++step) {
    observation_t o = PushTObs(step, step == 4);
    o.episode_seed = 77;
    setup.transport.Publish("SGAD_OBS_sim0", o);
  }
  SpinUntil(node, [&] { return node.episodes_written() == 1; });
  REQUIRE(node.episodes_written() == 1);
  const RobomimicReader reader(setup.path);
  const RobomimicEpisode e = reader.ReadEpisode(reader.DemoNames().at(0));
  CHECK(e.NumSamples() == 4);
  CHECK(e.attributes.at("end_event") == AttributeValue(false));
  CHECK(e.attributes.at("seed") == AttributeValue(int64_t{77}));
  CHECK(e.attributes.at("score") == AttributeValue(0.1 * 4));  // the largest reward
  CHECK(e.attributes.at("missing_observations") == AttributeValue(int64_t{0}));
}

TEST_CASE("missing observations are asked for, and the episode is written complete once they arrive",
          "[logger]") {
  LoggerSetup setup("fill");
  setup.config.fill_request_s = 0.02;
  AckEar ear(setup.transport);
  LoggerNode node(setup.config, setup.transport, "out: here\n");
  for (int step : {0, 1, 3, 4}) setup.transport.Publish("SGAD_OBS_sim0", PushTObs(step, step == 4));
  setup.transport.Publish("SGAD_EPISODE", End("sim0", "push_t", 4, 5));
  SpinUntil(node, [&] { return !ear.acks.empty(); });
  REQUIRE(!ear.acks.empty());
  CHECK(ear.acks[0].sender == "logger");
  CHECK(ear.acks[0].client_id == "sim0");
  CHECK(ear.acks[0].missing_steps == std::vector<int>{2});
  CHECK(node.episodes_written() == 0);
  setup.transport.Publish("SGAD_FILL", PushTObs(2, false));  // what the simulator re-publishes
  SpinUntil(node, [&] { return node.episodes_written() == 1 && ear.acks.back().missing_steps.empty(); });
  REQUIRE(node.episodes_written() == 1);
  CHECK(node.fill_requests() >= 1);
  REQUIRE(ear.acks.back().missing_steps.empty());  // complete: the simulator may stop
  const size_t acks = ear.acks.size();
  // A re-sent END (our acknowledgement lost) is acknowledged again; late messages of the
  // written episode open nothing.
  setup.transport.Publish("SGAD_EPISODE", End("sim0", "push_t", 4, 5));
  setup.transport.Publish("SGAD_OBS_sim0", PushTObs(3, false));
  SpinUntil(node, [&] { return ear.acks.size() > acks; });
  REQUIRE(ear.acks.size() == acks + 1);
  CHECK(ear.acks.back().missing_steps.empty());
  CHECK(node.open_episodes() == 0);
  CHECK(node.episodes_written() == 1);
  const RobomimicReader reader(setup.path);
  const RobomimicEpisode e = reader.ReadEpisode(reader.DemoNames().at(0));
  CHECK(e.NumSamples() == 4);
  CHECK(e.attributes.at("missing_observations") == AttributeValue(int64_t{0}));
  CHECK(e.attributes.at("end_event") == AttributeValue(true));
}

TEST_CASE("observations that never come are given up after fill_timeout_s, counted", "[logger]") {
  LoggerSetup setup("gaps");
  setup.config.fill_request_s = 0.02;
  setup.config.fill_timeout_s = 0.2;
  LoggerNode node(setup.config, setup.transport, "out: here\n");
  for (int step : {0, 1, 3, 4}) setup.transport.Publish("SGAD_OBS_sim0", PushTObs(step, step == 4));
  setup.transport.Publish("SGAD_EPISODE", End("sim0", "push_t", 4, 5));
  SpinUntil(node, [&] { return node.episodes_written() == 1; });
  REQUIRE(node.episodes_written() == 1);
  CHECK(node.episodes_with_gaps() == 1);
  const RobomimicReader reader(setup.path);
  const RobomimicEpisode e = reader.ReadEpisode(reader.DemoNames().at(0));
  CHECK(e.attributes.at("missing_observations") == AttributeValue(int64_t{1}));
}

}  // namespace sgad
