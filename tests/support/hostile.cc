// sgad_test_hostile: sends the hostile packets of the wire findings to every process's
// channels: each string and array length of each message type patched to 0, -1, -2^31,
// 2^28, 2^31-1 and past its cap; a chunk of 2^26 rows with action_dim 0; and a
// well-formed episode of client "evil" whose last observation has obs_dim 0, with its END
// event. Then waits for a policy heartbeat published after the last packet and prints one
// JSON line: what it sent per channel and the heartbeat's counters. Test code only.

#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/json/json.h"
#include "common/transport/transport.h"
#include "tests/support/lcm_examples.h"

namespace {

struct Packet {
  std::string channel;
  std::vector<uint8_t> bytes;
};

void PutBig(std::vector<uint8_t>& bytes, size_t offset, int width, int64_t value) {
  for (int i = 0; i < width; ++i) {
    bytes[offset + static_cast<size_t>(i)] =
        static_cast<uint8_t>(static_cast<uint64_t>(value) >> (8 * (width - 1 - i)));
  }
}

template <typename Msg>
void AddVariants(const Msg& example, const std::string& channel, std::vector<Packet>* out) {
  const std::vector<uint8_t> good = sgad::EncodeExample(example);
  for (const sgad::WireLength& l : sgad::WireLengths(good.data(), good.size(), Msg::getHash(), Msg::getTypeName())) {
    for (int64_t v : {int64_t{0}, int64_t{-1}, int64_t{std::numeric_limits<int32_t>::min()}, int64_t{1} << 28,
                      int64_t{std::numeric_limits<int32_t>::max()}, int64_t{1} << 21}) {
      if (v == l.value) continue;
      std::vector<uint8_t> bad = good;
      PutBig(bad, l.offset, l.bytes, v);
      if (sgad::CheckWire(bad.data(), bad.size(), Msg::getHash(), Msg::getTypeName())) continue;
      out->push_back({channel, std::move(bad)});
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("sgad_test_hostile: sends hostile packets to every sgad channel");
  std::string url, client = "sim0";
  int rounds = 1;
  double rate = 500.0;
  app.add_option("--url", url, "LCM URL")->required();
  app.add_option("--client", client, "simulator client whose channels get the packets");
  app.add_option("--rounds", rounds, "times every packet is sent");
  app.add_option("--rate", rate, "packets per second");
  CLI11_PARSE(app, argc, argv);

  sgad::LcmConfig lcm;
  lcm.url = url;
  sgad::Transport transport(lcm);

  std::vector<Packet> packets;
  sgad::observation_t obs{};
  sgad::Fill(obs);
  obs.client_id = client;
  sgad::action_chunk_t chunk{};
  sgad::Fill(chunk);
  chunk.client_id = client;
  sgad::sim_command_t command{};
  sgad::Fill(command);
  command.command = sgad::sim_command_t::SHUTDOWN;  // were it to decode, it would stop them
  sgad::episode_event_t event{};
  sgad::Fill(event);
  event.client_id = client;
  sgad::policy_status_t status_example{};
  sgad::Fill(status_example);
  sgad::process_config_t config{};
  sgad::Fill(config);
  AddVariants(obs, "SGAD_OBS_" + client, &packets);
  AddVariants(chunk, "SGAD_ACT_" + client, &packets);
  AddVariants(command, "SGAD_SIM_CMD", &packets);
  AddVariants(event, "SGAD_EPISODE", &packets);
  AddVariants(status_example, "SGAD_POLICY_STATUS", &packets);
  AddVariants(config, "SGAD_CONFIG", &packets);
  {
    // 2^26 rows of nothing: lcm-gen would allocate 2^26 empty rows.
    sgad::action_chunk_t rows = chunk;
    rows.action_dim = 0;
    rows.actions.assign(static_cast<size_t>(rows.horizon), {});
    std::vector<uint8_t> bytes = sgad::EncodeExample(rows);
    for (const sgad::WireLength& l :
         sgad::WireLengths(bytes.data(), bytes.size(), sgad::action_chunk_t::getHash(), "action_chunk_t")) {
      if (l.field == "horizon") PutBig(bytes, l.offset, 4, int64_t{1} << 26);
    }
    packets.push_back({"SGAD_ACT_" + client, std::move(bytes)});
  }
  const size_t num_hostile = packets.size();

  std::map<std::string, int64_t> per_channel;
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = std::chrono::steady_clock::now();
  int64_t sent = 0;
  for (int r = 0; r < rounds; ++r) {
    for (const Packet& p : packets) {
      std::this_thread::sleep_until(next);
      transport.PublishRaw(p.channel, p.bytes.data(), p.bytes.size());
      ++per_channel[p.channel];
      ++sent;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    }
  }
  // A well-formed episode whose last observation has obs_dim 0, for the logger.
  for (int step = 0; step <= 3; ++step) {
    sgad::observation_t o{};
    sgad::Fill(o);
    o.client_id = "evil";
    o.episode_id = 0;
    o.step = step;
    o.seq = step;
    o.utime = sgad::NowUtime();
    o.done = step == 3;
    o.wants_chunk = false;
    o.action_dim = step == 0 ? 0 : 2;
    if (step == 0) o.action.clear();
    o.num_history = 0;  // no carried history, as before it existed
    o.history.clear();
    o.num_obs_keys = 0;  // unnamed, so only the sizes differ
    o.obs_keys.clear();
    o.obs_key_sizes.clear();
    if (step == 3) {
      o.obs_dim = 0;
      o.obs.clear();
    }
    transport.Publish("SGAD_OBS_evil", o);
  }
  sgad::episode_event_t end{};
  sgad::Fill(end);
  end.client_id = "evil";
  end.episode_id = 0;
  end.task = obs.task;
  end.utime = sgad::NowUtime();
  transport.Publish("SGAD_EPISODE", end);

  const int64_t after = sgad::NowUtime() + 1000000;
  bool have = false;
  sgad::policy_status_t status{};
  transport.Subscribe<sgad::policy_status_t>("SGAD_POLICY_STATUS",
                                             [&](const sgad::policy_status_t& m, const sgad::MessageInfo&) {
                                               if (m.utime > after) {
                                                 status = m;
                                                 have = true;
                                               }
                                             });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!have && std::chrono::steady_clock::now() < deadline) transport.Handle(std::chrono::milliseconds(50));
  sgad::Json channels = sgad::Json::object();
  for (const auto& [c, n] : per_channel) channels[c] = n;
  std::printf("%s\n", sgad::JsonLine(sgad::Json{{"sent", sent},
                                                {"hostile", num_hostile},
                                                {"channels", channels},
                                                {"heartbeat", have},
                                                {"malformed", status.malformed},
                                                {"errors", status.errors}})
                          .c_str());
  return have ? 0 : 1;
}
