#pragma once

// A persistent pool of worker threads for fork-join jobs that repeat at a high rate (one
// per denoising step, one per batch). A job is n shares fn(0) .. fn(n - 1), each run
// exactly once: the caller and the workers claim them one at a time from a shared
// counter, so a worker that is descheduled (other processes on the cores) leaves its
// share to the caller instead of stalling the job, and the caller waits only for shares
// already being run. Between jobs a worker spins for a short, bounded time (so the next
// step's job starts without a wake-up) and then sleeps on a condition variable (so an
// idle pool costs no CPU).
//
// Threads and nesting. While a share runs, its thread's OpenMP thread budget
// (omp_get_max_threads) is 1, restored afterwards: code inside a share (a network's
// matrix products, a Policy that would split its batch) runs on the share's own thread,
// so nested parallelism never multiplies the threads. A pool runs one job at a time; a
// thread that finds it busy, or that is inside the pool's own job, gets `false` from
// TryRun and runs the work itself, so sharing a pool never deadlocks.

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

/// Worker threads that help run the shares of one job at a time. Run and TryRun are
/// thread-safe (jobs of different callers are serialized); construction and destruction
/// are not (no job may be running while the pool is destroyed).
class WorkerPool {
 public:
  /// How long a worker spins after a job, and a caller for shares still running, before
  /// sleeping, by default: longer than the gap between two denoising steps, far shorter
  /// than a scheduler time slice.
  static constexpr std::chrono::microseconds kDefaultSpin{20};
  /// The most shares one job can have.
  static constexpr int kMaxShares = 65535;

  /// Starts `workers` threads (0 or more: 0 runs every job on the caller). `spin` bounds
  /// the busy wait before sleeping (0: sleep at once). Throws std::invalid_argument for a
  /// negative count or spin.
  explicit WorkerPool(int workers, std::chrono::microseconds spin = kDefaultSpin);
  /// Stops and joins the workers.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Threads that can run a job's shares at once: the workers and the caller.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs fn(0) .. fn(n - 1), each once, on the calling thread and on whichever workers
  /// claim a share before the caller does, and returns when all are done; rethrows the
  /// first exception a share threw (the others still run). Waits while another thread's
  /// job runs. Throws std::invalid_argument unless 1 <= n <= kMaxShares; a thread inside
  /// this pool's job (a worker, or the caller in a share) must not call it (use TryRun).
  void Run(int n, const std::function<void(int)>& fn);

  /// Run, unless the pool is busy with another job or the calling thread is inside this
  /// pool's job: then returns false at once, having run nothing (the caller should do
  /// the work itself). True once the job has run.
  bool TryRun(int n, const std::function<void(int)>& fn);

  /// Jobs of more than one share run since construction (for tests and benchmarks).
  int64_t parallel_jobs() const { return parallel_jobs_.load(std::memory_order_relaxed); }
  /// Shares the workers ran (the rest ran on callers) since construction.
  int64_t worker_shares() const { return worker_shares_.load(std::memory_order_relaxed); }

  /// Whether the calling thread is running a share of some pool's job.
  static bool InShare();

 private:
  void RunLocked(int n, const std::function<void(int)>& fn);
  /// Claims and runs shares of job `job` until none is left; returns how many it ran.
  /// `by_worker`: count them in worker_shares_ (each before it is marked done).
  int RunClaimed(uint32_t job, bool by_worker);
  void Work();

  const std::chrono::microseconds spin_;
  std::mutex run_mu_;  // held by the caller of the job in progress
  std::mutex mu_;      // guards sleeping on start_ and done_, and error_
  std::condition_variable start_, done_;
  // The job in progress: its number (32 bits), share count (16) and next unclaimed share
  // (16); a share is claimed by incrementing it while the number is unchanged.
  std::atomic<uint64_t> claim_{0};
  const std::function<void(int)>* fn_ = nullptr;  // the job's function (set before claim_)
  std::atomic<int> done_shares_{0};               // shares of the job finished
  std::exception_ptr error_;                      // the job's first exception
  std::atomic<bool> stop_{false};
  uint32_t jobs_ = 0;  // job numbers handed out (under run_mu_)
  std::atomic<int64_t> parallel_jobs_{0}, worker_shares_{0};
  std::vector<std::thread> workers_;
};

}  // namespace sgad
