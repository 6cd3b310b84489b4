#include "common/transport/process_config.h"

#include "sgad/process_config_t.hpp"

namespace sgad {

bool PublishProcessConfig(Transport& transport, const std::string& channel,
                          const std::string& process, const std::string& instance_id,
                          const std::string& yaml, int64_t seq) {
  process_config_t m{};
  m.utime = NowUtime();
  m.seq = seq;
  m.process = process;
  m.instance_id = instance_id;
  m.yaml = yaml;
  return transport.Publish(channel, m);
}

}  // namespace sgad
