// libFuzzer target: the strict config loader, YAML text to the config structs of the
// trainer, the policy service, the logger and the rollout runner. Whatever the text: a
// loaded config or an exception, never a crash or a sanitizer report.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "clients/rollout/rollout.h"
#include "common/config/config.h"
#include "logger/logger_config.h"
#include "model/policy_config.h"
#include "service/lcm/policy_node_config.h"

namespace {

template <typename Config>
void Load(const std::string& text) {
  try {
    const Config c = sgad::ParseConfig<Config>(text, "<fuzz>");
    (void)sgad::ConfigToYaml(c);
  } catch (const std::exception&) {
    // refused with a message: fine
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 4) {
    case 0: {
      Load<sgad::TrainingRunConfig>(text);
      try {
        const auto c = sgad::ParseConfig<sgad::TrainingRunConfig>(text, "<fuzz>");
        sgad::CheckPolicyConfig(c.policy);
      } catch (const std::exception&) {
      }
      break;
    }
    case 1: Load<sgad::PolicyNodeConfig>(text); break;
    case 2: Load<sgad::LoggerConfig>(text); break;
    default: Load<sgad::RolloutConfig>(text); break;
  }
  return 0;
}
