#include "service/samplers/guidance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/check/check.h"

namespace sgad {

GuidanceSpan MakeGuidanceSpan(const GuidanceTarget& target, int action_dim,
                              const std::string& overlap_mode) {
  SGAD_THROW_UNLESS(action_dim >= 1, "SelfGuidance: action_dim must be >= 1");
  const Eigen::Index size = target.prior.size();
  SGAD_THROW_UNLESS(size % action_dim == 0, "SelfGuidance: prior of size " + std::to_string(size) +
                                                " is not a multiple of A=" + std::to_string(action_dim));
  const int horizon = static_cast<int>(size / action_dim);
  const int h = target.overlap.shift;
  GuidanceSpan span;
  span.target = Eigen::VectorXf::Zero(size);
  int lead = 0;
  if (overlap_mode == "aligned") {
    span.first = target.overlap.first;
    span.last = std::min(target.overlap.last, horizon - 1 - h);
  } else if (overlap_mode == "reference") {
    // traj[:, 0:H-2] against prior_shifted[:, 1:H-1], prior_shifted padded with its last action.
    span.first = 0;
    span.last = horizon - 3;
    lead = 1;
  } else {
    SGAD_THROW("SelfGuidance: guidance_overlap must be 'aligned' or 'reference', not '" +
               overlap_mode + "'");
  }
  for (int k = std::max(span.first, 0); k <= span.last; ++k) {
    const int j = std::min(k + h + lead, horizon - 1);
    span.target.segment(k * action_dim, action_dim) = target.prior.segment(j * action_dim, action_dim);
  }
  return span;
}

double PerSampleScale(const GuidanceSettings& config, const Eigen::VectorXd& weights) {
  if (weights.size() == 0) return 0.0;
  if (config.beta_scale == "per_sample") return config.beta;
  SGAD_THROW_UNLESS(config.beta_scale == "reference",
                    "beta_scale must be 'reference' or 'per_sample', not '" + config.beta_scale + "'");
  const double s = weights.sum();
  return s > 0.0 ? config.beta / (static_cast<double>(config.reference_batch) * s) : 0.0;
}

double NextBetaFactor(const GuidanceSettings& config, double factor, double distance) {
  if (config.beta_rule != "consistency") return factor;
  SGAD_THROW_UNLESS(config.consistency_target > 0.0 && std::isfinite(distance) && distance >= 0.0,
                    "consistency rule: the prior distance must be finite and >= 0 and the target > 0");
  const double next =
      factor * std::exp(config.consistency_gain * (distance / config.consistency_target - 1.0));
  return std::clamp(next, config.beta_factor_min, config.beta_factor_max);
}

double ObservedMotion(const Eigen::MatrixXd& obs) {
  SGAD_THROW_UNLESS(obs.rows() >= 1 && obs.cols() >= 1,
                    "motion rule: the observation history is empty");
  SGAD_THROW_UNLESS(obs.allFinite(), "motion rule: the observation history is not finite");
  if (obs.cols() < 2) return 0.0;
  std::vector<double> change(static_cast<size_t>(obs.rows()));
  for (Eigen::Index i = 0; i < obs.rows(); ++i) {
    change[static_cast<size_t>(i)] = std::abs(obs(i, obs.cols() - 1) - obs(i, obs.cols() - 2));
  }
  std::sort(change.begin(), change.end());
  const size_t n = change.size();
  return n % 2 == 1 ? change[n / 2] : 0.5 * (change[n / 2 - 1] + change[n / 2]);
}

BetaRuleState NextBetaState(const GuidanceSettings& config, const BetaRuleState& state,
                            bool has_prior, double distance, const Eigen::MatrixXd& obs) {
  if (config.beta_rule == "fixed") return state;
  if (config.beta_rule == "consistency") {
    if (!has_prior) return state;
    BetaRuleState next = state;
    next.factor = NextBetaFactor(config, state.factor, distance);
    return next;
  }
  SGAD_THROW_UNLESS(config.beta_rule == "motion" || config.beta_rule == "motion_mean",
                    "beta_rule must be 'fixed', 'consistency', 'motion' or 'motion_mean', not '" +
                        config.beta_rule + "'");
  const double c = ObservedMotion(obs);
  BetaRuleState next;
  if (config.beta_rule == "motion") {
    next.signal = state.signal + std::clamp(c - state.signal, -config.motion_step, config.motion_step);
  } else {
    next.signal = (1.0 - config.motion_smoothing) * state.signal + config.motion_smoothing * c;
  }
  next.factor = std::clamp(std::exp(config.motion_gain * next.signal), config.beta_factor_min,
                           config.beta_factor_max);
  return next;
}

SelfGuidance::SelfGuidance(const GuidanceSettings& config, int action_dim,
                           std::vector<GuidanceTarget> targets)
    : beta_(config.beta),
      squared_(config.squared_norm),
      proximal_(config.guidance_form == "proximal"),
      start_(config.guidance_start),
      end_(config.guidance_end),
      action_dim_(action_dim),
      targets_(std::move(targets)) {
  SGAD_THROW_UNLESS(action_dim_ >= 1, "SelfGuidance: action_dim must be >= 1");
  SGAD_THROW_UNLESS(config.guidance_form == "proximal" || config.guidance_form == "reference",
                    "guidance_form must be 'proximal' or 'reference', not '" + config.guidance_form + "'");
  spans_.reserve(targets_.size());
  weights_.reserve(targets_.size());
  scales_.reserve(targets_.size());
  for (const GuidanceTarget& t : targets_) {
    if (!t.active) {
      spans_.emplace_back();
      weights_.emplace_back();
      scales_.push_back(0.0);
      continue;
    }
    spans_.push_back(MakeGuidanceSpan(t, action_dim_, config.guidance_overlap));
    Eigen::VectorXd w(spans_.back().size());
    for (int j = 0; j < w.size(); ++j) w[j] = std::pow(config.guidance_decay, j);
    scales_.push_back(PerSampleScale(config, w) * t.beta_factor);
    weights_.push_back(std::move(w));
  }
}

bool SelfGuidance::Guided(const StepContext& ctx) const {
  if (beta_ == 0.0 || ctx.num_steps <= 0) return false;
  const double f = static_cast<double>(ctx.step) / ctx.num_steps;
  return f >= start_ && f < end_;
}

bool SelfGuidance::Active(size_t column) const {
  return targets_[column].active && !spans_[column].empty();
}

double SelfGuidance::Loss(const Eigen::Ref<const Eigen::VectorXf>& x, int column) const {
  const size_t c = static_cast<size_t>(column);
  if (!targets_.at(c).active) return 0.0;
  const GuidanceSpan& span = spans_[c];
  const Eigen::VectorXd& w = weights_[c];
  const int a = action_dim_;
  double loss = 0.0;
  for (int j = 0; j < span.size(); ++j) {
    const int k = span.first + j;
    const double d = (x.segment(k * a, a) - span.target.segment(k * a, a)).cast<double>().norm();
    loss += w[j] * (squared_ ? d * d : d);
  }
  return loss;
}

void SelfGuidance::GradientStep(Eigen::Ref<Eigen::VectorXf> x, int column, double scale,
                                const Eigen::VectorXf* at) const {
  const GuidanceSpan& span = spans_[static_cast<size_t>(column)];
  const Eigen::VectorXd& w = weights_[static_cast<size_t>(column)];
  const int a = action_dim_;
  for (int j = 0; j < span.size(); ++j) {
    const int k = span.first + j;
    const Eigen::VectorXf point = at ? at->segment(k * a, a) : Eigen::VectorXf(x.segment(k * a, a));
    const Eigen::VectorXf diff = point - span.target.segment(k * a, a);
    double coeff = w[j];
    if (squared_) {
      coeff *= 2.0;
    } else {
      const double norm = diff.cast<double>().norm();
      if (norm == 0.0) continue;
      coeff /= norm;
    }
    x.segment(k * a, a) -= static_cast<float>(scale * coeff) * diff;
  }
}

void SelfGuidance::ProximalStep(Eigen::Ref<Eigen::VectorXf> x, int column, double lambda) const {
  const GuidanceSpan& span = spans_[static_cast<size_t>(column)];
  const Eigen::VectorXd& w = weights_[static_cast<size_t>(column)];
  const int a = action_dim_;
  const bool snap = !std::isfinite(lambda);
  for (int j = 0; j < span.size(); ++j) {
    const int k = span.first + j;
    const auto p = span.target.segment(k * a, a);
    auto xk = x.segment(k * a, a);
    if (snap || w[j] == 0.0) {
      if (snap && w[j] > 0.0) xk = p;
      continue;
    }
    if (squared_) {
      // argmin_y 1/2|y-x|^2 + lambda w |y-p|^2  =>  y = (x + 2 lambda w p) / (1 + 2 lambda w)
      const double c = 2.0 * lambda * w[j];
      xk = ((xk.cast<double>() + c * p.cast<double>()) / (1.0 + c)).cast<float>();
    } else {
      // argmin_y 1/2|y-x|^2 + lambda w |y-p|  =>  y = p + (x-p) max(0, 1 - lambda w / |x-p|)
      const Eigen::VectorXd diff = (xk - p).cast<double>();
      const double norm = diff.norm();
      const double keep = norm > 0 ? std::max(0.0, 1.0 - lambda * w[j] / norm) : 0.0;
      xk = (p.cast<double>() + keep * diff).cast<float>();
    }
  }
}

bool DenoisedEstimate(const StepContext& ctx, Eigen::Index c, Eigen::VectorXf* x0) {
  const double s = ctx.signal_scale, n = ctx.noise_scale;
  const Matrix& x = *ctx.sample;
  const Matrix& pred = *ctx.prediction;
  switch (ctx.kind) {
    case Prediction::kEpsilon:
      if (!(s > 0.0) || !(n > 0.0)) return false;
      *x0 = (x.col(c) - static_cast<float>(n) * pred.col(c)) / static_cast<float>(s);
      return true;
    case Prediction::kSample:
      *x0 = pred.col(c);
      return true;
    case Prediction::kVelocity:
      if (!(n > 0.0)) return false;
      *x0 = x.col(c) + static_cast<float>(n) * pred.col(c);
      return true;
  }
  return false;
}

void SetDenoisedEstimate(StepContext& ctx, Eigen::Index c, const Eigen::VectorXf& x0) {
  const double s = ctx.signal_scale, n = ctx.noise_scale;
  const Matrix& x = *ctx.sample;
  Matrix& pred = *ctx.prediction;
  switch (ctx.kind) {
    case Prediction::kEpsilon:
      pred.col(c) = (x.col(c) - static_cast<float>(s) * x0) / static_cast<float>(n);
      break;
    case Prediction::kSample:
      pred.col(c) = x0;
      break;
    case Prediction::kVelocity:
      pred.col(c) = (x0 - x.col(c)) / static_cast<float>(n);
      break;
  }
}

void SelfGuidance::OnPrediction(StepContext& ctx) {
  if (!Guided(ctx)) return;
  Matrix& x = *ctx.sample;
  Matrix& pred = *ctx.prediction;
  SGAD_DEMAND(static_cast<size_t>(x.cols()) == targets_.size());
  const double s = ctx.signal_scale, n = ctx.noise_scale;
  bool any = false;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (!Active(static_cast<size_t>(c))) continue;
    any = true;
    const int col = static_cast<int>(c);
    const double scale = scales_[static_cast<size_t>(c)];
    if (proximal_) {
      if (n <= 0.0) continue;  // a clean sample: nothing to steer
      Eigen::VectorXf x0;
      if (!DenoisedEstimate(ctx, c, &x0)) continue;
      const double lambda = s > 0.0 ? scale * n / s : std::numeric_limits<double>::infinity();
      ProximalStep(x0, col, lambda);
      SetDenoisedEstimate(ctx, c, x0);
    } else if (ctx.kind == Prediction::kEpsilon) {
      // eps <- eps + scale * dL/dx_t, i.e. a gradient step of -scale on eps.
      Eigen::VectorXf at = x.col(c);
      Eigen::VectorXf delta = Eigen::VectorXf::Zero(x.rows());
      GradientStep(delta, col, scale, &at);
      pred.col(c) -= delta;
    } else if (ctx.kind == Prediction::kSample && s > 0.0) {
      // The eps update at the variance-preserving point, expressed on D.
      Eigen::VectorXf at = x.col(c) / static_cast<float>(std::sqrt(s * s + n * n));
      Eigen::VectorXf delta = Eigen::VectorXf::Zero(x.rows());
      GradientStep(delta, col, scale, &at);
      pred.col(c) += static_cast<float>(n / s) * delta;
    }
  }
  if (any) ++guided_evaluations_;
}

void SelfGuidance::OnStepEnd(StepContext& ctx) {
  if (proximal_ || ctx.kind != Prediction::kVelocity || !Guided(ctx)) return;
  // Flow matching, reference form: after the Euler step a <- a + dt v, the guidance term
  // is integrated implicitly over the same dt, a <- prox_{dt scale L}(a). It moves toward
  // the prior by at most the gap (no overshoot for any scale) and is a no-op at scale 0.
  const double dt = 1.0 / ctx.num_steps;
  Matrix& x = *ctx.sample;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (!Active(static_cast<size_t>(c))) continue;
    Eigen::Ref<Eigen::VectorXf> col = x.col(c);
    ProximalStep(col, static_cast<int>(c), dt * scales_[static_cast<size_t>(c)]);
  }
}

}  // namespace sgad
