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
  CHECK(e.obs.count("keypoint") == 1);  // split by the push_t task's observation keys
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

}  // namespace sgad
