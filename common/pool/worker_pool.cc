#include "common/pool/worker_pool.h"

#include <omp.h>

#include <algorithm>
#include <string>

#include "common/check/check.h"

namespace sgad {
namespace {

/// The pools whose job the calling thread is inside: as the caller running share 0, or
/// as one of the pool's workers (for the worker's whole life). Innermost last.
thread_local std::vector<const WorkerPool*> tls_inside;
/// Shares the calling thread is running, nested.
thread_local int tls_share_depth = 0;

bool Inside(const WorkerPool* pool) {
  return std::find(tls_inside.begin(), tls_inside.end(), pool) != tls_inside.end();
}

/// Marks the calling thread inside `pool` for its scope.
class InsideScope {
 public:
  explicit InsideScope(const WorkerPool* pool) { tls_inside.push_back(pool); }
  ~InsideScope() { tls_inside.pop_back(); }
  InsideScope(const InsideScope&) = delete;
  InsideScope& operator=(const InsideScope&) = delete;
};

/// One step of a busy wait: tells the core this is a spin loop.
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#else
  std::this_thread::yield();
#endif
}

/// Spins until done() or `spin` has passed; returns done()'s last value.
template <typename Done>
bool SpinUntil(std::chrono::microseconds spin, const Done& done) {
  if (done()) return true;
  if (spin.count() == 0) return false;
  const auto deadline = std::chrono::steady_clock::now() + spin;
  while (true) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      CpuRelax();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}

}  // namespace

WorkerPool::WorkerPool(int workers, std::chrono::microseconds spin) : spin_(spin) {
  SGAD_THROW_UNLESS(workers >= 0, "WorkerPool: workers must be >= 0, got " + std::to_string(workers));
  SGAD_THROW_UNLESS(spin.count() >= 0,
                    "WorkerPool: spin must be >= 0 us, got " + std::to_string(spin.count()));
  slots_ = std::make_unique<Slot[]>(static_cast<size_t>(workers));
  workers_.reserve(static_cast<size_t>(workers));
  for (int i = 0; i < workers; ++i) workers_.emplace_back([this, i] { Work(i + 1); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true);
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

bool WorkerPool::InShare() { return tls_share_depth > 0; }

void WorkerPool::Run(int n, const std::function<void(int)>& fn) {
  SGAD_THROW_UNLESS(n >= 1 && n <= size(), "WorkerPool::Run: " + std::to_string(n) +
                                               " shares, the pool runs 1 to " +
                                               std::to_string(size()));
  // A worker (or the caller inside its own job) waiting for this pool would wait forever.
  SGAD_DEMAND(!Inside(this));
  std::lock_guard<std::mutex> lock(run_mu_);
  RunLocked(n, fn);
}

bool WorkerPool::TryRun(int n, const std::function<void(int)>& fn) {
  SGAD_THROW_UNLESS(n >= 1 && n <= size(), "WorkerPool::TryRun: " + std::to_string(n) +
                                               " shares, the pool runs 1 to " +
                                               std::to_string(size()));
  if (Inside(this)) return false;
  std::unique_lock<std::mutex> lock(run_mu_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  RunLocked(n, fn);
  return true;
}

std::exception_ptr WorkerPool::RunShare(const std::function<void(int)>& fn, int share) {
  const int budget = omp_get_max_threads();
  omp_set_num_threads(1);
  ++tls_share_depth;
  std::exception_ptr error;
  try {
    fn(share);
  } catch (...) {
    error = std::current_exception();
  }
  --tls_share_depth;
  omp_set_num_threads(budget);
  return error;
}

void WorkerPool::RunLocked(int n, const std::function<void(int)>& fn) {
  const InsideScope inside(this);
  if (n == 1) {
    if (std::exception_ptr error = RunShare(fn, 0)) std::rethrow_exception(error);
    return;
  }
  remaining_.store(n - 1, std::memory_order_relaxed);
  const uint64_t job = ++jobs_;
  for (int s = 1; s < n; ++s) {
    Slot& slot = slots_[static_cast<size_t>(s - 1)];
    slot.fn = &fn;
    slot.error = nullptr;
    slot.posted.store(job, std::memory_order_release);
  }
  // A worker about to sleep checks its slot under mu_: taking mu_ here orders this job
  // before that check or the notification after its wait began.
  { std::lock_guard<std::mutex> lock(mu_); }
  start_.notify_all();
  const std::exception_ptr mine = RunShare(fn, 0);
  const auto done = [this] { return remaining_.load(std::memory_order_acquire) == 0; };
  if (!SpinUntil(spin_, done)) {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, done);
  }
  parallel_jobs_.fetch_add(1, std::memory_order_relaxed);
  if (mine) std::rethrow_exception(mine);
  for (int s = 1; s < n; ++s) {
    Slot& slot = slots_[static_cast<size_t>(s - 1)];
    if (slot.error) {
      const std::exception_ptr error = slot.error;
      slot.error = nullptr;
      std::rethrow_exception(error);
    }
  }
}

void WorkerPool::Work(int share) {
  const InsideScope inside(this);
  Slot& slot = slots_[static_cast<size_t>(share - 1)];
  uint64_t seen = 0;
  const auto ready = [&] {
    return stop_.load(std::memory_order_acquire) ||
           slot.posted.load(std::memory_order_acquire) != seen;
  };
  while (true) {
    if (!SpinUntil(spin_, ready)) {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, ready);
    }
    const uint64_t job = slot.posted.load(std::memory_order_acquire);
    if (job == seen) return;  // stopped with no job posted
    seen = job;
    slot.error = RunShare(*slot.fn, share);
    // The slot is the caller's again once this share is counted.
    if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      { std::lock_guard<std::mutex> lock(mu_); }
      done_.notify_one();
    }
  }
}

}  // namespace sgad
