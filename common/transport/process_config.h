#pragma once

// Every sgad process publishes its effective config (process_config_t) so the logger can
// store it beside the data it records.

#include <cstdint>
#include <string>

#include "common/transport/transport.h"

namespace sgad {

/// Publishes `yaml`, the effective config of `process` (e.g. "sgad-sim") instance
/// `instance_id`, on `channel` with sequence number `seq`. Returns false if LCM refused it.
/// Thread-safety as Transport::Publish.
bool PublishProcessConfig(Transport& transport, const std::string& channel,
                          const std::string& process, const std::string& instance_id,
                          const std::string& yaml, int64_t seq);

}  // namespace sgad
