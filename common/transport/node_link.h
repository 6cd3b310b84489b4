#pragma once

// The LCM connection and channel names that every sgad process is configured with, as
// one base of the process configs (no dependency on LCM itself).

#include "common/transport/channels.h"
#include "common/transport/lcm_config.h"

namespace sgad {

/// The config keys `lcm` and `channels` of a process config. A process config derives
/// from it and lists VisitLink(a) first in its own Visit. Plain data; thread-safe to read.
struct NodeLink {
  LcmConfig lcm;      ///< the LCM connection
  Channels channels;  ///< channel names

  /// Lists `lcm` and `channels` for config loading (common/config/config.h).
  template <typename Archive>
  void VisitLink(Archive& a) {
    a.Field("lcm", lcm);
    a.Field("channels", channels);
  }
};

}  // namespace sgad
