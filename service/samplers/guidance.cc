#include "service/samplers/guidance.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sgad {

SelfGuidance::SelfGuidance(const GuidanceSettings& config, int action_dim,
                           std::vector<GuidanceTarget> targets)
    : beta_(config.beta),
      squared_(config.squared_norm),
      proximal_(config.guidance_form == "proximal"),
      start_(config.guidance_start),
      end_(config.guidance_end),
      action_dim_(action_dim),
      targets_(std::move(targets)) {
  if (action_dim_ < 1) throw std::invalid_argument("SelfGuidance: action_dim must be >= 1");
  weights_.reserve(targets_.size());
  for (const GuidanceTarget& t : targets_) {
    if (t.active && t.prior.size() % action_dim_ != 0) {
      throw std::invalid_argument("SelfGuidance: prior of size " + std::to_string(t.prior.size()) +
                                  " is not a multiple of A=" + std::to_string(action_dim_));
    }
    weights_.push_back(t.active ? GuidanceWeights(t.overlap, config.guidance_decay)
                                : Eigen::VectorXd());
  }
}

bool SelfGuidance::Guided(const StepContext& ctx) const {
  if (beta_ == 0.0 || ctx.num_steps <= 0) return false;
  const double f = static_cast<double>(ctx.step) / ctx.num_steps;
  return f >= start_ && f < end_;
}

double SelfGuidance::Loss(const Eigen::Ref<const Eigen::VectorXf>& x, int column) const {
  const GuidanceTarget& t = targets_.at(static_cast<size_t>(column));
  if (!t.active) return 0.0;
  const Eigen::VectorXd& w = weights_[static_cast<size_t>(column)];
  const int a = action_dim_;
  double loss = 0.0;
  for (int j = 0; j < t.overlap.size(); ++j) {
    const int k = t.overlap.first + j;
    const double d = (x.segment(k * a, a) - t.prior.segment((k + t.overlap.shift) * a, a))
                         .cast<double>()
                         .norm();
    loss += w[j] * (squared_ ? d * d : d);
  }
  return loss;
}

void SelfGuidance::GradientStep(Eigen::Ref<Eigen::VectorXf> x, int column, double scale,
                                const Eigen::VectorXf* at) const {
  const GuidanceTarget& t = targets_[static_cast<size_t>(column)];
  const Eigen::VectorXd& w = weights_[static_cast<size_t>(column)];
  const int a = action_dim_;
  for (int j = 0; j < t.overlap.size(); ++j) {
    const int k = t.overlap.first + j;
    const Eigen::VectorXf point = at ? at->segment(k * a, a) : Eigen::VectorXf(x.segment(k * a, a));
    const Eigen::VectorXf diff = point - t.prior.segment((k + t.overlap.shift) * a, a);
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
  const GuidanceTarget& t = targets_[static_cast<size_t>(column)];
  const Eigen::VectorXd& w = weights_[static_cast<size_t>(column)];
  const int a = action_dim_;
  const bool snap = !std::isfinite(lambda);
  for (int j = 0; j < t.overlap.size(); ++j) {
    const int k = t.overlap.first + j;
    const auto p = t.prior.segment((k + t.overlap.shift) * a, a);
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

void SelfGuidance::OnPrediction(StepContext& ctx) {
  if (!Guided(ctx)) return;
  Matrix& x = *ctx.sample;
  Matrix& pred = *ctx.prediction;
  if (static_cast<size_t>(x.cols()) != targets_.size()) {
    throw std::logic_error("SelfGuidance: batch of " + std::to_string(x.cols()) +
                           " samples for " + std::to_string(targets_.size()) + " targets");
  }
  const double s = ctx.signal_scale, n = ctx.noise_scale;
  bool any = false;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (!targets_[static_cast<size_t>(c)].active ||
        targets_[static_cast<size_t>(c)].overlap.empty()) {
      continue;
    }
    any = true;
    const int col = static_cast<int>(c);
    if (proximal_) {
      if (n <= 0.0) continue;  // a clean sample: nothing to steer
      Eigen::VectorXf x0;
      switch (ctx.kind) {
        case Prediction::kEpsilon:
          if (s <= 0.0) continue;
          x0 = (x.col(c) - static_cast<float>(n) * pred.col(c)) / static_cast<float>(s);
          break;
        case Prediction::kSample:
          x0 = pred.col(c);
          break;
        case Prediction::kVelocity:
          x0 = x.col(c) + static_cast<float>(n) * pred.col(c);
          break;
      }
      const double lambda =
          s > 0.0 ? beta_ * n / s : std::numeric_limits<double>::infinity();
      ProximalStep(x0, col, lambda);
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
    } else if (ctx.kind == Prediction::kEpsilon) {
      // eps <- eps + beta * dL/dx_t, i.e. a gradient step of -beta on eps.
      Eigen::VectorXf at = x.col(c);
      Eigen::VectorXf delta = Eigen::VectorXf::Zero(x.rows());
      GradientStep(delta, col, beta_, &at);
      pred.col(c) -= delta;
    } else if (ctx.kind == Prediction::kSample && s > 0.0) {
      // The eps update at the variance-preserving point, expressed on D.
      Eigen::VectorXf at = x.col(c) / static_cast<float>(std::sqrt(s * s + n * n));
      Eigen::VectorXf delta = Eigen::VectorXf::Zero(x.rows());
      GradientStep(delta, col, beta_, &at);
      pred.col(c) += static_cast<float>(n / s) * delta;
    }
  }
  if (any) ++guided_evaluations_;
}

void SelfGuidance::OnStepEnd(StepContext& ctx) {
  if (proximal_ || ctx.kind != Prediction::kVelocity || !Guided(ctx)) return;
  Matrix& x = *ctx.sample;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (!targets_[static_cast<size_t>(c)].active) continue;
    Eigen::Ref<Eigen::VectorXf> col = x.col(c);
    GradientStep(col, static_cast<int>(c), beta_, nullptr);
  }
}

}  // namespace sgad
