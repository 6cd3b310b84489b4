#pragma once

// Filled examples of every sgad LCM message type: every field away from its zero value.
// Shared by the round-trip, wire-check and fuzz-corpus tests.

#include <vector>

#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_ack_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/ping_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"
#include "sgad/sampler_settings_t.hpp"
#include "sgad/sim_command_t.hpp"

namespace sgad {


inline void Fill(sampler_settings_t& m) {
  m.name = "selfgad";
  m.scheduler = "ddpm";
  m.inference_steps = 100;
  m.num_samples = 4;
  m.beta = 40.5;
  m.ema_lambda = 0.5;
  m.decay = 0.5;
  m.action_horizon = 8;
}

inline void Fill(observation_t& m) {
  m.utime = 1700000000123456;
  m.seq = 42;
  m.client_id = "sim0";
  m.task = "pusht";
  m.episode_id = 3;
  m.episode_seed = 1003;
  m.step = 17;
  m.sim_utime = 1700000;
  m.obs_dim = 20;
  m.obs.resize(20);
  for (int i = 0; i < 20; ++i) m.obs[i] = 10.5 * i - 3;
  m.num_history = 2;
  m.history.assign(2, std::vector<double>(20));
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 20; ++i) m.history[k][i] = 10.5 * i - 4 - k;
  }
  m.num_obs_keys = 2;
  m.obs_keys = {"keypoint", "agent_pos"};
  m.obs_key_sizes = {18, 2};
  m.reward = 0.25;
  m.success = true;
  m.done = true;
  m.wants_chunk = true;
  m.delay_steps = 3;
  m.action_dim = 2;
  m.action = {250.0, 260.5};
  m.held = true;
  m.state_dim = 3;
  m.state = {0.1, 0.2, 0.3};
  m.drift_dim = 2;
  m.drift_offset = {1.5, -2.0};
  m.drift_velocity = {1.0, 1.0};
}

inline void Fill(action_chunk_t& m) {
  m.utime = 1700000000999999;
  m.seq = 7;
  m.client_id = "sim1";
  m.episode_id = 2;
  m.obs_seq = 41;
  m.obs_step = 16;
  m.horizon = 16;
  m.action_dim = 2;
  m.start_index = 1;
  m.actions.assign(16, std::vector<double>(2));
  for (int k = 0; k < 16; ++k) m.actions[k] = {100.0 + k, 200.0 - k};
  Fill(m.sampler);
  m.num_candidates = 3;
  m.candidate_distance = {0.5, 0.25, 0.75};
  m.chosen_index = 1;
  m.latency_us = 12345;
}

inline void Fill(episode_event_t& m) {
  m.utime = 1;
  m.seq = 2;
  m.client_id = "sim2";
  m.task = "lift";
  m.episode_id = 9;
  m.event = episode_event_t::END;
  m.seed = -77;
  m.num_steps = 300;
  m.score = 0.875;
  m.success = true;
  m.late_chunks = 4;
  m.held_steps = 2;
  m.chunks_accepted = 30;
  m.chunks_refused = 1;
  m.delay_steps_mean = 1.25;
  m.delay_steps_max = 2;
  m.diverged = false;
}

inline void Fill(episode_ack_t& m) {
  m.utime = 12;
  m.seq = 13;
  m.sender = "logger";
  m.client_id = "sim3";
  m.episode_id = 14;
  m.num_missing = 3;
  m.missing_steps = {0, 5, 399};
}

inline void Fill(sim_command_t& m) {
  m.utime = 3;
  m.seq = 4;
  m.client_id = "*";
  m.command = sim_command_t::SHUTDOWN;
  m.seed = 123456789012345;
  m.num_overrides = 2;
  m.overrides = {"task.drift.speed=1.5", "clock.mode=lockstep"};
}

inline void Fill(policy_status_t& m) {
  m.utime = 5;
  m.seq = 6;
  m.service_id = "policy0";
  m.uptime_us = 60000000;
  m.num_clients = 2;
  m.clients = {"sim0", "sim1"};
  m.client_delay_steps = {0, 2};
  m.chunks_served = 1000;
  m.latency_p50_us = 800;
  m.latency_p99_us = 2500;
  m.queue_depth = 3;
  m.malformed = 11;
  m.stale = 12;
  m.out_of_order = 13;
  m.unknown_client = 14;
  m.errors = 15;
}

inline void Fill(process_config_t& m) {
  m.utime = 7;
  m.seq = 8;
  m.process = "sgad-policy";
  m.instance_id = "policy0";
  m.yaml = "lcm:\n  url: memq://\n";
}

inline void Fill(ping_t& m) {
  m.utime = 9;
  m.seq = 10;
  m.sender = "a";
  m.reply_utime = 11;
  m.responder = "b";
  m.payload_size = 4;
  m.payload = {0, 255, 7, 128};
}

/// Encodes `m` with lcm-gen's encoder (fingerprint included).
template <typename Msg>
std::vector<uint8_t> EncodeExample(const Msg& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace sgad
