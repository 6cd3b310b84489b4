// Round trips of every sgad LCM message type: encode, decode, equal fields, fingerprint,
// and rejection of garbage, truncated and foreign bytes.

#include <cstring>
#include <random>
#include <tuple>

#include <catch2/catch.hpp>

#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/ping_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "sgad/process_config_t.hpp"
#include "sgad/sampler_settings_t.hpp"
#include "sgad/sim_command_t.hpp"
#include "tests/support/lcm_examples.h"

namespace sgad {
namespace {

using AllTypes = std::tuple<observation_t, action_chunk_t, sampler_settings_t, episode_event_t,
                            sim_command_t, policy_status_t, process_config_t, ping_t, episode_ack_t>;

// ---- Field-by-field equality --------------------------------------------------------

bool Equal(const sampler_settings_t& a, const sampler_settings_t& b) {
  return a.name == b.name && a.scheduler == b.scheduler &&
         a.inference_steps == b.inference_steps && a.num_samples == b.num_samples &&
         a.beta == b.beta && a.ema_lambda == b.ema_lambda && a.decay == b.decay &&
         a.action_horizon == b.action_horizon;
}

bool Equal(const observation_t& a, const observation_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id &&
         a.task == b.task && a.episode_id == b.episode_id && a.episode_seed == b.episode_seed &&
         a.step == b.step && a.num_obs_keys == b.num_obs_keys && a.obs_keys == b.obs_keys &&
         a.obs_key_sizes == b.obs_key_sizes &&
         a.sim_utime == b.sim_utime && a.obs_dim == b.obs_dim && a.obs == b.obs &&
         a.reward == b.reward && a.success == b.success && a.done == b.done &&
         a.wants_chunk == b.wants_chunk && a.delay_steps == b.delay_steps &&
         a.action_dim == b.action_dim && a.action == b.action &&
         a.held == b.held && a.state_dim == b.state_dim && a.state == b.state &&
         a.drift_dim == b.drift_dim && a.drift_offset == b.drift_offset &&
         a.drift_velocity == b.drift_velocity && a.num_history == b.num_history &&
         a.history == b.history;
}

bool Equal(const episode_ack_t& a, const episode_ack_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.sender == b.sender && a.client_id == b.client_id &&
         a.episode_id == b.episode_id && a.num_missing == b.num_missing &&
         a.missing_steps == b.missing_steps;
}

bool Equal(const action_chunk_t& a, const action_chunk_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id &&
         a.episode_id == b.episode_id && a.obs_seq == b.obs_seq && a.obs_step == b.obs_step &&
         a.horizon == b.horizon && a.action_dim == b.action_dim &&
         a.start_index == b.start_index && a.actions == b.actions && Equal(a.sampler, b.sampler) &&
         a.num_candidates == b.num_candidates && a.candidate_distance == b.candidate_distance &&
         a.chosen_index == b.chosen_index && a.latency_us == b.latency_us;
}

bool Equal(const episode_event_t& a, const episode_event_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id &&
         a.task == b.task && a.episode_id == b.episode_id && a.event == b.event &&
         a.seed == b.seed && a.num_steps == b.num_steps && a.score == b.score &&
         a.success == b.success && a.late_chunks == b.late_chunks && a.held_steps == b.held_steps &&
         a.chunks_accepted == b.chunks_accepted && a.chunks_refused == b.chunks_refused &&
         a.delay_steps_mean == b.delay_steps_mean && a.delay_steps_max == b.delay_steps_max &&
         a.diverged == b.diverged;
}

bool Equal(const sim_command_t& a, const sim_command_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.client_id == b.client_id &&
         a.command == b.command && a.seed == b.seed && a.num_overrides == b.num_overrides &&
         a.overrides == b.overrides;
}

bool Equal(const policy_status_t& a, const policy_status_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.service_id == b.service_id &&
         a.uptime_us == b.uptime_us && a.num_clients == b.num_clients && a.clients == b.clients &&
         a.client_delay_steps == b.client_delay_steps &&
         a.chunks_served == b.chunks_served && a.latency_p50_us == b.latency_p50_us &&
         a.latency_p99_us == b.latency_p99_us && a.queue_depth == b.queue_depth &&
         a.malformed == b.malformed && a.stale == b.stale && a.out_of_order == b.out_of_order &&
         a.unknown_client == b.unknown_client && a.errors == b.errors;
}

bool Equal(const process_config_t& a, const process_config_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.process == b.process &&
         a.instance_id == b.instance_id && a.yaml == b.yaml;
}

bool Equal(const ping_t& a, const ping_t& b) {
  return a.utime == b.utime && a.seq == b.seq && a.sender == b.sender &&
         a.reply_utime == b.reply_utime && a.responder == b.responder &&
         a.payload_size == b.payload_size && a.payload == b.payload;
}

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> bytes(m.getEncodedSize());
  REQUIRE(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  return bytes;
}

uint64_t ReadFingerprint(const std::vector<uint8_t>& bytes) {
  uint64_t h = 0;
  for (int i = 0; i < 8; ++i) h = (h << 8) | bytes[i];
  return h;
}

}  // namespace

TEMPLATE_LIST_TEST_CASE("every message type round-trips", "[lcmtypes]", AllTypes) {
  TestType original;
  Fill(original);
  const std::vector<uint8_t> bytes = Encode(original);

  TestType decoded;
  REQUIRE(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  CHECK(Equal(original, decoded));
  CHECK(Encode(decoded) == bytes);

  // The encoding starts with the type's fingerprint, which covers nested types.
  CHECK(ReadFingerprint(bytes) == static_cast<uint64_t>(TestType::getHash()));
  CHECK(std::string(TestType::getTypeName()).size() > 2);
}

TEMPLATE_LIST_TEST_CASE("garbage and truncated bytes are rejected", "[lcmtypes]", AllTypes) {
  TestType original;
  Fill(original);
  std::vector<uint8_t> bytes = Encode(original);

  TestType decoded;
  // Truncated anywhere after the fingerprint.
  for (size_t n : {size_t{0}, size_t{4}, size_t{8}, bytes.size() / 2, bytes.size() - 1}) {
    CHECK(decoded.decode(bytes.data(), 0, static_cast<int>(n)) < 0);
  }
  // A corrupted fingerprint.
  std::vector<uint8_t> bad = bytes;
  bad[3] ^= 0x5a;
  CHECK(decoded.decode(bad.data(), 0, static_cast<int>(bad.size())) < 0);
  // Random bytes.
  std::mt19937_64 rng(1234);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<uint8_t> noise(bytes.size());
    for (auto& b : noise) b = static_cast<uint8_t>(rng());
    CHECK(decoded.decode(noise.data(), 0, static_cast<int>(noise.size())) < 0);
  }
}

TEST_CASE("messages of one type do not decode as another", "[lcmtypes]") {
  observation_t obs{};
  Fill(obs);
  const std::vector<uint8_t> bytes = Encode(obs);
  action_chunk_t chunk;
  CHECK(chunk.decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0);
  ping_t ping;
  CHECK(ping.decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0);
}

TEST_CASE("every .lcm struct is covered by these tests", "[lcmtypes]") {
  CHECK(std::tuple_size<AllTypes>::value == SGAD_LCM_STRUCT_COUNT);
}

}  // namespace sgad
