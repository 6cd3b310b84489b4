#pragma once

// The configuration of sgad-top, with no dependency on LCM: the LCM connection and
// channel names every process shares, and the monitor's own limits.

#include "common/config/config.h"
#include "common/transport/node_link.h"

namespace sgad {

/// The configuration of sgad-top. Plain data; thread-safe to read.
struct TopConfig : NodeLink {  // lcm, channels
  double refresh_s = 1.0;      ///< screen refresh (and plain-line) period, s
  double stale_after_s = 3.0;  ///< a process silent this long is marked stale, s
  double drop_after_s = 30.0;  ///< a process silent this long leaves the tables, s
  int max_policies = 32;       ///< policies tracked at once; heartbeats of others are counted only
  int max_simulators = 256;    ///< simulators tracked at once; messages of others are counted only
  int max_processes = 512;     ///< process configs remembered at once (every kind of process)

  /// Lists the fields for config loading (common/config/config.h).
  template <typename Archive>
  void Visit(Archive& a) {
    VisitLink(a);
    a.Field("refresh_s", refresh_s, InRange(0.05, 3600.0));
    a.Field("stale_after_s", stale_after_s, InRange(0.1, 86400.0));
    a.Field("drop_after_s", drop_after_s, InRange(0.1, 86400.0));
    a.Field("max_policies", max_policies, InRange(1, 4096));
    a.Field("max_simulators", max_simulators, InRange(1, 65536));
    a.Field("max_processes", max_processes, InRange(1, 65536));
  }
};

}  // namespace sgad
