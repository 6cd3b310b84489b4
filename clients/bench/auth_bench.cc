#include "clients/bench/auth_bench.h"

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include <fmt/format.h>

#include "common/check/check.h"
#include "common/json/json.h"
#include "common/transport/auth.h"
#include "common/transport/transport.h"

namespace sgad {
namespace {

/// This thread's CPU time: the cost of the work itself, whatever else runs on the machine.
struct Clock {
  using duration = std::chrono::nanoseconds;
  using time_point = std::chrono::time_point<Clock, duration>;
  static time_point now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return time_point(duration(static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec));
  }
};
constexpr int kBatch = 1000;  // messages sealed, then opened, per timed round

double MicrosPer(Clock::duration d, int64_t n) {
  return std::chrono::duration<double, std::micro>(d).count() / static_cast<double>(n);
}

/// memq publish + Handle per message of `size` bytes, through a Transport opened with
/// `config`, microseconds per message.
double TransportCost(const LcmConfig& config, int size, int messages) {
  Transport t(config);
  int64_t got = 0;
  SubscribeOptions options;
  options.queue_capacity = kBatch + 16;
  t.SubscribeRaw("SGAD_BENCH_AUTH", [&](const uint8_t*, size_t, const MessageInfo&) { ++got; }, options);
  const std::vector<uint8_t> payload(static_cast<size_t>(size), 0x5a);
  Clock::duration spent{};
  int sent = 0;
  while (sent < messages) {
    const int n = std::min(kBatch, messages - sent);
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) t.PublishRaw("SGAD_BENCH_AUTH", payload.data(), payload.size());
    while (got < sent + n) {
      if (t.Handle(std::chrono::milliseconds(100), n) == 0) break;
    }
    spent += Clock::now() - t0;
    sent += n;
  }
  SGAD_DEMAND(got == messages);
  return MicrosPer(spent, messages);
}

}  // namespace

std::string AuthBenchRow::ToJson() const {
  return JsonLine(Json{{"bench", "auth"},
                       {"bytes", bytes},
                       {"seal_us", RoundTo(seal_us, 3)},
                       {"open_us", RoundTo(open_us, 3)},
                       {"total_us", RoundTo(seal_us + open_us, 3)},
                       {"transport_plain_us", RoundTo(transport_plain_us, 3)},
                       {"transport_keyed_us", RoundTo(transport_keyed_us, 3)},
                       {"overhead_us", RoundTo(transport_keyed_us - transport_plain_us, 3)}});
}

std::vector<AuthBenchRow> RunAuthBench(const AuthBenchOptions& options) {
  SGAD_THROW_UNLESS(!options.sizes.empty(), "auth bench: no message sizes to measure");
  SGAD_THROW_UNLESS(options.messages >= 1,
                    fmt::format("auth bench: --messages must be >= 1, not {}", options.messages));
  for (int size : options.sizes) {
    SGAD_THROW_UNLESS(size >= 0 && size <= 60000,
                      fmt::format("auth bench: message size {} is not in 0..60000 bytes", size));
  }
  // A key file for the transports, removed at the end.
  const std::filesystem::path key_path =
      std::filesystem::temp_directory_path() / fmt::format("sgad_bench_auth_{}.key", getpid());
  std::filesystem::remove(key_path);
  WriteAuthKeyFile(key_path.string(), false);
  const AuthKey key = LoadAuthKey(key_path.string());

  std::vector<AuthBenchRow> rows;
  try {
    for (int size : options.sizes) {
      AuthBenchRow row;
      row.bytes = size;
      AuthSealer sealer(key);
      AuthVerifier verifier(key, 2000000, 256);
      const std::vector<uint8_t> payload(static_cast<size_t>(size), 0xa5);
      std::vector<std::vector<uint8_t>> sealed(kBatch);
      Clock::duration seal{}, open{};
      int done = 0;
      while (done < options.messages) {
        const int n = std::min(kBatch, options.messages - done);
        const int64_t now = NowUtime();
        const auto t0 = Clock::now();
        for (int i = 0; i < n; ++i) sealer.Seal("SGAD_ACT_bench", payload.data(), payload.size(), now, sealed[i]);
        const auto t1 = Clock::now();
        for (int i = 0; i < n; ++i) {
          size_t out = 0;
          const AuthReject r = verifier.Open("SGAD_ACT_bench", sealed[i].data(), sealed[i].size(), now, &out);
          SGAD_DEMAND(r == AuthReject::kNone);
        }
        const auto t2 = Clock::now();
        seal += t1 - t0;
        open += t2 - t1;
        done += n;
      }
      row.seal_us = MicrosPer(seal, options.messages);
      row.open_us = MicrosPer(open, options.messages);
      LcmConfig plain;
      plain.url = "memq://";
      row.transport_plain_us = TransportCost(plain, size, options.messages);
      LcmConfig keyed = plain;
      keyed.key_file = key_path.string();
      row.transport_keyed_us = TransportCost(keyed, size, options.messages);
      rows.push_back(row);
    }
  } catch (...) {
    std::filesystem::remove(key_path);
    throw;
  }
  std::filesystem::remove(key_path);
  return rows;
}

void PrintAuthBench(const std::vector<AuthBenchRow>& rows, bool json, std::ostream& out) {
  for (const AuthBenchRow& r : rows) {
    if (json) {
      out << r.ToJson() << "\n";
    } else {
      out << fmt::format("{:>5} B: seal {:.2f} us + open {:.2f} us = {:.2f} us per message; memq transport "
                         "{:.2f} us plain, {:.2f} us keyed (+{:.2f} us)\n",
                         r.bytes, r.seal_us, r.open_us, r.seal_us + r.open_us, r.transport_plain_us,
                         r.transport_keyed_us, r.transport_keyed_us - r.transport_plain_us);
    }
  }
}

}  // namespace sgad
