#pragma once

// A persistent pool of worker threads for fork-join jobs that repeat at a high rate (one
// per denoising step, one per batch): a job is n shares, share 0 runs on the calling
// thread and share i on worker i. Between jobs a worker spins for a short, bounded time
// (so the next step's job starts without a wake-up) and then sleeps on a condition
// variable (so an idle pool, or one whose caller was descheduled, costs no CPU).
//
// Threads and nesting. While a share runs, its thread's OpenMP thread budget
// (omp_get_max_threads) is 1, restored afterwards: code inside a share (a network's
// matrix products, a Policy that would split its batch, another pool's TryRun through a
// Policy) runs on the share's own thread, so nested parallelism never multiplies the
// threads. A pool runs one job at a time; a thread that finds it busy, or a worker of the
// pool itself, gets `false` from TryRun and runs the work itself, so sharing a pool never
// deadlocks.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace sgad {

/// Worker threads that run the shares of one job at a time. Run and TryRun are
/// thread-safe (jobs of different callers are serialized); construction and destruction
/// are not (no job may be running while the pool is destroyed).
class WorkerPool {
 public:
  /// How long a worker spins after a share, and a caller after its own share, before
  /// sleeping, by default: longer than the gap between two denoising steps, far shorter
  /// than a scheduler time slice.
  static constexpr std::chrono::microseconds kDefaultSpin{100};

  /// Starts `workers` threads (0 or more: 0 runs every job on the caller). `spin` bounds
  /// the busy wait before sleeping (0: sleep at once). Throws std::invalid_argument for a
  /// negative count or spin.
  explicit WorkerPool(int workers, std::chrono::microseconds spin = kDefaultSpin);
  /// Stops and joins the workers.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Shares a job can have: the workers and the caller.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs fn(0) on the calling thread and fn(1) .. fn(n - 1) on workers 1 .. n - 1, and
  /// returns when all are done; rethrows the first exception a share threw (the caller's
  /// own first). Waits while another thread's job runs. Throws std::invalid_argument
  /// unless 1 <= n <= size(); a worker of this pool must not call it (use TryRun).
  void Run(int n, const std::function<void(int)>& fn);

  /// Run, unless the pool is busy with another job or the calling thread is one of its
  /// workers: then returns false at once, having run nothing (the caller should do the
  /// work itself). True once the job has run.
  bool TryRun(int n, const std::function<void(int)>& fn);

  /// Jobs run with more than one share since construction (for tests and benchmarks).
  int64_t parallel_jobs() const { return parallel_jobs_.load(std::memory_order_relaxed); }

  /// Whether the calling thread is running a share of some pool's job.
  static bool InShare();

 private:
  /// One worker's mailbox: the caller posts a job by storing its number, after the
  /// function; the worker reports an exception before counting itself done.
  struct alignas(64) Slot {
    std::atomic<uint64_t> posted{0};
    const std::function<void(int)>* fn = nullptr;
    std::exception_ptr error;
  };

  void RunLocked(int n, const std::function<void(int)>& fn);
  void Work(int share);
  /// fn(share) with an OpenMP budget of one thread; returns its exception, if any.
  static std::exception_ptr RunShare(const std::function<void(int)>& fn, int share);

  const std::chrono::microseconds spin_;
  std::mutex run_mu_;  // held by the caller of the job in progress
  std::mutex mu_;      // guards sleeping on start_ and done_
  std::condition_variable start_, done_;
  std::atomic<int> remaining_{0};  // worker shares of the job in progress not yet done
  std::atomic<bool> stop_{false};
  uint64_t jobs_ = 0;  // job numbers handed out (under run_mu_)
  std::atomic<int64_t> parallel_jobs_{0};
  std::unique_ptr<Slot[]> slots_;  // slots_[i] is worker i + 1's
  std::vector<std::thread> workers_;
};

}  // namespace sgad
