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
  /// After END (or a done observation), ask the simulator for missing observations every
  /// fill_request_s, for up to fill_timeout_s after END; then the episode is written with
  /// the gaps counted (missing_observations) and named in the log, s.
  double fill_request_s = 0.2;
  double fill_timeout_s = 10.0;  ///< see fill_request_s, s
  /// An episode whose done observation and every observation before it arrived but
  /// whose END did not is written this long after the done observation, s.
  double end_timeout_s = 5.0;
  double announce_period_s = 1.0;  ///< re-announce the logger's config this often (0: once), s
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
    a.Field("end_grace_s", end_grace_s, InRange(0.0, 600.0));
    a.Field("fill_request_s", fill_request_s, InRange(0.001, 60.0));
    a.Field("fill_timeout_s", fill_timeout_s, InRange(0.0, 3600.0));
    a.Field("end_timeout_s", end_timeout_s, InRange(0.0, 3600.0));
    a.Field("announce_period_s", announce_period_s, InRange(0.0, 3600.0));
    a.Field("valid_fraction", valid_fraction, InRange(0.0, 0.9));
    a.Field("split_seed", split_seed);
    a.Field("open_episode_timeout_s", open_episode_timeout_s, InRange(0.0, 1e7));
    a.Field("max_open_episodes", max_open_episodes, InRange(1, 1 << 20));
  }
};

}  // namespace sgad
