// udpm between processes and hosts, inside private network namespaces (DESIGN §6).

#include <signal.h>

#include <algorithm>
#include <string>

#include <catch2/catch.hpp>

#include "tests/support/netns_lab.h"

namespace sgad::testing {
namespace {

const std::string kPing = std::string(SGAD_BINARY_DIR) + "/bin/sgad-ping";
constexpr const char* kUrlTtl0 = "udpm://239.255.76.67:7667?ttl=0";
constexpr const char* kUrlTtl1 = "udpm://239.255.76.67:7667?ttl=1";

std::vector<std::string> Echo(const std::string& url, const std::string& id) {
  return {kPing, "--set", "lcm.url=" + std::string(url), "echo", "--id", id, "--duration", "60"};
}

// Probes at 100 Hz: every process of a LAN receives every probe and every echo, so at the
// default 500 Hz each probe of the two-host test is sent 2000 echoes a second, and one
// descheduled for about a tenth of a second (a loaded CI machine, the sanitizer build)
// lost some to full receive buffers. At 100 Hz it tolerates five times longer.
std::vector<std::string> Probe(const std::string& url, const std::string& id,
                               const std::string& responder, int count) {
  return {kPing, "--set", "lcm.url=" + std::string(url), "probe", "--id", id,
          "--responder", responder, "--count", std::to_string(count), "--rate", "100",
          "--json"};
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("two processes on one private host exchange messages over udpm ttl=0",
          "[netns]") {
  NetLab lab;
  lab.AddHost("host");
  lab.Spawn("host", Echo(kUrlTtl0, "echo-host"));
  std::string out;
  const int rc = lab.Run("host", Probe(kUrlTtl0, "probe-host", "echo-host", 300), &out);
  INFO(out);
  CHECK(rc == 0);
  CHECK(Contains(out, "\"sent\":300,\"received\":300,\"lost\":0,\"duplicates\":0"));
}

TEST_CASE("two hosts on a bridged LAN exchange messages both ways over udpm ttl=1",
          "[netns]") {
  NetLab lab;
  lab.AddHost("alpha");
  lab.AddHost("beta");
  lab.ConnectLan({"alpha", "beta"});
  CHECK(lab.Address("alpha") != lab.Address("beta"));

  lab.Spawn("alpha", Echo(kUrlTtl1, "echo-alpha"));
  lab.Spawn("beta", Echo(kUrlTtl1, "echo-beta"));
  // Each host probes the echo of the other one, at the same time.
  LabProcess& a = lab.Spawn("alpha", Probe(kUrlTtl1, "probe-alpha", "echo-beta", 300));
  LabProcess& b = lab.Spawn("beta", Probe(kUrlTtl1, "probe-beta", "echo-alpha", 300));
  const int rc_a = a.Wait(std::chrono::seconds(30));
  const int rc_b = b.Wait(std::chrono::seconds(30));
  INFO("alpha: " << a.Output());
  INFO("beta: " << b.Output());
  CHECK(rc_a == 0);
  CHECK(rc_b == 0);
  CHECK(Contains(a.Output(), "\"sent\":300,\"received\":300,\"lost\":0"));
  CHECK(Contains(b.Output(), "\"sent\":300,\"received\":300,\"lost\":0"));
}

TEST_CASE("with ttl=0, multicast does not leave the host", "[netns]") {
  NetLab lab;
  lab.AddHost("alpha");
  lab.AddHost("beta");
  lab.ConnectLan({"alpha", "beta"});
  lab.Spawn("beta", Echo(kUrlTtl0, "echo-beta"));
  std::string out;
  std::vector<std::string> probe = Probe(kUrlTtl0, "probe-alpha", "echo-beta", 10);
  probe.insert(probe.end(), {"--connect-timeout", "1"});
  const int rc = lab.Run("alpha", probe, &out);
  INFO(out);
  CHECK(rc == 1);
  CHECK(Contains(out, "\"connected\":false"));
}

TEST_CASE("a host without a multicast route gets a clear error", "[netns]") {
  NetLab lab;
  const std::string ns = lab.AddHost("host");
  REQUIRE(RunCommand({"ip", "-n", ns, "route", "del", "224.0.0.0/4", "dev", "lo"}) == 0);
  std::string out;
  const int rc = lab.Run("host", Probe(kUrlTtl0, "p", "e", 1), &out);
  CHECK(rc == 2);
  CHECK(Contains(out, "multicast route"));
}

TEST_CASE("subscription queues hold their capacity and publish lanes deliver over udpm", "[netns]") {
  NetLab lab;
  lab.AddHost("host");
  std::string out;
  const int rc = lab.Run("host",
                         {"env", std::string("LCM_DEFAULT_URL=") + kUrlTtl0,
                          std::string(SGAD_BINARY_DIR) + "/tests/transport_test", "[.udpm]"},
                         &out);
  INFO(out);
  CHECK(rc == 0);
  CHECK(Contains(out, "All tests passed"));
}

TEST_CASE("a lab removes its namespaces and processes even when a test fails", "[netns]") {
  std::vector<std::string> names;
  pid_t pid = -1;
  try {
    NetLab lab;
    lab.AddHost("a");
    lab.AddHost("b");
    lab.ConnectLan({"a", "b"});
    names = lab.Namespaces();
    pid = lab.Spawn("a", {"sleep", "600"}).pid();
    REQUIRE(names.size() == 3);
    throw std::runtime_error("simulated test failure");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "simulated test failure");
  }
  const std::vector<std::string> left = NetLab::ListNamespaces();
  for (const std::string& n : names) {
    CHECK(std::find(left.begin(), left.end(), n) == left.end());
  }
  CHECK(kill(pid, 0) != 0);
}

}  // namespace sgad::testing
