#pragma once

// The configuration of sgad-logger, with no dependency on HDF5 or LCM: a runner that
// writes logger configs includes this alone.

#include <string>

#include "common/config/config.h"
#include "common/transport/channels.h"
#include "common/transport/lcm_config.h"

namespace sgad {

/// The configuration of sgad-logger. Plain data; thread-safe to read.
struct LoggerConfig {
  LcmConfig lcm;               ///< the LCM connection
  Channels channels;           ///< channel names
  std::string out = "sgad_log.hdf5";  ///< HDF5 output (created, or truncated)
  std::string lcm_log;         ///< also write an LCM event log here (empty: none)
  double end_grace_s = 0.5;    ///< wait this long after END for late observations, s

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("lcm", lcm);
    a.Field("channels", channels);
    a.Field("out", out);
    a.Field("lcm_log", lcm_log);
    a.Field("end_grace_s", end_grace_s, AtLeast(0.0));
  }
};

}  // namespace sgad
