// libFuzzer target: the schema check and decode of every sgad message type. The first
// byte picks the type, the rest is the message. Whatever the bytes: no crash, no
// sanitizer report; a message the schema check passes decodes with lcm-gen's decoder to
// exactly its size, and translates to the plain struct or is refused with
// std::invalid_argument.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "common/check/check.h"
#include "common/messages/translate.h"
#include "common/transport/wire_check.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_ack_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/ping_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"
#include "sgad/sampler_settings_t.hpp"
#include "sgad/sim_command_t.hpp"

namespace {

// Types without a plain struct (status, config, ping) only decode.
template <typename Msg>
void Translate(const Msg&, long) {}

template <typename Msg>
auto Translate(const Msg& m, int) -> decltype(sgad::FromMessage(m), void()) {
  try {
    (void)sgad::FromMessage(m);
  } catch (const std::invalid_argument&) {
    // refused: an inconsistent message, as it should be
  }
}

template <typename Msg>
void One(const uint8_t* data, size_t size) {
  if (!sgad::CheckWire(data, size, Msg::getHash(), Msg::getTypeName())) return;
  Msg m;
  const int used = m.decode(data, 0, static_cast<int>(size));
  SGAD_DEMAND(used >= 0 && static_cast<size_t>(used) == size);
  Translate(m, 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t* msg = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 9) {
    case 0: One<sgad::observation_t>(msg, n); break;
    case 1: One<sgad::action_chunk_t>(msg, n); break;
    case 2: One<sgad::sampler_settings_t>(msg, n); break;
    case 3: One<sgad::episode_event_t>(msg, n); break;
    case 4: One<sgad::sim_command_t>(msg, n); break;
    case 5: One<sgad::policy_status_t>(msg, n); break;
    case 6: One<sgad::process_config_t>(msg, n); break;
    case 7: One<sgad::ping_t>(msg, n); break;
    default: One<sgad::episode_ack_t>(msg, n); break;
  }
  return 0;
}
