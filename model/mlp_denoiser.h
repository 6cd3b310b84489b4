#pragma once

// Residual MLP denoiser with FiLM conditioning: the default, CPU-friendly network.
//
//   level -> sinusoidal(E) -> Linear(E,4E) -> Mish -> Linear(4E,E) = t_emb
//   cond  = Mish([t_emb; obs])                       (E + O*To)
//   h     = Linear_in(x)                             (W)
//   block k (k = 0..num_blocks-1):
//     a = Mish(Linear_k1(h));  f = (1 + scale_k) .* a + shift_k,
//         [scale_k; shift_k] = Linear_kfilm(cond)
//     h = h + Mish(Linear_k2(f))
//   out   = Linear_out(h)                            (A*H)
//
// Tensor names: time/fc1, time/fc2, input, blocks/<k>/{fc1,film,fc2}, output, each with
// /weight and /bias.

#include <memory>
#include <vector>

#include "model/denoiser.h"
#include "model/layers.h"

namespace sgad {

/// One FiLM-conditioned residual block: h + Mish(fc2((1+scale).*Mish(fc1(h)) + shift)).
/// Exposed for the per-layer gradient checks. Thread-safe (const methods, no state).
template <typename S>
class FilmResidualBlock {
 public:
  /// What Forward records for Backward, and Backward's scratch (reused across calls).
  struct Cache {
    MatrixT<S> h1, a1, film, f, h2;
    MatrixT<S> dh2, df, da1, dfilm, dh1, dcond;
  };

  FilmResidualBlock() = default;
  /// Registers "<name>/fc1", "<name>/film", "<name>/fc2" for width `width` and a
  /// conditioning vector of `cond_dim`.
  FilmResidualBlock(ParameterLayout* layout, const std::string& name, int width, int cond_dim);

  /// Initializes this block's tensors.
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const;
  /// y = block(h; cond) where cond is the already-activated conditioning (cond_dim x B).
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& h, const Eigen::Ref<const MatrixT<S>>& cond,
               MatrixT<S>* y, Cache* cache) const;
  /// Accumulates parameter gradients; writes dL/dh and adds dL/dcond into *dcond.
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& h, const Eigen::Ref<const MatrixT<S>>& cond,
                Cache* cache, const Eigen::Ref<const MatrixT<S>>& dy, VectorT<S>* grad,
                MatrixT<S>* dh, MatrixT<S>* dcond) const;
  /// Multiply-adds per sample.
  int64_t MultiplyAdds() const { return fc1_.MultiplyAdds() + film_.MultiplyAdds() + fc2_.MultiplyAdds(); }

 private:
  Linear<S> fc1_, film_, fc2_;
};

/// The residual MLP denoiser (see the file comment).
template <typename S>
class ResidualMlpDenoiser final : public DenoiserT<S> {
 public:
  /// Builds and initializes the network; config.hidden_dim, num_blocks, time_embed_dim.
  ResidualMlpDenoiser(const NetworkConfig& config, const DenoiserShape& shape, uint64_t seed);

  std::unique_ptr<typename DenoiserT<S>::Tape> NewTape() const override;
  void Forward(const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& obs,
               const Eigen::Ref<const VectorT<S>>& level, MatrixT<S>* out,
               typename DenoiserT<S>::Tape* tape) const override;
  void Backward(typename DenoiserT<S>::Tape* tape, const Eigen::Ref<const MatrixT<S>>& dout,
                VectorT<S>* grad, MatrixT<S>* dx) const override;
  int64_t MultiplyAddsPerSample() const override;

 private:
  struct MlpTape;
  NetworkConfig config_;
  Linear<S> time_fc1_, time_fc2_, input_, output_;
  std::vector<FilmResidualBlock<S>> blocks_;
};

}  // namespace sgad
