#include "service/samplers/realtime.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/check/check.h"

namespace sgad {

Eigen::VectorXd PrefixWeights(int start, int end, int total, const std::string& schedule) {
  SGAD_THROW_UNLESS(total >= 0 && end >= 0 && start >= 0,
                    "prefix weights: start, end and total must be >= 0, not " + std::to_string(start) +
                        ", " + std::to_string(end) + ", " + std::to_string(total));
  SGAD_THROW_UNLESS(schedule == "exp" || schedule == "linear" || schedule == "ones" || schedule == "zeros",
                    "prefix schedule must be 'exp', 'linear', 'ones' or 'zeros', not '" + schedule + "'");
  start = std::min(start, end);
  Eigen::VectorXd w(total);
  for (int i = 0; i < total; ++i) {
    double v = 0.0;
    if (schedule == "ones") {
      v = 1.0;
    } else if (schedule == "zeros") {
      v = i < start ? 1.0 : 0.0;
    } else {  // linear or exp
      v = std::clamp(static_cast<double>(start - 1 - i) / static_cast<double>(end - start + 1) + 1.0, 0.0, 1.0);
      if (schedule == "exp") v = v * std::expm1(v) / (std::exp(1.0) - 1.0);
    }
    w[i] = i >= end ? 0.0 : v;
  }
  return w;
}

int FrozenCount(const ChunkOverlap& overlap, int delay) {
  if (delay <= 0 || overlap.empty()) return 0;
  return std::min(delay, overlap.size());
}

Eigen::VectorXd RtcWeights(const ChunkOverlap& overlap, int horizon, int delay,
                           const std::string& schedule) {
  SGAD_THROW_UNLESS(overlap.first >= 0 && overlap.first <= horizon,
                    "RTC weights: the overlap starts at " + std::to_string(overlap.first) +
                        ", outside a chunk of " + std::to_string(horizon));
  Eigen::VectorXd w = Eigen::VectorXd::Zero(horizon);
  const int executed = horizon - overlap.first;
  w.tail(executed) = PrefixWeights(FrozenCount(overlap, delay), overlap.size(), executed, schedule);
  return w;
}

double RtcGuidanceWeight(double signal, double noise, double beta) {
  if (!(signal > 0.0) || !(noise > 0.0)) return beta;
  return std::min(beta, (signal * signal + noise * noise) / (signal * noise));
}

std::vector<DelayedTarget> AlignDelayed(const std::vector<GuidanceTarget>& targets, int step_dim) {
  SGAD_THROW_UNLESS(step_dim >= 1, "delay-aware guidance: step_dim must be >= 1");
  std::vector<DelayedTarget> out;
  out.reserve(targets.size());
  for (const GuidanceTarget& t : targets) {
    DelayedTarget a;
    if (t.active) {
      const GuidanceSpan span = MakeGuidanceSpan(t, step_dim, "aligned");
      a.active = true;
      a.overlap = t.overlap;
      a.overlap.last = span.last;  // clipped to the prior's end
      a.frozen = FrozenCount(a.overlap, t.delay);
      a.target = span.target;
    }
    out.push_back(std::move(a));
  }
  return out;
}

RtcGuidance::RtcGuidance(double beta, const std::string& schedule, int step_dim,
                         std::vector<GuidanceTarget> targets)
    : beta_(beta), step_dim_(step_dim), aligned_(AlignDelayed(targets, step_dim)) {
  SGAD_THROW_UNLESS(beta >= 0.0, "rtc: beta must be >= 0");
  PrefixWeights(0, 0, 0, schedule);  // checks the schedule's name
  weights_.reserve(aligned_.size());
  for (size_t c = 0; c < aligned_.size(); ++c) {
    const DelayedTarget& a = aligned_[c];
    if (!a.active) {
      weights_.emplace_back();
      continue;
    }
    const int horizon = static_cast<int>(a.target.size() / step_dim_);
    weights_.push_back(RtcWeights(a.overlap, horizon, targets[c].delay, schedule));
  }
}

void RtcGuidance::OnPrediction(StepContext& ctx) {
  SGAD_DEMAND(static_cast<size_t>(ctx.sample->cols()) == aligned_.size());
  const double s = ctx.signal_scale, n = ctx.noise_scale;
  const double w = RtcGuidanceWeight(s, n, beta_);
  // The pull of the denoised estimate: (1 - t) * w at the same-SNR flow time t.
  const double pull = s + n > 0.0 ? n / (s + n) * w : w;
  if (pull == 0.0) return;
  for (Eigen::Index c = 0; c < ctx.sample->cols(); ++c) {
    const DelayedTarget& a = aligned_[static_cast<size_t>(c)];
    if (!a.active || a.overlap.empty()) continue;
    Eigen::VectorXf x0;
    if (!DenoisedEstimate(ctx, c, &x0)) continue;
    const Eigen::VectorXd& weights = weights_[static_cast<size_t>(c)];
    for (int k = a.overlap.first; k <= a.overlap.last; ++k) {
      const double wk = weights[k];
      if (wk == 0.0) continue;
      auto seg = x0.segment(k * step_dim_, step_dim_);
      seg += static_cast<float>(pull * wk) * (a.target.segment(k * step_dim_, step_dim_) - seg);
    }
    SetDenoisedEstimate(ctx, c, x0);
  }
}

FrozenPrefix::FrozenPrefix(std::unique_ptr<StepHook> inner, int step_dim,
                           std::vector<GuidanceTarget> targets)
    : inner_(std::move(inner)), step_dim_(step_dim), aligned_(AlignDelayed(targets, step_dim)) {}

void FrozenPrefix::OnPrediction(StepContext& ctx) {
  if (inner_) inner_->OnPrediction(ctx);
  SGAD_DEMAND(static_cast<size_t>(ctx.sample->cols()) == aligned_.size());
  for (Eigen::Index c = 0; c < ctx.sample->cols(); ++c) {
    const DelayedTarget& a = aligned_[static_cast<size_t>(c)];
    if (!a.active || a.frozen == 0) continue;
    Eigen::VectorXf x0;
    if (!DenoisedEstimate(ctx, c, &x0)) continue;
    const Eigen::Index from = static_cast<Eigen::Index>(a.overlap.first) * step_dim_;
    const Eigen::Index count = static_cast<Eigen::Index>(a.frozen) * step_dim_;
    x0.segment(from, count) = a.target.segment(from, count);
    SetDenoisedEstimate(ctx, c, x0);
  }
}

void FrozenPrefix::OnStepEnd(StepContext& ctx) {
  if (inner_) inner_->OnStepEnd(ctx);
}

void FreezePrefix(Eigen::MatrixXd& chunk, const Eigen::MatrixXd& prior, const ChunkOverlap& overlap,
                  int delay) {
  const int f = FrozenCount(overlap, delay);
  for (int j = 0; j < f; ++j) {
    const int k = overlap.first + j;
    SGAD_DEMAND(k + overlap.shift < prior.cols() && k < chunk.cols());
    chunk.col(k) = prior.col(k + overlap.shift);
  }
}

}  // namespace sgad
