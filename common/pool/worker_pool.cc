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

constexpr uint64_t kShareMask = 0xffff;

uint32_t JobOf(uint64_t claim) { return static_cast<uint32_t>(claim >> 32); }
int SharesOf(uint64_t claim) { return static_cast<int>((claim >> 16) & kShareMask); }
int NextOf(uint64_t claim) { return static_cast<int>(claim & kShareMask); }
uint64_t Claim(uint32_t job, int shares) {
  return (static_cast<uint64_t>(job) << 32) | (static_cast<uint64_t>(shares) << 16);
}

/// fn(share) with an OpenMP budget of one thread; returns its exception, if any.
std::exception_ptr RunShare(const std::function<void(int)>& fn, int share) {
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

}  // namespace

WorkerPool::WorkerPool(int workers, std::chrono::microseconds spin) : spin_(spin) {
  SGAD_THROW_UNLESS(workers >= 0, "WorkerPool: workers must be >= 0, got " + std::to_string(workers));
  SGAD_THROW_UNLESS(spin.count() >= 0,
                    "WorkerPool: spin must be >= 0 us, got " + std::to_string(spin.count()));
  workers_.reserve(static_cast<size_t>(workers));
  for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { Work(); });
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
  SGAD_THROW_UNLESS(n >= 1 && n <= kMaxShares, "WorkerPool::Run: " + std::to_string(n) +
                                                   " shares, a job has 1 to " +
                                                   std::to_string(kMaxShares));
  // A thread inside this pool's job waiting for the pool would wait forever.
  SGAD_DEMAND(!Inside(this));
  std::lock_guard<std::mutex> lock(run_mu_);
  RunLocked(n, fn);
}

bool WorkerPool::TryRun(int n, const std::function<void(int)>& fn) {
  SGAD_THROW_UNLESS(n >= 1 && n <= kMaxShares, "WorkerPool::TryRun: " + std::to_string(n) +
                                                   " shares, a job has 1 to " +
                                                   std::to_string(kMaxShares));
  if (Inside(this)) return false;
  std::unique_lock<std::mutex> lock(run_mu_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  RunLocked(n, fn);
  return true;
}

int WorkerPool::RunClaimed(uint32_t job, bool by_worker) {
  int ran = 0;
  uint64_t claim = claim_.load(std::memory_order_acquire);
  while (JobOf(claim) == job && NextOf(claim) < SharesOf(claim)) {
    if (!claim_.compare_exchange_weak(claim, claim + 1, std::memory_order_acq_rel,
                                      std::memory_order_acquire)) {
      continue;  // `claim` was reloaded
    }
    // The share is ours: the job cannot end (nor fn_ change) before it is counted done.
    const int share = NextOf(claim);
    const int shares = SharesOf(claim);
    if (std::exception_ptr error = RunShare(*fn_, share)) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_) error_ = error;
    }
    ++ran;
    // Counted before the share is marked done, so the caller's Run() sees it on return.
    if (by_worker) worker_shares_.fetch_add(1, std::memory_order_relaxed);
    if (done_shares_.fetch_add(1, std::memory_order_acq_rel) + 1 == shares) {
      // The last share: wake the caller if it sleeps (taking mu_ orders this after its
      // check of done_shares_, or before it).
      { std::lock_guard<std::mutex> lock(mu_); }
      done_.notify_one();
    }
    claim = claim_.load(std::memory_order_acquire);
  }
  return ran;
}

void WorkerPool::RunLocked(int n, const std::function<void(int)>& fn) {
  const InsideScope inside(this);
  if (n == 1 || workers_.empty()) {
    // No one to share with: run the shares in order on the caller.
    std::exception_ptr first;
    for (int s = 0; s < n; ++s) {
      std::exception_ptr error = RunShare(fn, s);
      if (error && !first) first = error;
    }
    if (first) std::rethrow_exception(first);
    return;
  }
  jobs_ = jobs_ == UINT32_MAX ? 1 : jobs_ + 1;  // 0 is no job
  const uint32_t job = jobs_;
  fn_ = &fn;
  error_ = nullptr;
  done_shares_.store(0, std::memory_order_relaxed);
  claim_.store(Claim(job, n), std::memory_order_release);
  // A worker about to sleep checks claim_ under mu_: taking mu_ here orders this job
  // before that check or the notification after its wait began.
  { std::lock_guard<std::mutex> lock(mu_); }
  start_.notify_all();
  RunClaimed(job, /*by_worker=*/false);
  const auto done = [this, n] { return done_shares_.load(std::memory_order_acquire) == n; };
  if (!SpinUntil(spin_, done)) {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, done);
  }
  parallel_jobs_.fetch_add(1, std::memory_order_relaxed);
  std::exception_ptr error;
  {
    std::lock_guard<std::mutex> lock(mu_);
    error = error_;
    error_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

void WorkerPool::Work() {
  const InsideScope inside(this);
  uint32_t seen = 0;
  const auto ready = [&] {
    return stop_.load(std::memory_order_acquire) ||
           JobOf(claim_.load(std::memory_order_acquire)) != seen;
  };
  while (true) {
    if (!SpinUntil(spin_, ready)) {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, ready);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = JobOf(claim_.load(std::memory_order_acquire));
    RunClaimed(seen, /*by_worker=*/true);
  }
}

}  // namespace sgad
