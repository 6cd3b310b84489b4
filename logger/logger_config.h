#pragma once

// The configuration of sgad-logger, with no dependency on HDF5 or LCM: a runner that
// writes logger configs includes this alone.

#include <string>

#include "common/config/config.h"
#include "common/transport/node_link.h"

namespace sgad {

/// The configuration of sgad-logger. Plain data; thread-safe to read.
struct LoggerConfig : NodeLink {  // lcm, channels
  std::string out = "sgad_log.hdf5";  ///< HDF5 output (created, or truncated)
  std::string lcm_log;         ///< also write an LCM event log here (empty: none)
  double end_grace_s = 0.5;    ///< wait this long after END for late observations, s
  double valid_fraction = 0.1;  ///< share of the recorded demos listed in mask/valid
  int64_t split_seed = 1;       ///< seed of the train/valid shuffle (rewritten per episode)
  double open_episode_timeout_s = 600;  ///< an episode silent this long without END is dropped (0: never), s
  int max_open_episodes = 1024;  ///< episodes in progress at once; messages of a new one over it are dropped

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("out", out);
    a.Field("lcm_log", lcm_log);
    a.Field("end_grace_s", end_grace_s, AtLeast(0.0));
    a.Field("valid_fraction", valid_fraction, InRange(0.0, 0.9));
    a.Field("split_seed", split_seed);
    a.Field("open_episode_timeout_s", open_episode_timeout_s, InRange(0.0, 1e7));
    a.Field("max_open_episodes", max_open_episodes, InRange(1, 1 << 20));
  }
};

}  // namespace sgad
