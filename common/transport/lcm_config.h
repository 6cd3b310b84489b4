#pragma once

// The LCM connection settings shared by every process, as a config struct with no
// dependency on LCM itself (programs that only write configs include this alone).

#include <string>

#include "common/config/config.h"

namespace sgad {

/// LCM settings shared by every process. Plain data; thread-safe to read.
struct LcmConfig {
  /// Provider URL, e.g. "udpm://239.255.76.67:7667?ttl=1" or "memq://". Empty: the
  /// LCM_DEFAULT_URL environment variable, then LCM's default.
  std::string url;
  /// Messages buffered per subscription before LCM drops new ones (LCM's default is 30).
  int queue_capacity = 256;

  /// Lists the fields for config loading (common/config/config.h).
  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("url", url);
    a.Field("queue_capacity", queue_capacity, InRange(1, 1 << 20));
  }
};

}  // namespace sgad
