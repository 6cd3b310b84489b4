// libFuzzer target: the policy server's Submit and Serve path. The bytes are a stream of
// observations (client, episode, step, seq, sizes, values, h, flags) from a few clients;
// every one is submitted and pending decisions are served. Refusals are fine; a crash,
// a sanitizer report or a broken invariant is not.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "common/check/check.h"
#include "service/server/policy_server.h"
#include "tests/support/test_policies.h"

namespace {

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool done() const { return pos_ >= size_; }
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  int64_t Int(int bytes) {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | Byte();
    return static_cast<int64_t>(v);
  }
  double Value() {
    const uint8_t kind = Byte();
    if (kind == 0xff) return std::numeric_limits<double>::quiet_NaN();
    if (kind == 0xfe) return std::numeric_limits<double>::infinity();
    return (static_cast<double>(Int(2)) - 32768.0) / 100.0;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const sgad::Policy policy = sgad::testing::ServedTestPolicy();
  sgad::ServerConfig config;
  config.max_obs_age_s = 0;
  config.max_clients = 4;
  config.client_idle_s = 1;
  config.max_batch = 3;
  Reader r(data, size);
  const uint8_t sampler = r.Byte();
  config.sampler.name = sampler % 3 == 0 ? "random" : sampler % 3 == 1 ? "coherence" : "selfgad";
  sgad::PolicyServer server(config, policy);
  int64_t now = 1'700'000'000'000'000;
  for (int i = 0; i < 64 && !r.done(); ++i) {
    sgad::ObservationInput o;
    o.client_id = "c" + std::to_string(r.Byte() % 6);
    o.episode_id = r.Int(1) % 4 - 1;
    o.step = static_cast<int>(r.Int(1)) - 8;
    o.seq = r.Int(2) - 100;
    o.utime = now;
    const int dim = r.Byte() % 6;
    for (int k = 0; k < dim; ++k) o.obs.push_back(r.Value());
    o.action_horizon = static_cast<int>(r.Byte() % 12) - 2;
    const uint8_t flags = r.Byte();
    o.wants_chunk = flags & 1;
    o.done = flags & 2;
    if (flags & 4) {
      o.obs_keys = {"a", "b"};
      o.obs_key_sizes = {static_cast<int>(r.Byte() % 5) - 1, static_cast<int>(r.Byte() % 5)};
    }
    now += r.Int(3);
    (void)server.Submit(o, now);
    if (flags & 8 || server.pending() > 5) {
      while (server.pending() > 0) {
        for (const sgad::ChunkOutput& out : server.Serve(now)) {
          SGAD_DEMAND(out.result.chunk.allFinite());
          SGAD_DEMAND(out.action_horizon >= 1 && out.action_horizon <= server.max_action_horizon());
        }
      }
    }
  }
  while (server.pending() > 0) (void)server.Serve(now);
  return 0;
}
