#include "common/transport/link_probe.h"

#include <catch2/catch.hpp>

namespace sgad {

TEST_CASE("a probe run against an echo in the same process loses nothing", "[transport]") {
  LcmConfig config;
  config.url = "memq://";
  Transport transport(config);
  PingEcho echo(transport, "echo0");
  ProbeOptions options;
  options.sender_id = "probe0";
  options.responder_id = "echo0";
  options.count = 200;
  options.rate_hz = 5000;
  const ProbeReport r = RunProbe(transport, options);
  CHECK(r.connected);
  CHECK(r.sent == 200);
  CHECK(r.received == 200);
  CHECK(r.lost == 0);
  CHECK(r.duplicates == 0);
  CHECK(echo.echoed() >= 200);
  CHECK(r.rtt_p50_us <= r.rtt_p99_us);
  CHECK(r.ToJson().find("\"lost\":0") != std::string::npos);
}

TEST_CASE("a probe without a responder reports no connection", "[transport]") {
  LcmConfig config;
  config.url = "memq://";
  Transport transport(config);
  PingEcho echo(transport, "someone-else");
  ProbeOptions options;
  options.sender_id = "probe0";
  options.responder_id = "echo0";
  options.connect_timeout = std::chrono::milliseconds(200);
  const ProbeReport r = RunProbe(transport, options);
  CHECK_FALSE(r.connected);
  CHECK(r.sent == 0);
}

TEST_CASE("bad probe options are rejected", "[transport]") {
  LcmConfig config;
  config.url = "memq://";
  Transport transport(config);
  ProbeOptions options;
  options.count = 0;
  CHECK_THROWS_AS(RunProbe(transport, options), std::invalid_argument);
}

}  // namespace sgad
