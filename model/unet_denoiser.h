#pragma once

// Conditional 1-D temporal U-Net denoiser (network type "unet1d"), the convolutional
// network of Diffusion Policy, over the H positions of a trajectory with D channels.
//
//   level -> sinusoidal(E) -> Linear(E,4E) -> Mish -> Linear(4E,E) = t_emb
//   g     = Mish([t_emb; obs])                    (E + O*To; E without conditioning)
//   x (D*H x B) read as (D x H*B): channel d of position l of sample b
//   dims  = down_dims [d_0 .. d_{n-1}], ins = [D, d_0 .. d_{n-2}]
//   down level i:  x = Res(ins_i, d_i)(x); x = Res(d_i, d_i)(x); skip_i = x;
//                  x = Conv1d(d_i, d_i, 3, stride 2, pad 1)(x)     (not after level n-1)
//   mid:           x = Res(d_{n-1}, d_{n-1}) twice
//   up level u = 0 .. n-2, i = n-1-u:
//                  x = cat(x, skip_i) (channels);  x = Res(2 d_i, d_{i-1})(x);
//                  x = Res(d_{i-1}, d_{i-1})(x);
//                  x = Conv1d(d_{i-1}, d_{i-1}, 3, pad 1)(nearest-upsample-x2(x))
//   final:         out = Conv1d(d_0, D, 1)(Conv1dBlock(d_0, d_0, k)(x))
//
// Res is ConditionalResidualBlock (model/conv_layers.h) with kernel k and GroupNorm of
// n_groups groups, each FiLM-conditioned on g. There are n-1 downsamplings and n-1
// upsamplings, so H must be divisible by 2^(n-1). skip_0 is not used, as in Diffusion
// Policy. Upsampling is nearest-neighbour x2 followed by a 3-wide convolution, where
// Diffusion Policy uses a transposed convolution (4 wide, stride 2): the same receptive
// field, without the transposed convolution's checkerboard pattern.
//
// Tensor names (each /weight and /bias): time/fc1, time/fc2;
// down/<i>/res/<j>/{conv0,norm0,film,conv1,norm1[,residual]}, down/<i>/downsample;
// mid/<j>/{...}; up/<u>/res/<j>/{...}, up/<u>/upsample; final/conv, final/norm, final/out.
// Conv weights are (cout x k*cin), column j*cin + c multiplying channel c at offset
// j - k/2; norm weight is gamma and bias beta.

#include <memory>
#include <vector>

#include "model/conv_layers.h"
#include "model/denoiser.h"
#include "model/layers.h"

namespace sgad {

/// Parameters of a unet1d network of `config` for per-step width `step_dim` and
/// conditioning `cond_dim` (O*To, 0 without it), counted without building it. Assumes a
/// config that ValidateUnetConfig accepts. Thread-safe.
int64_t UnetParameterCount(const NetworkConfig& config, int step_dim, int cond_dim);

/// Checks the unet1d keys of `config` for a trajectory of `horizon` steps: down_dims not
/// empty and positive, kernel_size odd, n_groups dividing every down_dims entry, horizon
/// divisible by 2^(levels-1). Throws ConfigError naming `prefix` + the key (e.g.
/// "policy.network.n_groups", or `horizon_key` for the horizon). Thread-safe.
void ValidateUnetConfig(const NetworkConfig& config, int horizon, const std::string& prefix,
                        const std::string& horizon_key);

/// The conditional 1-D temporal U-Net (see the file comment). Forward and Backward are
/// const: concurrent callers each use their own Tape.
template <typename S>
class UnetDenoiser final : public DenoiserT<S> {
 public:
  /// Builds and initializes the network (uniform +-1/sqrt(fan_in) for weights and
  /// biases, GroupNorm gamma 1 and beta 0, from `seed`); uses config.time_embed_dim,
  /// down_dims, kernel_size, n_groups. Throws ConfigError for a config
  /// ValidateUnetConfig rejects (keys named "network.<key>", "horizon") and
  /// std::invalid_argument for an empty shape.
  UnetDenoiser(const NetworkConfig& config, const DenoiserShape& shape, uint64_t seed);

  std::unique_ptr<typename DenoiserT<S>::Tape> NewTape() const override;
  void Forward(const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& obs,
               const Eigen::Ref<const VectorT<S>>& level, MatrixT<S>* out,
               typename DenoiserT<S>::Tape* tape) const override;
  void Backward(typename DenoiserT<S>::Tape* tape, const Eigen::Ref<const MatrixT<S>>& dout,
                VectorT<S>* grad, MatrixT<S>* dx) const override;
  int64_t MultiplyAddsPerSample() const override;

 private:
  struct UnetTape;
  NetworkConfig config_;
  int levels_ = 0;
  Linear<S> time_fc1_, time_fc2_;
  /// Residual blocks in execution order: down (2 per level), mid (2), up (2 per level).
  std::vector<ConditionalResidualBlock<S>> res_;
  std::vector<Conv1d<S>> downsample_;  ///< levels - 1
  std::vector<Conv1d<S>> upsample_;    ///< levels - 1
  Conv1dBlock<S> final_block_;
  Conv1d<S> final_out_;
};

}  // namespace sgad
