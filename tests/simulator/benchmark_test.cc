#include "simulator/benchmark.h"

#include <stdexcept>

#include <catch2/catch.hpp>

#include "simulator/registry.h"

namespace sgad {
namespace {

// Checks the result's shape only; throughput is never asserted in a test.
TEST_CASE("BenchmarkTask reports every task's throughput", "[benchmark]") {
  for (const std::string& name : TaskNames()) {
    const SimBenchmarkResult r = BenchmarkTask(name, 20);
    CHECK(r.task == name);
    CHECK(r.control_steps == 20);
    CHECK(r.steps_per_s > 0.0);
    CHECK(r.realtime_factor == Approx(r.steps_per_s / MakeTask(name)->ControlHz()));
    const Json json = ParseJsonLine(r.Json(), "sim bench");
    CHECK(json.at("bench") == "sim");
    CHECK(json.at("task") == name);
    CHECK(json.at("control_steps") == r.control_steps);
  }
  CHECK_THROWS_AS(BenchmarkTask("push_t", 0), std::invalid_argument);
  CHECK_THROWS_AS(BenchmarkTask("nope", 5), std::invalid_argument);
}

}  // namespace
}  // namespace sgad
