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

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("out", out);
    a.Field("lcm_log", lcm_log);
    a.Field("end_grace_s", end_grace_s, AtLeast(0.0));
    a.Field("valid_fraction", valid_fraction, InRange(0.0, 0.9));
    a.Field("split_seed", split_seed);
  }
};

}  // namespace sgad
