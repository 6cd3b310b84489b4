#pragma once

// The LCM channel names shared by every sgad process, configurable as one block.

#include <string>

namespace sgad {

/// Channel names. Client channels are a prefix plus the client id.
struct Channels {
  std::string observation_prefix = "SGAD_OBS_";  ///< + client id: observation_t
  std::string action_prefix = "SGAD_ACT_";       ///< + client id: action_chunk_t
  std::string status = "SGAD_POLICY_STATUS";     ///< policy_status_t heartbeat
  std::string episode = "SGAD_EPISODE";          ///< episode_event_t lifecycle
  std::string sim_command = "SGAD_SIM_CMD";      ///< sim_command_t to simulators
  std::string config = "SGAD_CONFIG";            ///< process_config_t of every process
  std::string episode_ack = "SGAD_EPISODE_ACK";  ///< episode_ack_t: END acknowledged (or observations asked for)
  std::string observation_fill = "SGAD_FILL";    ///< observation_t re-published for a logger that lacked them

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("observation_prefix", observation_prefix);
    a.Field("action_prefix", action_prefix);
    a.Field("status", status);
    a.Field("episode", episode);
    a.Field("sim_command", sim_command);
    a.Field("config", config);
    a.Field("episode_ack", episode_ack);
    a.Field("observation_fill", observation_fill);
  }
};

}  // namespace sgad
