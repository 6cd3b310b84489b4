#include "common/transport/link_probe.h"

#include <algorithm>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "common/json/json.h"
#include "common/stats/stats.h"
#include "sgad/ping_t.hpp"

namespace sgad {

PingEcho::PingEcho(Transport& transport, std::string responder_id)
    : transport_(transport), id_(std::move(responder_id)) {
  subscription_ = transport_.Subscribe<ping_t>(kPingChannel, [this](const ping_t& probe,
                                                                    const MessageInfo&) {
    ping_t reply = probe;
    reply.reply_utime = NowUtime();
    reply.responder = id_;
    if (transport_.Publish(kPongChannel, reply)) ++echoed_;
  });
}

PingEcho::~PingEcho() { transport_.Unsubscribe(subscription_); }

std::string ProbeReport::ToJson() const {
  return JsonLine(Json{{"connected", connected},
                       {"sent", sent},
                       {"received", received},
                       {"lost", lost},
                       {"duplicates", duplicates},
                       {"out_of_order", out_of_order},
                       {"rtt_p50_us", rtt_p50_us},
                       {"rtt_p99_us", rtt_p99_us},
                       {"rtt_max_us", rtt_max_us}});
}

namespace {

/// Warm-up probes carry negative sequence numbers and are not counted.
constexpr int64_t kWarmupSeq = -1;

}  // namespace

ProbeReport RunProbe(Transport& transport, const ProbeOptions& options) {
  if (options.count < 1) throw std::invalid_argument("probe count must be >= 1");
  if (!(options.rate_hz > 0.0)) throw std::invalid_argument("probe rate must be > 0 Hz");
  if (options.payload_bytes < 0 || options.payload_bytes > 65000) {
    throw std::invalid_argument("probe payload must be 0..65000 bytes");
  }
  using Clock = std::chrono::steady_clock;
  ProbeReport report;
  std::vector<char> seen(static_cast<size_t>(options.count), 0);
  std::vector<int64_t> rtts;
  int64_t highest_seen = -1;
  bool warm = false;

  const SubscriptionId sub = transport.Subscribe<ping_t>(
      kPongChannel, [&](const ping_t& echo, const MessageInfo& info) {
        if (echo.sender != options.sender_id) return;
        if (!options.responder_id.empty() && echo.responder != options.responder_id) return;
        if (echo.seq == kWarmupSeq) {
          warm = true;
          return;
        }
        if (echo.seq < 0 || echo.seq >= options.count) return;
        char& s = seen[static_cast<size_t>(echo.seq)];
        if (s) {
          ++report.duplicates;
          return;
        }
        s = 1;
        ++report.received;
        if (echo.seq < highest_seen) ++report.out_of_order;
        highest_seen = std::max(highest_seen, echo.seq);
        rtts.push_back(info.recv_utime - echo.utime);
      });

  ping_t probe;
  probe.sender = options.sender_id;
  probe.reply_utime = 0;
  probe.payload_size = options.payload_bytes;
  probe.payload.assign(static_cast<size_t>(options.payload_bytes), 0xa5);

  // Warm-up: repeat a probe until a responder answers, so no counted probe is sent
  // before the other side has subscribed.
  const auto connect_deadline = Clock::now() + options.connect_timeout;
  while (!warm && Clock::now() < connect_deadline) {
    probe.seq = kWarmupSeq;
    probe.utime = NowUtime();
    transport.Publish(kPingChannel, probe);
    transport.Handle(std::chrono::milliseconds(50));
  }
  report.connected = warm;
  if (warm) {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options.rate_hz));
    auto next = Clock::now();
    for (int i = 0; i < options.count; ++i) {
      probe.seq = i;
      probe.utime = NowUtime();
      transport.Publish(kPingChannel, probe);
      ++report.sent;
      next += period;
      while (Clock::now() < next) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now());
        transport.Handle(std::max(left, std::chrono::milliseconds(0)));
      }
    }
    const auto drain_deadline = Clock::now() + options.drain_timeout;
    while (report.received < report.sent && Clock::now() < drain_deadline) {
      transport.Handle(std::chrono::milliseconds(20));
    }
  }
  transport.Unsubscribe(sub);
  report.lost = report.sent - report.received;
  report.rtt_p50_us = Quantile(rtts, 0.50);
  report.rtt_p99_us = Quantile(rtts, 0.99);
  report.rtt_max_us = rtts.empty() ? 0 : *std::max_element(rtts.begin(), rtts.end());
  return report;
}

}  // namespace sgad
