#pragma once

// Delay-aware sampling for real-time execution, in the manner of Real-Time Chunking.
//
// A client that executes chunks on a real clock has run d more actions of the previous
// chunk (the prior) by the time a new chunk arrives: d is its measured inference delay in
// control steps (observation_t.delay_steps). New index k (execution starts at To-1) lines
// up with prior index k+h, h the steps executed before the client asked. So:
//  - the frozen prefix, new indices To-1 .. To-1+f-1 with f = min(d, H-To+1-h) (the
//    aligned overlap's length), will have executed as the prior's actions: they are set to
//    the prior exactly (FrozenPrefix, and the sampler's final adjustment);
//  - RTC's soft weights W over the executed part j = k-(To-1) = 0 .. H-To: 1 for j < f,
//    then an exponential ramp to 0 at the end of the overlap, 0 after
//    (PrefixWeights(f, H-To+1-h, H-To+1, "exp"));
//  - RTC's guidance pulls the denoised estimate toward the prior with weight
//    w = min(beta, (1-t)/t * 1/r^2), t the flow time (noise at 0); for a sample
//    x = signal*x0 + noise*eps of any of our schedulers, at the same signal-to-noise ratio
//    t = signal/(signal+noise), so w = min(beta, (signal^2 + noise^2) / (signal*noise))
//    (RtcGuidanceWeight), and the denoised estimate moves by
//    x0 <- x0 + noise/(signal+noise) * w * W * (prior - x0) (RtcGuidance). For flow
//    matching this is exactly RTC's v <- v + w * W * (y - x1_hat) with the network's
//    Jacobian taken as the identity (no backward pass).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/scheduler.h"
#include "service/samplers/guidance.h"
#include "service/samplers/overlap.h"

namespace sgad {

/// RTC's prefix weights over `total` chunk indices (get_prefix_weights of the reference
/// implementation): start is first pushed down to end if larger; "ones": all 1; "zeros":
/// 1 before start, else 0; "linear": clip((start-1-i)/(end-start+1) + 1, 0, 1); "exp": the
/// linear w mapped to w*(e^w - 1)/(e - 1); every schedule is 0 for i >= end. Throws
/// std::invalid_argument for an unknown schedule or negative sizes. Thread-safe.
Eigen::VectorXd PrefixWeights(int start, int end, int total, const std::string& schedule);

/// Actions of the new chunk frozen to the prior for delay `delay` (control steps): min(d,
/// overlap.size()), 0 for d <= 0 or an empty overlap. Its indices are overlap.first ..
/// overlap.first + count - 1.
int FrozenCount(const ChunkOverlap& overlap, int delay);

/// RTC's weights W over all H new-chunk indices for `overlap` (of a chunk of `horizon`
/// indices) and delay `delay`: 0 before overlap.first (never executed), then
/// PrefixWeights(FrozenCount, overlap.size(), horizon - overlap.first, schedule) over the
/// executed part. Thread-safe.
Eigen::VectorXd RtcWeights(const ChunkOverlap& overlap, int horizon, int delay,
                           const std::string& schedule);

/// RTC's clipped guidance weight at a sample with the given signal and noise scales (see
/// the file comment): min(beta, (signal^2 + noise^2) / (signal*noise)), and beta where
/// signal or noise is 0. DDPM/DDIM: signal sqrt(alpha_bar), noise sqrt(1-alpha_bar), i.e.
/// min(beta, 1/sqrt(alpha_bar (1-alpha_bar))); EDM: signal 1, noise sigma, i.e.
/// min(beta, (1+sigma^2)/sigma); flow: signal t, noise 1-t, RTC's own formula.
double RtcGuidanceWeight(double signal, double noise, double beta);

/// What one column is aligned with: the prior shifted into new-chunk indices (segment k
/// holds prior index k+h for k in the overlap, 0 elsewhere), the frozen count and the
/// overlap. Plain value.
struct DelayedTarget {
  bool active = false;     ///< a prior exists (not the first decision)
  ChunkOverlap overlap;    ///< the aligned overlap
  int frozen = 0;          ///< FrozenCount of the column
  Eigen::VectorXf target;  ///< step_dim*H: the aligned prior, normalized
};

/// The aligned targets of `targets` (each GuidanceTarget's prior, overlap and delay) for
/// steps of `step_dim` rows. Throws std::invalid_argument for a prior that is not a
/// multiple of step_dim.
std::vector<DelayedTarget> AlignDelayed(const std::vector<GuidanceTarget>& targets, int step_dim);

/// Real-Time Chunking's guidance for one batched sampling run (sampler `rtc`): at every
/// model evaluation, x0_hat <- x0_hat + noise/(signal+noise) * RtcGuidanceWeight * W *
/// (prior - x0_hat) on the aligned overlap, W = RtcWeights. Columns map one-to-one to
/// `targets`. Not thread-safe; make one per run.
class RtcGuidance final : public StepHook {
 public:
  /// `beta` is the largest guidance weight (RTC's max_guidance_weight), `schedule` the
  /// prefix schedule. Throws std::invalid_argument for a bad schedule or prior size.
  RtcGuidance(double beta, const std::string& schedule, int step_dim,
              std::vector<GuidanceTarget> targets);
  void OnPrediction(StepContext& ctx) override;
  /// The weights W of `column` over its H indices (empty if inactive).
  const Eigen::VectorXd& Weights(int column) const { return weights_.at(static_cast<size_t>(column)); }

 private:
  double beta_;
  int step_dim_;
  std::vector<DelayedTarget> aligned_;
  std::vector<Eigen::VectorXd> weights_;  // per column, over H indices
};

/// Freezes each column's first FrozenCount executed indices to the aligned prior: after
/// `inner` (may be null) saw each evaluation, the denoised estimate of those indices is
/// replaced by the prior's (the rest untouched). Self-GAD's delay awareness. Not
/// thread-safe; make one per run.
class FrozenPrefix final : public StepHook {
 public:
  /// Throws std::invalid_argument for a prior that is not a multiple of step_dim.
  FrozenPrefix(std::unique_ptr<StepHook> inner, int step_dim, std::vector<GuidanceTarget> targets);
  void OnPrediction(StepContext& ctx) override;
  void OnStepEnd(StepContext& ctx) override;

 private:
  std::unique_ptr<StepHook> inner_;
  int step_dim_;
  std::vector<DelayedTarget> aligned_;
};

/// Sets the frozen prefix of `chunk` (A x H, task units) to the prior's aligned actions
/// exactly: columns overlap.first .. + FrozenCount(overlap, delay) - 1 take prior columns
/// k + overlap.shift.
void FreezePrefix(Eigen::MatrixXd& chunk, const Eigen::MatrixXd& prior, const ChunkOverlap& overlap,
                  int delay);

}  // namespace sgad
