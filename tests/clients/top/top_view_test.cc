// sgad-top's screen, plain lines and JSON lines for chosen snapshots.

#include "clients/top/top_view.h"

#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

PolicyRow Policy(const std::string& id) {
  PolicyRow p;
  p.id = id;
  p.age_s = 0.4;
  p.uptime_s = 185;
  p.client_count = 2;
  p.clients = {"sim0", "sim1"};
  p.chunks_served = 1234;
  p.chunk_rate = 19.96;
  p.batch_rate = 10;
  p.latency_p50_ms = 0.41;
  p.latency_p99_ms = 1.25;
  p.queue_depth = 1;
  p.batches = 600;
  p.batch_p50 = 1;
  p.batch_p90 = 2;
  p.batch_max = 2;
  p.rejections = {{"malformed", 0}, {"stale", 3}, {"out_of_order", 0}, {"unknown_client", 0}, {"errors", 0}};
  p.auth_rejections = {{"missing", 0}, {"bad_mac", 7}, {"replayed", 0}, {"too_old", 0}, {"clock_skew", 0}};
  p.authenticated = true;
  p.heartbeats = 10;
  p.sampler = "selfgad";
  return p;
}

SimRow Sim(const std::string& id, int step) {
  SimRow s;
  s.id = id;
  s.state = "run";
  s.task = "push_t";
  s.clock = "realtime";
  s.sampler = "selfgad";
  s.episode = 4;
  s.seed = 104;
  s.step = step;
  s.action_horizon = 8;
  s.held = 2;
  s.late = 1;
  s.chunks = 9;
  s.delay = 1;
  s.delay_max = 3;
  s.rtt_ms = 2.5;
  s.score = 0.5;
  s.success = false;
  s.episodes_ended = 4;
  return s;
}

TopSnapshot Example(int sims) {
  TopSnapshot s;
  s.utime = 1'700'000'000'000'000;
  s.url = "udpm://239.255.76.67:7667?ttl=0";
  s.max_policies = 32;
  s.max_simulators = 256;
  s.received = 999;
  s.policies = {Policy("policy0")};
  for (int i = 0; i < sims; ++i) s.simulators.push_back(Sim("sim" + std::to_string(i), 10 + i));
  return s;
}

/// The whitespace-separated fields of `line`.
std::vector<std::string> Fields(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

/// The first line that starts with `prefix` ("" if none).
std::string LineStarting(const std::vector<std::string>& lines, const std::string& prefix) {
  for (const std::string& l : lines) {
    if (l.rfind(prefix, 0) == 0) return l;
  }
  return {};
}

}  // namespace

TEST_CASE("the screen holds a policy table and a simulator table with every column on a wide terminal",
          "[top]") {
  const std::vector<std::string> lines = RenderScreen(Example(2), 200, 40);
  const std::string header = LineStarting(lines, "POLICY ");
  CHECK(Fields(header) == std::vector<std::string>{"POLICY", "STATE", "CLI", "CHUNK/S", "P50MS", "P99MS",
                                                   "QUEUE", "BATCH", "50/90/MAX", "BATCH/S", "SAMPLER",
                                                   "UP", "AUTH", "ERRORS"});
  CHECK(Fields(LineStarting(lines, "policy0")) ==
        std::vector<std::string>{"policy0", "ok", "2", "20.0", "0.41", "1.25", "1", "1/2/2", "10.0",
                                 "selfgad", "3m05s", "on", "stale=3", "auth.bad_mac=7"});
  CHECK(Fields(LineStarting(lines, "SIM ")).size() == 18);  // "RTT MS" is two words
  CHECK(Fields(LineStarting(lines, "sim1")) ==
        std::vector<std::string>{"sim1", "run", "4", "11", "2", "1", "1", "3", "2.50", "9", "8",
                                 "realtime", "push_t", "selfgad", "0.500", "fail", "4", "104"});
  CHECK(LineStarting(lines, "POLICIES (1)") == "POLICIES (1)");
  CHECK(LineStarting(lines, "SIMULATORS (2)") == "SIMULATORS (2)");
  CHECK(LineStarting(lines, "sgad-top  udpm://").find("auth off") != std::string::npos);
  CHECK(LineStarting(lines, "heard 999 messages").find("1/32 policies, 2/256 simulators") != std::string::npos);
}

TEST_CASE("narrow terminals drop the least important columns, never exceed the width", "[top]") {
  for (int width : {20, 40, 60, 80, 100, 132}) {
    const std::vector<std::string> lines = RenderScreen(Example(3), width, 30);
    for (const std::string& l : lines) CHECK(l.size() <= static_cast<size_t>(width));
    if (width >= 60) {
      // The identifying and live columns survive.
      const std::vector<std::string> sim = Fields(LineStarting(lines, "sim2"));
      REQUIRE(sim.size() >= 4);
      CHECK(sim[0] == "sim2");
      CHECK(sim[1] == "run");
      CHECK(sim[3] == "12");
      CHECK(Fields(LineStarting(lines, "policy0")).at(3) == "20.0");
    }
  }
  const std::vector<std::string> narrow = RenderScreen(Example(1), 40, 30);
  CHECK(LineStarting(narrow, "SIM ").find("SEED") == std::string::npos);
  CHECK(LineStarting(narrow, "POLICY ").find("CHUNK/S") != std::string::npos);
}

TEST_CASE("rows that do not fit the terminal's height are summarized, and tables full are said",
          "[top]") {
  TopSnapshot s = Example(50);
  s.untracked_sim_messages = 12;
  const std::vector<std::string> lines = RenderScreen(s, 120, 20);
  CHECK(lines.size() <= 20);
  CHECK(LineStarting(lines, "SIMULATORS (50)") == "SIMULATORS (50)");
  CHECK(LineStarting(lines, "policy0") != "");
  const std::string more = LineStarting(lines, "... ");
  CHECK_THAT(more, Catch::Contains("more simulators"));
  int shown = 0;
  for (const std::string& l : lines) shown += l.rfind("sim", 0) == 0 ? 1 : 0;
  CHECK(more == "... " + std::to_string(50 - shown) + " more simulators (enlarge the terminal)");
  CHECK_THAT(LineStarting(lines, "TABLES FULL"), Catch::Contains("12 simulator messages"));
}

TEST_CASE("ids from the network are shown as printable ASCII only", "[top]") {
  TopSnapshot s = Example(0);
  s.policies[0].id = "evil\x1b[2J\x07\xff";
  s.simulators.push_back(Sim(std::string(300, 'x'), 1));
  for (const std::string& l : RenderScreen(s, 200, 30)) {
    for (char c : l) CHECK((c >= 0x20 && c < 0x7f));
  }
  CHECK(SanitizeText("evil\x1b[2J\x07\xff", 100) == "evil?[2J??");
  CHECK(SanitizeText(std::string(300, 'x'), 24) == std::string(23, 'x') + "~");
  for (const std::string& l : PlainLines(s)) {
    for (char c : l) CHECK((c >= 0x20 && c < 0x7f));
  }
}

TEST_CASE("a frame homes the cursor, clears each line and the rest, and never scrolls", "[top]") {
  CHECK(ScreenFrame({"a", "b"}) == "\x1b[Ha\x1b[K\r\nb\x1b[K\x1b[J");
}

TEST_CASE("JSON lines: one per process with the table's values, unknowns as null", "[top]") {
  TopSnapshot s = Example(1);
  s.simulators[0].rtt_ms = -1;
  s.simulators[0].score = -1;
  const std::vector<std::string> lines = JsonLines(s);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].rfind(R"({"kind":"policy","id":"policy0","state":"ok",)", 0) == 0);
  const Json p = ParseJsonLine(lines[0], "policy");
  CHECK(p["clients"] == 2);
  CHECK(p["client_ids"] == Json::array({"sim0", "sim1"}));
  CHECK(p["chunk_rate"] == 20.0);
  CHECK(p["stale"] == 3);
  CHECK(p["auth_bad_mac"] == 7);
  CHECK(p["sampler"] == "selfgad");
  const Json r = ParseJsonLine(lines[1], "simulator");
  CHECK(r["kind"] == "simulator");
  CHECK(r["step"] == 10);
  CHECK(r["delay"] == 1);
  CHECK(r["delay_max"] == 3);
  CHECK(r["rtt_ms"].is_null());
  CHECK(r["last_score"].is_null());
  const std::vector<std::string> plain = PlainLines(s);
  REQUIRE(plain.size() == 2);
  CHECK(plain[0].rfind("policy policy0 state=ok age_s=0.4 uptime_s=185 clients=2 client_ids=sim0,sim1 ", 0) == 0);
  CHECK_THAT(plain[1], Catch::StartsWith("simulator sim0 state=run") && Catch::Contains(" delay=1 delay_max=3 rtt_ms=- "));
}

}  // namespace sgad
