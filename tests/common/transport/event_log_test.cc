#include "common/transport/event_log.h"

#include <unistd.h>

#include <cstdio>

#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>

#include "common/transport/transport.h"

namespace sgad {

TEST_CASE("event logs are readable by LCM's own log reader", "[transport]") {
  const std::string path = "/tmp/sgad_event_log_test_" + std::to_string(getpid()) + ".lcmlog";
  {
    EventLogWriter log(path);
    const uint8_t a[] = {1, 2, 3};
    const uint8_t b[] = {9};
    log.Write("SGAD_OBS_sim0", a, sizeof(a), 1000);
    log.Write("SGAD_ACT_sim0", b, sizeof(b), 2000);
    CHECK(log.events() == 2);
  }
  lcm::LogFile file(path, "r");
  REQUIRE(file.good());
  const lcm::LogEvent* e = file.readNextEvent();
  REQUIRE(e != nullptr);
  CHECK(e->channel == "SGAD_OBS_sim0");
  CHECK(e->timestamp == 1000);
  CHECK(e->datalen == 3);
  CHECK(static_cast<const uint8_t*>(e->data)[2] == 3);
  e = file.readNextEvent();
  REQUIRE(e != nullptr);
  CHECK(e->channel == "SGAD_ACT_sim0");
  CHECK(e->eventnum == 1);
  CHECK(file.readNextEvent() == nullptr);
  std::remove(path.c_str());
}

TEST_CASE("an event log that cannot be created is an error naming it", "[transport]") {
  CHECK_THROWS_WITH(EventLogWriter("/nonexistent/dir/x.lcmlog"),
                    Catch::Contains("/nonexistent/dir/x.lcmlog"));
}

}  // namespace sgad
