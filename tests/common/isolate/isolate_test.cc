#include "common/isolate/isolate.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

/// The failure kind RunIsolated(fn, limits) throws, and its message through `what`.
IsolationFailure FailureOf(const std::function<std::string()>& fn, std::string* what,
                           const IsolationLimits& limits = {}) {
  try {
    (void)RunIsolated(fn, limits);
  } catch (const IsolationError& e) {
    *what = e.what();
    return e.failure();
  }
  FAIL("RunIsolated returned a result");
  return IsolationFailure::kBroken;
}

TEST_CASE("the child's bytes come back whole, large ones too") {
  CHECK(RunIsolated([] { return std::string("abc\0def", 7); }) == std::string("abc\0def", 7));
  CHECK(RunIsolated([] { return std::string(); }).empty());
  // Far more than a pipe holds: the parent must read while the child writes.
  std::string big(20 << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 2654435761u >> 13);
  CHECK(RunIsolated([&] { return big; }) == big);
}

TEST_CASE("what the child does stays in the child") {
  int touched = 0;
  (void)RunIsolated([&] {
    touched = 1;
    return std::string();
  });
  CHECK(touched == 0);
}

TEST_CASE("an exception in the child comes back with its message") {
  std::string what;
  CHECK(FailureOf([]() -> std::string { throw std::invalid_argument("file x: tensor y is short"); }, &what) ==
        IsolationFailure::kThrew);
  CHECK(what == "file x: tensor y is short");
}

TEST_CASE("a crashing child is reported, the caller goes on") {
  std::string what;
  CHECK(FailureOf([]() -> std::string {
          ::raise(SIGSEGV);
          return "unreachable";
        }, &what) == IsolationFailure::kCrashed);
  CHECK_THAT(what, Catch::Contains("crashed"));
  CHECK(FailureOf([]() -> std::string {
          std::abort();
        }, &what) == IsolationFailure::kCrashed);
  CHECK_THAT(what, Catch::Contains("SIGABRT"));
  // Still usable afterwards.
  CHECK(RunIsolated([] { return std::string("ok"); }) == "ok");
}

TEST_CASE("a child that hangs is stopped at the timeout") {
  IsolationLimits limits;
  limits.timeout_s = 0.3;
  std::string what;
  const auto start = std::chrono::steady_clock::now();
  CHECK(FailureOf([]() -> std::string {
          ::sleep(30);
          return "late";
        }, &what, limits) == IsolationFailure::kTimedOut);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK_THAT(what, Catch::Contains("longer than 0.3 s"));
}

TEST_CASE("a result over the limit is refused, a child that exits early is reported") {
  IsolationLimits limits;
  limits.max_result_bytes = 1024;
  std::string what;
  CHECK(FailureOf([] { return std::string(4096, 'x'); }, &what, limits) == IsolationFailure::kTooLarge);
  CHECK_THAT(what, Catch::Contains("4096 bytes exceeds the limit of 1024"));
  CHECK(FailureOf([]() -> std::string { _exit(3); }, &what) == IsolationFailure::kBroken);
  CHECK_THAT(what, Catch::Contains("exit status 3"));
}

TEST_CASE("ByteReader reads what ByteWriter wrote and nothing past it") {
  ByteWriter w;
  w.U64(7);
  w.I64(-5);
  w.Str("name");
  const std::vector<double> d = {1.5, -0.0, 1e-310};
  const std::vector<float> f = {3.25f, -2.0f};
  w.F64s(d.data(), d.size());
  w.F32s(f.data(), f.size());
  const std::string bytes = w.Take();
  ByteReader r(bytes, "test result");
  CHECK(r.U64() == 7);
  CHECK(r.I64() == -5);
  CHECK(r.Str(16) == "name");
  std::vector<double> d2(3);
  std::vector<float> f2(2);
  r.F64s(d2.data(), 3);
  r.F32s(f2.data(), 2);
  CHECK(d2 == d);
  CHECK(std::signbit(d2[1]));
  CHECK(f2 == f);
  r.ExpectEnd();

  ByteReader short_read(bytes, "test result");
  (void)short_read.U64();
  CHECK_THROWS_WITH(short_read.ExpectEnd(), Catch::Contains("left over"));
  CHECK_THROWS_WITH(short_read.F64s(d2.data(), 1000), Catch::Contains("test result: truncated"));
  ByteReader capped(bytes, "test result");
  CHECK_THROWS_WITH(capped.Count(6, "episodes"), Catch::Contains("episodes 7 exceeds 6"));
  ByteReader huge(bytes, "test result");
  CHECK_THROWS_WITH(huge.F64s(d2.data(), size_t{1} << 62), Catch::Contains("truncated"));
}

}  // namespace
}  // namespace sgad
