#pragma once

// The configuration of sgad-policy, with no dependency on the policy, Eigen or LCM: a
// runner that writes policy configs includes this alone.

#include <string>

#include "common/config/config.h"
#include "common/transport/node_link.h"
#include "service/server/server_config.h"

namespace sgad {

/// The configuration of sgad-policy. Plain data; thread-safe to read.
struct PolicyNodeConfig : NodeLink {  // lcm, channels
  std::string checkpoint;       ///< strong policy checkpoint (HDF5)
  std::string weak_checkpoint;  ///< weak policy checkpoint, for contrast and bid
  ServerConfig server;          ///< clients, staleness, batching, seed, sampler
  double status_period_s = 1.0; ///< heartbeat period, s

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("checkpoint", checkpoint);
    a.Field("weak_checkpoint", weak_checkpoint);
    a.Field("server", server);
    a.Field("status_period_s", status_period_s, AtLeast(0.01));
  }
};

}  // namespace sgad
