#pragma once

// The denoiser interface: a network mapping a noisy action chunk, its observation
// conditioning and a noise level to the scheduler's prediction (epsilon, x0 or velocity).
// Concrete networks (the residual MLP, model/mlp_denoiser.h, and the 1-D temporal conv
// U-Net, model/unet_denoiser.h) differ only in how they use the flat inputs below.

#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "model/parameters.h"
#include "model/policy_config.h"

namespace sgad {

/// Sizes a denoiser is built for. A trajectory is flattened column-major from (D x H),
/// i.e. element (d, k) at k*D + d; an observation history likewise from (O x To).
struct DenoiserShape {
  int step_dim = 0;     ///< D: per-step width of the denoised trajectory (A, or A + O)
  int horizon = 0;      ///< H
  int obs_dim = 0;      ///< O of the conditioning; 0 for a network without it
  int obs_horizon = 0;  ///< To

  /// D * H: rows of a flattened trajectory.
  int sample_dim() const { return step_dim * horizon; }
  /// O * To: rows of a flattened observation history.
  int cond_dim() const { return obs_dim * obs_horizon; }
};

/// A denoiser network with scalar S. Parameters live in one flat vector described by
/// layout(); forward and backward are const, so one network may serve concurrent
/// callers as long as each uses its own Tape and gradient buffer.
template <typename S>
class DenoiserT {
 public:
  /// Activations a forward pass records for its backward pass. Opaque to callers.
  class Tape {
   public:
    virtual ~Tape() = default;
  };

  virtual ~DenoiserT() = default;

  /// The sizes this network was built for.
  const DenoiserShape& shape() const { return shape_; }
  /// Names and shapes of all parameter tensors.
  const ParameterLayout& layout() const { return layout_; }
  /// The flat parameter vector (layout().size() elements).
  const VectorT<S>& params() const { return params_; }
  /// Mutable parameters, e.g. for the optimizer or loading weights.
  VectorT<S>& mutable_params() { return params_; }

  /// An empty tape for Forward/Backward of this network.
  virtual std::unique_ptr<Tape> NewTape() const = 0;

  /// Batched forward pass. x: (sample_dim x B) noisy chunks, obs: (cond_dim x B)
  /// normalized observation histories, level: (B) noise levels in the scheduler's
  /// embedding units. Writes out (sample_dim x B). With a tape, records what Backward
  /// needs and reuses its buffers (pass one in repeated calls to avoid allocations).
  virtual void Forward(const Eigen::Ref<const MatrixT<S>>& x,
                       const Eigen::Ref<const MatrixT<S>>& obs,
                       const Eigen::Ref<const VectorT<S>>& level, MatrixT<S>* out,
                       Tape* tape) const = 0;

  /// Backward pass of the Forward that filled `tape` (which also holds the scratch
  /// buffers, reused across calls): accumulates dL/dparams into `grad`
  /// (layout().size() elements) and, if `dx` is not null, writes dL/dx.
  virtual void Backward(Tape* tape, const Eigen::Ref<const MatrixT<S>>& dout, VectorT<S>* grad,
                        MatrixT<S>* dx) const = 0;

  /// Multiply-adds of one forward pass for one sample (for achieved-GFLOP/s figures).
  virtual int64_t MultiplyAddsPerSample() const = 0;

 protected:
  explicit DenoiserT(const DenoiserShape& shape) : shape_(shape) {}
  /// Sizes the parameter vector to the layout built by the subclass (zeros).
  void AllocateParams() { params_ = VectorT<S>::Zero(layout_.size()); }

  DenoiserShape shape_;
  ParameterLayout layout_;
  VectorT<S> params_;
};

/// The single-precision denoiser used for training and inference.
using Denoiser = DenoiserT<float>;

/// The sizes of the denoiser `config` describes (obs_dim and action_dim must be set):
/// D = config.step_dim(), and no conditioning when !config.obs_as_global_cond.
/// Throws std::invalid_argument when they are not.
DenoiserShape ShapeOf(const PolicyConfig& config);

/// Builds the network named by config.type ("residual_mlp" or "unet1d") for `shape`,
/// initialized from `seed`. Throws std::invalid_argument for an unknown type or a
/// zero-sized shape, and ConfigError, naming the key, for unet1d settings that do not fit
/// the shape (see ValidateUnetConfig).
template <typename S>
std::unique_ptr<DenoiserT<S>> MakeDenoiser(const NetworkConfig& config, const DenoiserShape& shape,
                                           uint64_t seed);

}  // namespace sgad
