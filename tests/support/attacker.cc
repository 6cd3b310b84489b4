// sgad_test_attack: an attacker on the LAN without the deployment key, for the
// authentication test. It sniffs the victim simulator's observations, chunks, commands
// and episode events (reading the payloads in front of their authentication trailers)
// and, for a while:
//   - answers every observation that asks for a chunk with a forged chunk, once without a
//     trailer and once sealed with a key of its own (a wrong MAC);
//   - re-sends every real chunk and every real command it sees, byte for byte (replays);
//   - publishes a forged SHUTDOWN to every simulator once the first real chunk was seen;
//   - publishes a forged END event (score 1, success) for every START event it sees;
//   - publishes forged observations of a client of its own (the policy must not serve it).
// Then it waits for a policy heartbeat and prints one JSON line: what it sent and the
// heartbeat's authentication counters. Test code only.

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/json/json.h"
#include "common/transport/auth.h"
#include "common/transport/transport.h"
#include "sgad/action_chunk_t.hpp"
#include "sgad/episode_event_t.hpp"
#include "sgad/observation_t.hpp"
#include "sgad/policy_status_t.hpp"
#include "sgad/sim_command_t.hpp"

namespace {

/// Decodes the message in front of a trailer (or the whole bytes): false if it does not.
template <typename Msg>
bool DecodePrefix(const uint8_t* data, size_t size, Msg* out) {
  return out->decode(data, 0, static_cast<int>(size)) > 0;
}

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("sgad_test_attack: forges and replays messages without the deployment key");
  std::string url, victim = "a", wrong_key;
  double seconds = 5.0;
  int max_each = 20;
  app.add_option("--url", url, "LCM URL")->required();
  app.add_option("--victim", victim, "client id of the simulator attacked");
  app.add_option("--wrong-key", wrong_key, "a key file that is not the deployment's (for wrong MACs)")->required();
  app.add_option("--seconds", seconds, "how long to attack after the first observation");
  app.add_option("--max-each", max_each, "at most this many messages of each kind");
  CLI11_PARSE(app, argc, argv);

  sgad::LcmConfig plain_config;
  plain_config.url = url;
  sgad::Transport plain(plain_config);  // sniffs and sends without a trailer, or replays verbatim
  sgad::AuthSealer wrong(sgad::LoadAuthKey(wrong_key));

  int64_t forged_chunks = 0, wrong_mac_chunks = 0, replayed_chunks = 0, replayed_commands = 0,
          shutdowns = 0, forged_ends = 0, forged_observations = 0;
  bool attacking = false, seen_chunk = false;
  const std::string obs_channel = "SGAD_OBS_" + victim, act_channel = "SGAD_ACT_" + victim;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> replays;  // captured, sent once each

  sgad::SubscribeOptions raw;
  plain.SubscribeRaw(obs_channel, [&](const uint8_t* data, size_t size, const sgad::MessageInfo&) {
    sgad::observation_t o;
    if (!DecodePrefix(data, size, &o)) return;
    attacking = true;
    if (!o.wants_chunk || forged_chunks >= max_each) return;
    sgad::action_chunk_t c{};
    c.utime = sgad::NowUtime();
    c.seq = 1000000 + forged_chunks;
    c.client_id = o.client_id;
    c.episode_id = o.episode_id;
    c.obs_seq = o.seq;
    c.obs_step = o.step;
    c.horizon = 16;
    c.action_dim = 2;
    c.start_index = 1;
    c.actions.assign(16, std::vector<double>(2, 7.0));  // drive the agent into a corner
    c.sampler.name = "random";
    c.num_candidates = 1;
    c.candidate_distance = {0.0};
    c.chosen_index = 0;
    const std::vector<uint8_t> bytes = Encode(c);
    plain.PublishRaw(act_channel, bytes.data(), bytes.size());
    ++forged_chunks;
    std::vector<uint8_t> sealed;
    wrong.Seal(act_channel, bytes.data(), bytes.size(), sgad::NowUtime(), sealed);
    plain.PublishRaw(act_channel, sealed.data(), sealed.size());
    ++wrong_mac_chunks;
  }, raw);
  plain.SubscribeRaw(act_channel, [&](const uint8_t* data, size_t size, const sgad::MessageInfo&) {
    sgad::action_chunk_t c;
    if (!DecodePrefix(data, size, &c) || c.seq >= 1000000) return;  // ours: not a real chunk
    if (!sgad::HasAuthTrailer(data, size)) return;                  // our own unsealed forgery
    seen_chunk = true;
    replays.emplace_back(act_channel, std::vector<uint8_t>(data, data + size));
  }, raw);
  plain.SubscribeRaw("SGAD_SIM_CMD", [&](const uint8_t* data, size_t size, const sgad::MessageInfo&) {
    sgad::sim_command_t m;
    if (!DecodePrefix(data, size, &m) || !sgad::HasAuthTrailer(data, size)) return;
    replays.emplace_back("SGAD_SIM_CMD", std::vector<uint8_t>(data, data + size));
  }, raw);
  plain.SubscribeRaw("SGAD_EPISODE", [&](const uint8_t* data, size_t size, const sgad::MessageInfo&) {
    sgad::episode_event_t e;
    if (!DecodePrefix(data, size, &e) || e.client_id != victim || e.event != sgad::episode_event_t::START) return;
    if (!sgad::HasAuthTrailer(data, size) || forged_ends >= max_each) return;
    sgad::episode_event_t end = e;
    end.utime = sgad::NowUtime();
    end.seq = e.seq + 1;
    end.event = sgad::episode_event_t::END;
    end.num_steps = 40;
    end.score = 1.0;
    end.success = true;
    const std::vector<uint8_t> bytes = Encode(end);
    plain.PublishRaw("SGAD_EPISODE", bytes.data(), bytes.size());
    ++forged_ends;
  }, raw);
  bool have_status = false;
  int64_t status_after = 0;
  sgad::policy_status_t status{};
  plain.SubscribeRaw("SGAD_POLICY_STATUS", [&](const uint8_t* data, size_t size, const sgad::MessageInfo&) {
    sgad::policy_status_t s;
    if (DecodePrefix(data, size, &s) && s.utime > status_after && status_after > 0) {
      status = s;
      have_status = true;
    }
  }, raw);

  using Clock = std::chrono::steady_clock;
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (!attacking && Clock::now() < give_up) plain.Handle(std::chrono::milliseconds(20));
  if (!attacking) {
    std::fprintf(stderr, "sgad_test_attack: no observation from '%s' seen\n", victim.c_str());
    return 1;
  }
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  while (Clock::now() < end) {
    plain.Handle(std::chrono::milliseconds(5));
    for (const auto& [channel, bytes] : replays) {
      int64_t& sent = channel == act_channel ? replayed_chunks : replayed_commands;
      if (sent >= max_each) continue;
      plain.PublishRaw(channel, bytes.data(), bytes.size());
      ++sent;
    }
    replays.clear();
    if (seen_chunk && shutdowns == 0) {
      sgad::sim_command_t cmd{};
      cmd.utime = sgad::NowUtime();
      cmd.seq = 0;
      cmd.client_id = "*";
      cmd.command = sgad::sim_command_t::SHUTDOWN;
      const std::vector<uint8_t> bytes = Encode(cmd);
      plain.PublishRaw("SGAD_SIM_CMD", bytes.data(), bytes.size());
      ++shutdowns;
    }
    if (forged_observations < max_each) {
      sgad::observation_t o{};
      o.utime = sgad::NowUtime();
      o.seq = forged_observations;
      o.client_id = "intruder";
      o.task = "push_t";
      o.obs_dim = 20;
      o.obs.assign(20, 100.0);
      o.wants_chunk = true;
      o.action_horizon = 1;
      const std::vector<uint8_t> bytes = Encode(o);
      plain.PublishRaw("SGAD_OBS_intruder", bytes.data(), bytes.size());
      ++forged_observations;
    }
  }
  // The first heartbeat published a second after the attack has counted all of it.
  status_after = sgad::NowUtime() + 1000000;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (!have_status && Clock::now() < deadline) plain.Handle(std::chrono::milliseconds(50));
  if (!have_status) {
    std::fprintf(stderr, "sgad_test_attack: no policy heartbeat\n");
    return 1;
  }
  std::printf("%s\n", sgad::JsonLine(sgad::Json{{"forged_chunks", forged_chunks},
                                                {"wrong_mac_chunks", wrong_mac_chunks},
                                                {"replayed_chunks", replayed_chunks},
                                                {"replayed_commands", replayed_commands},
                                                {"shutdowns", shutdowns},
                                                {"forged_ends", forged_ends},
                                                {"forged_observations", forged_observations},
                                                {"status_authenticated", status.authenticated},
                                                {"status_auth_missing", status.auth_missing},
                                                {"status_auth_bad_mac", status.auth_bad_mac},
                                                {"status_auth_replayed", status.auth_replayed},
                                                {"status_chunks_served", status.chunks_served},
                                                {"status_unknown_client", status.unknown_client},
                                                {"status_malformed", status.malformed}})
                          .c_str());
  return 0;
}
