// The worker pool: every share runs once per job on its own thread, errors come back,
// jobs of several callers and nested calls neither deadlock nor multiply threads.

#include "common/pool/worker_pool.h"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

using std::chrono::microseconds;

TEST_CASE("every share of a job runs exactly once, more shares than threads included") {
  for (const microseconds spin : {microseconds(0), WorkerPool::kDefaultSpin}) {
    CAPTURE(spin.count());
    WorkerPool pool(3, spin);
    REQUIRE(pool.size() == 4);
    for (int n = 1; n <= 9; ++n) {
      std::vector<std::atomic<int>> runs(9);
      pool.Run(n, [&](int s) { runs[static_cast<size_t>(s)].fetch_add(1); });
      for (int s = 0; s < 9; ++s) CHECK(runs[static_cast<size_t>(s)].load() == (s < n ? 1 : 0));
    }
    CHECK(pool.parallel_jobs() == 8);
  }
}

TEST_CASE("a worker runs a share while the caller runs another") {
  // Each share waits (up to 2 s) until the other one started: only two threads at once
  // get both going without the timeout.
  WorkerPool pool(1);
  std::atomic<int> started{0};
  std::vector<std::thread::id> ids(2);
  std::vector<int> met(2, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pool.Run(2, [&](int s) {
    ids[static_cast<size_t>(s)] = std::this_thread::get_id();
    started.fetch_add(1);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (started.load() < 2 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(microseconds(50));
    }
    met[static_cast<size_t>(s)] = started.load() == 2 ? 1 : 0;
  });
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2));
  CHECK(met == std::vector<int>{1, 1});
  CHECK(ids[0] != ids[1]);
  CHECK(pool.worker_shares() == 1);
}

TEST_CASE("many short jobs in a row each run every share exactly once") {
  // Jobs closer together than the spin (workers never sleep) and, with spin 0, workers
  // that sleep between every pair of jobs.
  for (const microseconds spin : {microseconds(0), microseconds(50), microseconds(2000)}) {
    CAPTURE(spin.count());
    WorkerPool pool(1, spin);
    std::atomic<int64_t> sum{0};
    const int jobs = 3000;
    for (int j = 0; j < jobs; ++j) {
      pool.Run(2, [&](int s) { sum.fetch_add(s + 1); });
    }
    CHECK(sum.load() == int64_t{3} * jobs);
    CHECK(pool.parallel_jobs() == jobs);
  }
}

TEST_CASE("a share's exception reaches the caller and the pool keeps working") {
  WorkerPool pool(2);
  CHECK_THROWS_WITH(pool.Run(3, [](int s) {
    if (s == 2) throw std::runtime_error("share 2 failed");
  }), "share 2 failed");
  CHECK_THROWS_WITH(pool.Run(3, [](int s) {
    if (s == 0) throw std::runtime_error("share 0 failed");
  }), "share 0 failed");
  std::atomic<int> ran{0};
  pool.Run(3, [&](int) { ++ran; });
  CHECK(ran.load() == 3);
}

TEST_CASE("bad share counts and spins are refused with a message") {
  WorkerPool pool(1);
  CHECK_THROWS_WITH(pool.Run(0, [](int) {}), Catch::Contains("0 shares") && Catch::Contains("1 to 65535"));
  CHECK_THROWS_WITH(pool.TryRun(70000, [](int) {}), Catch::Contains("70000 shares"));
  CHECK_THROWS_WITH(WorkerPool(-1), Catch::Contains("workers must be >= 0"));
  CHECK_THROWS_WITH(WorkerPool(1, microseconds(-5)), Catch::Contains("spin must be >= 0"));
  WorkerPool none(0);
  int ran = 0;
  none.Run(3, [&](int s) { ran += s + 1; });
  CHECK(ran == 6);
}

TEST_CASE("inside a share the OpenMP budget is one thread, restored after") {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  WorkerPool pool(1);
  std::vector<int> budget(2, -1);
  std::vector<int> in_share(2, 0);
  pool.Run(2, [&](int s) {
    budget[static_cast<size_t>(s)] = omp_get_max_threads();
    in_share[static_cast<size_t>(s)] = WorkerPool::InShare() ? 1 : 0;
  });
  CHECK(budget == std::vector<int>{1, 1});
  CHECK(in_share == std::vector<int>{1, 1});
  CHECK(omp_get_max_threads() == 2);
  CHECK_FALSE(WorkerPool::InShare());
  omp_set_num_threads(before);
}

TEST_CASE("TryRun from inside the pool's own job, or while it is busy, runs nothing") {
  WorkerPool pool(1);
  std::vector<int> nested(2, -1);
  pool.Run(2, [&](int s) { nested[static_cast<size_t>(s)] = pool.TryRun(2, [](int) {}) ? 1 : 0; });
  CHECK(nested == std::vector<int>{0, 0});

  // Another thread's job holds the pool: TryRun says so at once.
  std::atomic<bool> started{false}, release{false};
  std::thread holder([&] {
    pool.Run(2, [&](int s) {
      if (s == 0) {
        started = true;
        while (!release) std::this_thread::sleep_for(microseconds(100));
      }
    });
  });
  while (!started) std::this_thread::sleep_for(microseconds(100));
  bool ran = false;
  CHECK_FALSE(pool.TryRun(2, [&](int) { ran = true; }));
  CHECK_FALSE(ran);
  release = true;
  holder.join();
  CHECK(pool.TryRun(2, [&](int) { ran = true; }));
  CHECK(ran);
}

TEST_CASE("two pools nested, and callers racing for one pool, do not deadlock") {
  // An outer pool's shares each use an inner pool, as the service's request shares use a
  // policy's column pool: one share gets it, the other runs its work itself.
  WorkerPool outer(1), inner(1);
  std::atomic<int> inner_parallel{0}, inner_inline{0}, work{0};
  for (int round = 0; round < 500; ++round) {
    outer.Run(2, [&](int) {
      const auto fn = [&](int) { work.fetch_add(1); };
      if (inner.TryRun(2, fn)) {
        ++inner_parallel;
      } else {
        fn(0);
        fn(1);
        ++inner_inline;
      }
    });
  }
  CHECK(work.load() == 2 * 2 * 500);
  CHECK(inner_parallel.load() + inner_inline.load() == 2 * 500);

  // Four threads calling Run on one pool: jobs are serialized, each completes.
  WorkerPool shared(1, microseconds(20));
  std::atomic<int64_t> total{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 4; ++t) {
    callers.emplace_back([&] {
      for (int j = 0; j < 500; ++j) shared.Run(2, [&](int s) { total.fetch_add(s + 1); });
    });
  }
  for (std::thread& c : callers) c.join();
  CHECK(total.load() == int64_t{3} * 4 * 500);
}

TEST_CASE("idle workers sleep: a pool waiting for work uses almost no CPU") {
  // After the spin, workers block; over 200 ms of waiting the process's CPU time grows far
  // less than 200 ms per worker.
  WorkerPool pool(2, microseconds(20));
  pool.Run(3, [](int) {});
  const std::clock_t c0 = std::clock();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  CHECK(cpu_s < 0.05);
}

}  // namespace
}  // namespace sgad
