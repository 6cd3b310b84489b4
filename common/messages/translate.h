#pragma once

// The one place where LCM message types (lcmtypes/) and the plain structs of
// common/messages/messages.h meet. FromMessage checks what was decoded (sizes consistent
// with each other, known enum values) and throws std::invalid_argument naming the message
// type, the field and what was wrong; ToMessage checks the plain struct the same way, so
// an inconsistent message is never sent. PublishMessage / SubscribeMessages wrap the
// transport with these. All functions are thread-safe (no shared state).

#include <functional>
#include <string>
#include <utility>

#include "common/messages/messages.h"
#include "common/transport/transport.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_ack_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/sim_command_t.hpp"

namespace sgad {

/// Translates a decoded observation_t; throws std::invalid_argument if inconsistent.
Observation FromMessage(const observation_t& m);
/// Translates an observation; throws std::invalid_argument if inconsistent.
observation_t ToMessage(const Observation& o);

/// Translates a decoded action_chunk_t; throws std::invalid_argument if inconsistent.
ActionChunk FromMessage(const action_chunk_t& m);
/// Translates a chunk; throws std::invalid_argument if inconsistent.
action_chunk_t ToMessage(const ActionChunk& c);

/// Translates sampler settings (no checks: every value is representable).
SamplerSettings FromMessage(const sampler_settings_t& m);
/// Translates sampler settings.
sampler_settings_t ToMessage(const SamplerSettings& s);

/// Translates a decoded episode_event_t; throws std::invalid_argument if inconsistent.
EpisodeEvent FromMessage(const episode_event_t& m);
/// Translates an episode event; throws std::invalid_argument if inconsistent.
episode_event_t ToMessage(const EpisodeEvent& e);

/// Translates a decoded episode_ack_t; throws std::invalid_argument if inconsistent.
EpisodeAck FromMessage(const episode_ack_t& m);
/// Translates an acknowledgement; throws std::invalid_argument if inconsistent.
episode_ack_t ToMessage(const EpisodeAck& a);

/// Translates a decoded sim_command_t; throws std::invalid_argument if inconsistent.
SimCommand FromMessage(const sim_command_t& m);
/// Translates a simulator command; throws std::invalid_argument if inconsistent.
sim_command_t ToMessage(const SimCommand& c);

/// The LCM type of each plain message struct.
template <typename Plain>
struct LcmTypeOf;
/// observation_t carries an Observation.
template <>
struct LcmTypeOf<Observation> { using type = observation_t; };
/// action_chunk_t carries an ActionChunk.
template <>
struct LcmTypeOf<ActionChunk> { using type = action_chunk_t; };
/// episode_event_t carries an EpisodeEvent.
template <>
struct LcmTypeOf<EpisodeEvent> { using type = episode_event_t; };
/// episode_ack_t carries an EpisodeAck.
template <>
struct LcmTypeOf<EpisodeAck> { using type = episode_ack_t; };
/// sim_command_t carries a SimCommand.
template <>
struct LcmTypeOf<SimCommand> { using type = sim_command_t; };

/// Translates `message` and publishes it on `channel`. Throws std::invalid_argument for an
/// inconsistent message (nothing is sent); returns Transport::Publish's result otherwise.
/// Thread-safe as Transport::Publish is.
template <typename Plain>
bool PublishMessage(Transport& transport, const std::string& channel, const Plain& message) {
  return transport.Publish(channel, ToMessage(message));
}

/// Translates and encodes `message` for Transport::PublishBatch; throws like
/// PublishMessage.
template <typename Plain>
OutgoingMessage EncodeMessage(const std::string& channel, const Plain& message) {
  return Transport::Encode(channel, ToMessage(message));
}

/// Called with the reason when a message decodes but is inconsistent.
using InvalidMessageHandler = std::function<void(const std::string& reason, const MessageInfo&)>;

/// Subscribes `handler` to the plain messages of type Plain on `channel`. A message that
/// decodes but is inconsistent never reaches `handler`: it goes to `on_invalid` if given,
/// else it counts as a decode error of the subscription (the reason in
/// Transport::stats().last_error), like bytes that do not decode.
template <typename Plain>
SubscriptionId SubscribeMessages(Transport& transport, const std::string& channel,
                                 std::function<void(const Plain&, const MessageInfo&)> handler,
                                 const SubscribeOptions& options = {},
                                 InvalidMessageHandler on_invalid = {}) {
  using Lcm = typename LcmTypeOf<Plain>::type;
  return transport.Subscribe<Lcm>(
      channel,
      [handler = std::move(handler), on_invalid = std::move(on_invalid)](const Lcm& m,
                                                                          const MessageInfo& info) {
        Plain plain;
        try {
          plain = FromMessage(m);
        } catch (const std::invalid_argument& e) {
          if (!on_invalid) throw DecodeError(e.what());
          on_invalid(e.what(), info);
          return;
        }
        handler(plain, info);
      },
      options);
}

}  // namespace sgad
