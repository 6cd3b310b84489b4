#include "clients/rollout/child_process.h"

#include <unistd.h>

#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

namespace sgad {

TEST_CASE("a child's exit code and output are kept", "[child_process]") {
  const std::string log = "/tmp/sgad_child_" + std::to_string(getpid()) + ".log";
  ChildProcess p({"sh", "-c", "echo first; echo second >&2; exit 3"}, log);
  CHECK(p.Wait(std::chrono::seconds(10)) == 3);
  CHECK_FALSE(p.Running());
  const std::string tail = p.LogTail();
  CHECK(tail.find("| first") != std::string::npos);
  CHECK(tail.find("| second") != std::string::npos);
  std::remove(log.c_str());
}

TEST_CASE("Stop ends a running child, and a missing program is named", "[child_process]") {
  const std::string log = "/tmp/sgad_child_stop_" + std::to_string(getpid()) + ".log";
  ChildProcess p({"sleep", "30"}, log);
  CHECK(p.Running());
  CHECK(p.Wait(std::chrono::milliseconds(50)) == -1);
  CHECK(p.Stop(std::chrono::seconds(5)) == 128 + 15);  // SIGTERM
  CHECK_THROWS_WITH(ChildProcess({"/nonexistent/sgad-policy"}, log),
                    Catch::Contains("cannot start /nonexistent/sgad-policy"));
  std::remove(log.c_str());
}

}  // namespace sgad
