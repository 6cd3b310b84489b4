#pragma once

// The settings of the policy service core, with no dependency on the policy, Eigen or
// LCM: programs that only write service configs include this alone.

#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "service/samplers/sampler_config.h"

namespace sgad {

/// Settings of one policy service. Plain data; thread-safe to read.
struct ServerConfig {
  std::string service_id = "policy0";  ///< name in status messages
  std::vector<std::string> clients;    ///< client ids served; empty: every client
  double max_obs_age_s = 1.0;          ///< observations older than this are stale (0: no check), s
  int max_batch = 64;                  ///< decisions evaluated in one batch, at most
  /// How long the oldest waiting decision may wait for the clients the service expects
  /// next (those answered since their last request) so they share its batch, us (0: serve
  /// whatever is pending at once).
  int64_t gather_max_us = 3000;
  /// Stop waiting for expected clients once no observation arrived for this long, us.
  int64_t gather_gap_us = 1000;
  /// Threads a batch is split across, by requests (each thread decides a contiguous
  /// share of at least 4 requests, once per batch); 0: one per core. Splitting never
  /// changes a chunk's bits.
  int threads = 0;
  int max_clients = 256;               ///< clients with state at once; a new one over it is refused
  double client_idle_s = 300;          ///< a client silent this long loses its state (0: never), s
  int64_t seed = 0;                    ///< base of every decision's seed
  SamplerConfig sampler;               ///< the sampler that chooses chunks

  /// Lists the fields for config loading.
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("service_id", service_id);
    a.Field("clients", clients);
    a.Field("max_obs_age_s", max_obs_age_s, AtLeast(0.0));
    a.Field("max_batch", max_batch, InRange(1, 4096));
    a.Field("gather_max_us", gather_max_us, InRange<int64_t>(0, 1000000));
    a.Field("gather_gap_us", gather_gap_us, InRange<int64_t>(0, 1000000));
    a.Field("threads", threads, InRange(0, 64));
    a.Field("max_clients", max_clients, InRange(1, 65536));
    a.Field("client_idle_s", client_idle_s, InRange(0.0, 1e7));
    a.Field("seed", seed);
    a.Field("sampler", sampler);
  }
};

}  // namespace sgad
