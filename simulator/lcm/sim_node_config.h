#pragma once

// The configuration of one sgad-sim process, with no dependency on MuJoCo or LCM: a
// runner that writes simulator configs includes this alone.

#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/transport/node_link.h"
#include "simulator/task_config.h"

namespace sgad {

/// The configuration of one sgad-sim process.
struct SimNodeConfig : NodeLink {  // lcm, channels
  std::string client_id = "sim0";   ///< this client's id (channel suffix)
  std::string task = "push_t";      ///< registry name of the task
  TaskConfig task_config;           ///< drift, horizon and control of the task
  ActionNoiseConfig action_noise;   ///< inference-time action noise
  std::string clock = "lockstep";   ///< "lockstep" or "realtime"
  int action_horizon = 8;           ///< h: actions executed per chunk
  double chunk_timeout_s = 5.0;     ///< lockstep: hold after waiting this long for a chunk, s
  double resend_period_s = 0.25;    ///< lockstep: re-send an unanswered observation this often, s
  double realtime_factor = 1.0;     ///< realtime: simulated seconds per wall second
  /// Earlier observations each observation carries (its history), so the policy sees
  /// the history this simulator saw even when messages are lost; at least the policy's
  /// To - 1 for that. 0: none (the policy then uses the observations that arrived).
  int obs_history = 4;
  /// The inference delay d each observation reports (observation_t.delay_steps) is the
  /// largest of (step the chunk was taken into execution - its obs_step) over the last
  /// delay_window chunks taken, capped at kMaxDelaySteps; 1: the last chunk's alone.
  /// Lockstep always measures 0.
  int delay_window = 4;
  /// Lockstep only: an inference delay of this many control steps, emulated exactly. The
  /// chunk answering the observation of step t is taken into execution at step t + d
  /// (from its action for that step), the previous chunk running meanwhile, as a
  /// realtime clock does when the answer arrives d steps late; but each answer is still
  /// awaited, so a run reproduces bit for bit whatever the machine's load. Chunks must
  /// then hold action_horizon + d usable actions. 0: every chunk executes at once.
  int lockstep_delay_steps = 0;
  /// Processes that must acknowledge each END ("rollout", "logger"): END is re-sent every
  /// end_resend_s until each did (or end_ack_timeout_s passed), and a logger's request
  /// for missing observations is answered meanwhile. Empty: END is sent once.
  std::vector<std::string> end_ack_from;
  double end_resend_s = 0.25;       ///< re-send an unacknowledged END this often, s
  double end_ack_timeout_s = 30.0;  ///< give up waiting for END's acknowledgements after this, s
  int64_t seed = 0;                 ///< seed of the first episode; episode i uses seed + i
  int episodes = 1;                 ///< episodes to run, then exit; 0: run episodes on commands

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("client_id", client_id);
    a.Field("task", task);
    a.Field("task_config", task_config);
    a.Field("action_noise", action_noise);
    a.Field("clock", clock, OneOf({"lockstep", "realtime"}));
    a.Field("action_horizon", action_horizon, InRange(1, 1024));
    a.Field("chunk_timeout_s", chunk_timeout_s, AtLeast(0.001));
    a.Field("resend_period_s", resend_period_s, AtLeast(0.001));
    a.Field("realtime_factor", realtime_factor, AtLeast(0.01));
    a.Field("obs_history", obs_history, InRange(0, 64));
    a.Field("delay_window", delay_window, InRange(1, 1024));
    a.Field("lockstep_delay_steps", lockstep_delay_steps, InRange(0, 1024));
    a.Field("end_ack_from", end_ack_from);
    a.Field("end_resend_s", end_resend_s, InRange(0.001, 60.0));
    a.Field("end_ack_timeout_s", end_ack_timeout_s, InRange(0.01, 3600.0));
    a.Field("seed", seed);
    a.Field("episodes", episodes, InRange(0, 100000000));
  }
};

}  // namespace sgad
