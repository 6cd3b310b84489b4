#include "clients/bench/auth_bench.h"

#include <sstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "clients/bench/soak_bench.h"

namespace sgad {

TEST_CASE("the auth bench measures every size, and authentication costs something", "[bench]") {
  AuthBenchOptions o;
  o.sizes = {0, 300};
  o.messages = 300;
  const std::vector<AuthBenchRow> rows = RunAuthBench(o);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].bytes == 0);
  CHECK(rows[1].bytes == 300);
  for (const AuthBenchRow& r : rows) {
    CHECK(r.seal_us > 0);
    CHECK(r.open_us > 0);
    CHECK(r.transport_plain_us > 0);
    CHECK(r.transport_keyed_us > 0);
  }
  const std::string line = rows[1].ToJson();
  CHECK(line.rfind("{\"bench\":\"auth\",\"bytes\":300,", 0) == 0);
  CHECK(line.find("\"total_us\":") != std::string::npos);
  std::ostringstream text;
  PrintAuthBench(rows, false, text);
  CHECK(text.str().find("per message") != std::string::npos);
}

TEST_CASE("the auth bench and the soak refuse bad options by name", "[bench]") {
  AuthBenchOptions o;
  o.sizes = {};
  CHECK_THROWS_WITH(RunAuthBench(o), Catch::Contains("no message sizes"));
  o.sizes = {70000};
  CHECK_THROWS_WITH(RunAuthBench(o), Catch::Contains("70000"));
  SoakOptions s;
  std::ostringstream out;
  s.clients = 0;
  CHECK_THROWS_WITH(RunSoak(s, true, out), Catch::Contains("--clients"));
  s.clients = 4;
  s.minutes = 1.0;  // fewer than two 60 s windows
  CHECK_THROWS_WITH(RunSoak(s, true, out), Catch::Contains("two"));
  s.minutes = 10;
  s.url = "memq://";
  CHECK_THROWS_WITH(RunSoak(s, true, out), Catch::Contains("udpm"));
}

TEST_CASE("the process's resident memory is read", "[bench]") {
  const double rss = ResidentMib();
  CHECK(rss > 1.0);
  CHECK(rss < 100000.0);
}

}  // namespace sgad
