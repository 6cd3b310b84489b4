#pragma once

// Building blocks of the temporal convolutional U-Net, each with a forward pass and a
// hand-written backward pass, in the style of model/layers.h.
//
// Sequence activations are (channels x L*B) matrices: column b*L + l holds position l of
// sample b (L positions per sample). A flat trajectory batch (D*H x B), each column a
// column-major (D x H) matrix, is the same memory read as (D x H*B).
//
// Convolutions run as im2col + one matrix product: the im2col matrix (k*cin x Lout*B)
// holds, in column b*Lout + o, the k input columns of sample b that output position o
// reads (row j*cin + c is channel c at input position o*stride + j - pad, zero outside
// the sample), so no column ever mixes samples. For float the product is the
// batch-invariant kernels::MatMul and every other step is a per-element IEEE operation
// or a per-sample reduction in a fixed order, so a sample's result has the same bits in
// any batch; double uses Eigen (for the gradient checks).
//
// All functions here are pure (no hidden state) and thread-safe for distinct outputs.

#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "common/check/check.h"
#include "model/layers.h"
#include "model/parameters.h"
#include "model/rng.h"

namespace sgad {

/// Columns per sample of a sequence activation with `cols` columns and `len` positions
/// per sample: the batch size B = cols / len. Throws std::invalid_argument unless len
/// divides cols.
inline Eigen::Index SequenceBatch(Eigen::Index cols, int len, const char* what) {
  SGAD_THROW_UNLESS(len > 0 && cols % len == 0,
                    std::string(what) + ": " + std::to_string(cols) +
                        " columns are not a whole number of samples of length " +
                        std::to_string(len));
  return cols / len;
}

/// 1-D convolution over positions, y = W * x + b, with W (cout x k*cin) (column
/// j*cin + c: input channel c at offset j - pad), b (cout), zero padding `pad` on both
/// ends of every sample and stride `stride`. Holds only tensor indices; the values live
/// in a flat parameter vector. Thread-safe (const methods).
template <typename S>
class Conv1d {
 public:
  Conv1d() = default;
  /// Registers "<name>/weight" (cout x k*cin) and "<name>/bias" (cout) in `layout`.
  Conv1d(ParameterLayout* layout, const std::string& name, int cin, int cout, int kernel,
         int stride, int pad)
      : cin_(cin), cout_(cout), k_(kernel), stride_(stride), pad_(pad),
        weight_(layout->AddMatrix(name + "/weight", cout, kernel * cin)),
        bias_(layout->AddVector(name + "/bias", cout)) {
    SGAD_THROW_UNLESS(cin > 0 && cout > 0 && kernel > 0 && stride > 0 && pad >= 0,
                      "Conv1d '" + name + "': channels, kernel and stride must be positive");
  }

  /// Input channels.
  int cin() const { return cin_; }
  /// Output channels.
  int cout() const { return cout_; }
  /// Output positions per sample for `len` input positions.
  int OutLength(int len) const { return (len + 2 * pad_ - k_) / stride_ + 1; }
  /// Multiply-adds per sample of one forward pass over `len` input positions.
  int64_t MultiplyAdds(int len) const {
    return static_cast<int64_t>(cout_) * cin_ * k_ * OutLength(len);
  }

  /// PyTorch's default initialization: W and b uniform in +-1/sqrt(cin * k).
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const {
    const double bound = 1.0 / std::sqrt(static_cast<double>(cin_) * k_);
    for (int id : {weight_, bias_}) {
      auto t = TensorView(params, layout.tensor(id));
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        t.data()[i] = static_cast<S>((2.0 * rng.Uniform() - 1.0) * bound);
      }
    }
  }

  /// y (cout x OutLength(len)*B) = conv(x) for x (cin x len*B). `col` is scratch for the
  /// im2col matrix (unused, and may be null, for a 1-wide kernel without padding); one
  /// buffer per layer keeps its size across calls. y must not be x.
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, int len, MatrixT<S>* col,
               MatrixT<S>* y) const {
    SGAD_THROW_UNLESS(x.rows() == cin_, "Conv1d: input has " + std::to_string(x.rows()) +
                                            " channels, expected " + std::to_string(cin_));
    const Eigen::Index batch = SequenceBatch(x.cols(), len, "Conv1d");
    const int lout = OutLength(len);
    SGAD_THROW_UNLESS(lout > 0, "Conv1d: input of length " + std::to_string(len) +
                                    " is shorter than the kernel");
    const auto w = TensorView(params, layout.tensor(weight_));
    const auto b = TensorView(params, layout.tensor(bias_));
    const bool direct = IsPointwise();
    if (!direct) Im2Col(x, len, col);
    y->resize(cout_, lout * batch);
    if constexpr (std::is_same_v<S, float>) {
      const kernels::StridedMatrix op = direct ? KernelOperand(x) : KernelOperand(*col);
      kernels::MatMul(w.data(), cout_, cout_, static_cast<int64_t>(k_) * cin_, op, b.data(), false,
                      y->data(), cout_);
    } else {
      if (direct) {
        y->noalias() = w * x;
      } else {
        y->noalias() = w * (*col);
      }
      y->colwise() += b.col(0);
    }
  }

  /// Accumulates dL/dW and dL/db into `grad` and, when `dx` is not null, writes dL/dx
  /// (cin x len*B) for the Forward of x that gave dy. `col` is scratch (the im2col
  /// matrix is rebuilt from x); `dcol` is scratch for dL/d(im2col); both unused, and may
  /// be null, for a 1-wide kernel without padding.
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& x, int len,
                const Eigen::Ref<const MatrixT<S>>& dy, MatrixT<S>* col, MatrixT<S>* dcol,
                VectorT<S>* grad, MatrixT<S>* dx) const {
    const Eigen::Index batch = SequenceBatch(x.cols(), len, "Conv1d::Backward");
    const int lout = OutLength(len);
    SGAD_THROW_UNLESS(x.rows() == cin_ && dy.rows() == cout_ && dy.cols() == lout * batch,
                      "Conv1d::Backward: expected x (" + std::to_string(cin_) + " x L*B) and dy (" +
                          std::to_string(cout_) + " x " + std::to_string(lout * batch) +
                          "), got " + std::to_string(x.rows()) + " x " +
                          std::to_string(x.cols()) + " and " + std::to_string(dy.rows()) +
                          " x " + std::to_string(dy.cols()));
    auto gw = TensorView(*grad, layout.tensor(weight_));
    auto gb = TensorView(*grad, layout.tensor(bias_));
    const bool direct = IsPointwise();
    if (!direct) Im2Col(x, len, col);
    const int64_t kc = static_cast<int64_t>(k_) * cin_;
    if constexpr (std::is_same_v<S, float>) {
      const kernels::StridedMatrix opt =
          direct ? KernelOperandTransposed(x) : KernelOperandTransposed(*col);
      // gw (cout x k*cin) += dy (cout x N) col^T (N x k*cin).
      kernels::MatMul(dy.data(), dy.outerStride(), cout_, dy.cols(), opt, nullptr, true,
                      gw.data(), cout_);
      gb.col(0) += dy.rowwise().sum();
      if (dx) {
        thread_local MatrixT<float> wt;
        wt = TensorView(params, layout.tensor(weight_)).transpose();
        MatrixT<float>* target = direct ? dx : dcol;
        target->resize(kc, dy.cols());
        kernels::MatMul(wt.data(), kc, kc, cout_, KernelOperand(dy), nullptr, false,
                        target->data(), kc);
      }
    } else {
      if (direct) {
        gw.noalias() += dy * x.transpose();
      } else {
        gw.noalias() += dy * col->transpose();
      }
      gb.col(0) += dy.rowwise().sum();
      if (dx) {
        const auto w = TensorView(params, layout.tensor(weight_));
        if (direct) {
          dx->noalias() = w.transpose() * dy;
        } else {
          dcol->noalias() = w.transpose() * dy;
        }
      }
    }
    if (dx && !direct) Col2Im(*dcol, len, batch, dx);
  }

 private:
  bool IsPointwise() const { return k_ == 1 && stride_ == 1 && pad_ == 0; }

  /// col (k*cin x Lout*B) from x (cin x len*B); zeros where a tap falls outside a sample.
  void Im2Col(const Eigen::Ref<const MatrixT<S>>& x, int len, MatrixT<S>* col) const {
    const Eigen::Index batch = x.cols() / len;
    const int lout = OutLength(len);
    col->resize(static_cast<Eigen::Index>(k_) * cin_, lout * batch);
    for (Eigen::Index b = 0; b < batch; ++b) {
      for (int o = 0; o < lout; ++o) {
        S* dst = col->col(b * lout + o).data();
        for (int j = 0; j < k_; ++j) {
          const int src = o * stride_ + j - pad_;
          if (src < 0 || src >= len) {
            for (int c = 0; c < cin_; ++c) dst[j * cin_ + c] = S(0);
          } else {
            const S* from = x.col(b * len + src).data();
            for (int c = 0; c < cin_; ++c) dst[j * cin_ + c] = from[c];
          }
        }
      }
    }
  }

  /// dx (cin x len*B) = the scatter-add of dcol's taps back to their input positions, in
  /// a fixed order (output position, then tap).
  void Col2Im(const MatrixT<S>& dcol, int len, Eigen::Index batch, MatrixT<S>* dx) const {
    const int lout = OutLength(len);
    dx->setZero(cin_, len * batch);
    for (Eigen::Index b = 0; b < batch; ++b) {
      for (int o = 0; o < lout; ++o) {
        const S* from = dcol.col(b * lout + o).data();
        for (int j = 0; j < k_; ++j) {
          const int src = o * stride_ + j - pad_;
          if (src < 0 || src >= len) continue;
          S* dst = dx->col(b * len + src).data();
          for (int c = 0; c < cin_; ++c) dst[c] += from[j * cin_ + c];
        }
      }
    }
  }

  int cin_ = 0, cout_ = 0, k_ = 1, stride_ = 1, pad_ = 0;
  int weight_ = -1, bias_ = -1;
};

/// Group normalization of a sequence activation: per sample and per group of
/// channels/groups consecutive channels, over those channels and all L positions,
/// y = gamma .* (x - mean) / sqrt(var + eps) + beta with the biased variance, eps 1e-5
/// and a learned per-channel gamma ("<name>/weight") and beta ("<name>/bias").
/// Statistics are summed in double, positions then channels in order, one sample at a
/// time. Thread-safe (const methods).
template <typename S>
class GroupNorm {
 public:
  /// What Forward records for Backward: the normalized input and each (group, sample)'s
  /// 1/sqrt(var + eps).
  struct Cache {
    MatrixT<S> xhat;  ///< (channels x L*B)
    MatrixT<S> rstd;  ///< (groups x B)
  };

  GroupNorm() = default;
  /// Registers "<name>/weight" and "<name>/bias" (channels each). Throws
  /// std::invalid_argument unless groups divides channels.
  GroupNorm(ParameterLayout* layout, const std::string& name, int channels, int groups)
      : channels_(channels), groups_(groups) {
    SGAD_THROW_UNLESS(channels > 0 && groups > 0 && channels % groups == 0,
                      "GroupNorm '" + name + "': " + std::to_string(groups) +
                          " groups do not divide " + std::to_string(channels) + " channels");
    gamma_ = layout->AddVector(name + "/weight", channels);
    beta_ = layout->AddVector(name + "/bias", channels);
  }

  /// Channels normalized.
  int channels() const { return channels_; }

  /// PyTorch's default: gamma 1, beta 0 (draws nothing from rng).
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng&) const {
    TensorView(params, layout.tensor(gamma_)).setOnes();
    TensorView(params, layout.tensor(beta_)).setZero();
  }

  /// y = GroupNorm(x) for x (channels x len*B); records xhat and rstd in `cache`.
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, int len, MatrixT<S>* y, Cache* cache) const {
    SGAD_THROW_UNLESS(x.rows() == channels_, "GroupNorm: input has " + std::to_string(x.rows()) +
                                                 " channels, expected " +
                                                 std::to_string(channels_));
    const Eigen::Index batch = SequenceBatch(x.cols(), len, "GroupNorm");
    const auto gamma = TensorView(params, layout.tensor(gamma_));
    const auto beta = TensorView(params, layout.tensor(beta_));
    const int cg = channels_ / groups_;
    const double count = static_cast<double>(cg) * len;
    cache->xhat.resize(channels_, x.cols());
    cache->rstd.resize(groups_, batch);
    y->resize(channels_, x.cols());
    for (Eigen::Index b = 0; b < batch; ++b) {
      for (int g = 0; g < groups_; ++g) {
        const int c0 = g * cg;
        double sum = 0;
        for (int l = 0; l < len; ++l) {
          for (int c = c0; c < c0 + cg; ++c) sum += static_cast<double>(x(c, b * len + l));
        }
        const double mean = sum / count;
        double sq = 0;
        for (int l = 0; l < len; ++l) {
          for (int c = c0; c < c0 + cg; ++c) {
            const double d = static_cast<double>(x(c, b * len + l)) - mean;
            sq += d * d;
          }
        }
        const double rstd = 1.0 / std::sqrt(sq / count + kEps);
        cache->rstd(g, b) = static_cast<S>(rstd);
        for (int l = 0; l < len; ++l) {
          for (int c = c0; c < c0 + cg; ++c) {
            const Eigen::Index j = b * len + l;
            const S xh = static_cast<S>((static_cast<double>(x(c, j)) - mean) * rstd);
            cache->xhat(c, j) = xh;
            (*y)(c, j) = gamma(c, 0) * xh + beta(c, 0);
          }
        }
      }
    }
  }

  /// Accumulates dL/dgamma and dL/dbeta into `grad` and writes dL/dx for the Forward
  /// that filled `cache`: dx = rstd * (dxhat - mean(dxhat) - xhat * mean(dxhat .* xhat))
  /// per (sample, group), dxhat = gamma .* dy.
  void Backward(const ParameterLayout& layout, const VectorT<S>& params, int len,
                const Cache& cache, const Eigen::Ref<const MatrixT<S>>& dy, VectorT<S>* grad,
                MatrixT<S>* dx) const {
    SGAD_THROW_UNLESS(dy.rows() == channels_ && dy.cols() == cache.xhat.cols(),
                      "GroupNorm::Backward: dy does not match the forward pass");
    const Eigen::Index batch = SequenceBatch(dy.cols(), len, "GroupNorm::Backward");
    const auto gamma = TensorView(params, layout.tensor(gamma_));
    auto ggamma = TensorView(*grad, layout.tensor(gamma_));
    auto gbeta = TensorView(*grad, layout.tensor(beta_));
    ggamma.col(0) += (dy.array() * cache.xhat.array()).rowwise().sum().matrix();
    gbeta.col(0) += dy.rowwise().sum();
    const int cg = channels_ / groups_;
    const double count = static_cast<double>(cg) * len;
    dx->resize(channels_, dy.cols());
    for (Eigen::Index b = 0; b < batch; ++b) {
      for (int g = 0; g < groups_; ++g) {
        const int c0 = g * cg;
        double sum_d = 0, sum_dx = 0;
        for (int l = 0; l < len; ++l) {
          for (int c = c0; c < c0 + cg; ++c) {
            const Eigen::Index j = b * len + l;
            const double d = static_cast<double>(gamma(c, 0)) * dy(c, j);
            sum_d += d;
            sum_dx += d * cache.xhat(c, j);
          }
        }
        const double mean_d = sum_d / count, mean_dx = sum_dx / count;
        const double rstd = cache.rstd(g, b);
        for (int l = 0; l < len; ++l) {
          for (int c = c0; c < c0 + cg; ++c) {
            const Eigen::Index j = b * len + l;
            const double d = static_cast<double>(gamma(c, 0)) * dy(c, j);
            (*dx)(c, j) = static_cast<S>(rstd * (d - mean_d - cache.xhat(c, j) * mean_dx));
          }
        }
      }
    }
  }

  /// The variance guard.
  static constexpr double kEps = 1e-5;

 private:
  int channels_ = 0, groups_ = 1;
  int gamma_ = -1, beta_ = -1;
};

/// Nearest-neighbour upsampling by 2 along positions: y (C x 2L*B) with positions 2l and
/// 2l+1 of each sample equal to position l of x (C x L*B).
template <typename S>
void UpsampleNearest2Forward(const Eigen::Ref<const MatrixT<S>>& x, int len, MatrixT<S>* y) {
  const Eigen::Index batch = SequenceBatch(x.cols(), len, "UpsampleNearest2");
  y->resize(x.rows(), 2 * x.cols());
  for (Eigen::Index b = 0; b < batch; ++b) {
    for (int l = 0; l < len; ++l) {
      y->col(b * 2 * len + 2 * l) = x.col(b * len + l);
      y->col(b * 2 * len + 2 * l + 1) = x.col(b * len + l);
    }
  }
}

/// Backward of UpsampleNearest2Forward: dx position l = dy position 2l + dy position 2l+1,
/// where dy is (C x 2L*B) and `len` is L.
template <typename S>
void UpsampleNearest2Backward(const Eigen::Ref<const MatrixT<S>>& dy, int len, MatrixT<S>* dx) {
  const Eigen::Index batch = SequenceBatch(dy.cols(), 2 * len, "UpsampleNearest2Backward");
  dx->resize(dy.rows(), len * batch);
  for (Eigen::Index b = 0; b < batch; ++b) {
    for (int l = 0; l < len; ++l) {
      dx->col(b * len + l) = dy.col(b * 2 * len + 2 * l) + dy.col(b * 2 * len + 2 * l + 1);
    }
  }
}

/// Conv1d(k, stride 1, pad k/2) -> GroupNorm -> Mish, Diffusion Policy's Conv1dBlock.
/// Keeps the length for odd k. Thread-safe (const methods).
template <typename S>
class Conv1dBlock {
 public:
  /// What Forward records, and Backward's scratch.
  struct Cache {
    MatrixT<S> z, n;                          ///< conv output, norm output (Mish input)
    typename GroupNorm<S>::Cache norm;        ///< the norm's record
    MatrixT<S> col, dcol;                     ///< the conv's im2col scratch (kept sized)
    MatrixT<S> dn, dz;                        ///< backward scratch
  };

  Conv1dBlock() = default;
  /// Registers "<conv_name>" (a Conv1d) and "<norm_name>" (a GroupNorm).
  Conv1dBlock(ParameterLayout* layout, const std::string& conv_name, const std::string& norm_name,
              int cin, int cout, int kernel, int groups)
      : conv_(layout, conv_name, cin, cout, kernel, 1, kernel / 2),
        norm_(layout, norm_name, cout, groups) {}

  /// Output channels.
  int cout() const { return conv_.cout(); }
  /// Multiply-adds per sample over `len` positions.
  int64_t MultiplyAdds(int len) const { return conv_.MultiplyAdds(len); }
  /// Initializes the conv, then the norm.
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const {
    conv_.Init(layout, params, rng);
    norm_.Init(layout, params, rng);
  }

  /// y = Mish(GroupNorm(conv(x))) for x (cin x len*B).
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, int len, MatrixT<S>* y, Cache* c) const {
    conv_.Forward(layout, params, x, len, &c->col, &c->z);
    norm_.Forward(layout, params, c->z, len, &c->n, &c->norm);
    MishForward<S>(c->n, y);
  }

  /// Accumulates parameter gradients and writes dL/dx (if dx is not null).
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& x, int len, Cache* c,
                const Eigen::Ref<const MatrixT<S>>& dy, VectorT<S>* grad, MatrixT<S>* dx) const {
    MishBackward<S>(c->n, dy, &c->dn);
    norm_.Backward(layout, params, len, c->norm, c->dn, grad, &c->dz);
    conv_.Backward(layout, params, x, len, c->dz, &c->col, &c->dcol, grad, dx);
  }

 private:
  Conv1d<S> conv_;
  GroupNorm<S> norm_;
};

/// Diffusion Policy's ConditionalResidualBlock1D: h = Conv1dBlock(cin, cout)(x);
/// [scale; shift] = Linear(cond) (2*cout, per sample); h = scale .* h + shift, broadcast
/// over positions; h = Conv1dBlock(cout, cout)(h); y = h + residual(x), where residual is
/// the identity for cin == cout and a 1-wide Conv1d otherwise. `cond` is the already
/// Mish-activated global condition (cond_dim x B). Tensors "<name>/conv0", "/norm0",
/// "/film", "/conv1", "/norm1" and, when cin != cout, "/residual". Thread-safe.
template <typename S>
class ConditionalResidualBlock {
 public:
  /// What Forward records, and Backward's scratch.
  struct Cache {
    typename Conv1dBlock<S>::Cache b0, b1;
    MatrixT<S> h0, film, h1, res;
    MatrixT<S> dh1, dh0, dfilm, dcond, dres;
  };

  ConditionalResidualBlock() = default;
  /// Registers the block's tensors under `name`.
  ConditionalResidualBlock(ParameterLayout* layout, const std::string& name, int cin, int cout,
                           int cond_dim, int kernel, int groups)
      : cin_(cin), cout_(cout),
        block0_(layout, name + "/conv0", name + "/norm0", cin, cout, kernel, groups),
        film_(layout, name + "/film", cond_dim, 2 * cout),
        block1_(layout, name + "/conv1", name + "/norm1", cout, cout, kernel, groups) {
    if (cin != cout) residual_ = Conv1d<S>(layout, name + "/residual", cin, cout, 1, 1, 0);
  }

  /// Input channels.
  int cin() const { return cin_; }
  /// Output channels.
  int cout() const { return cout_; }
  /// Multiply-adds per sample over `len` positions.
  int64_t MultiplyAdds(int len) const {
    return block0_.MultiplyAdds(len) + film_.MultiplyAdds() + block1_.MultiplyAdds(len) +
           (cin_ != cout_ ? residual_.MultiplyAdds(len) : 0);
  }
  /// Initializes the tensors in registration order.
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const {
    block0_.Init(layout, params, rng);
    film_.Init(layout, params, rng);
    block1_.Init(layout, params, rng);
    if (cin_ != cout_) residual_.Init(layout, params, rng);
  }

  /// y (cout x len*B) = block(x; cond) for x (cin x len*B), cond (cond_dim x B).
  /// y must not be x.
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, int len,
               const Eigen::Ref<const MatrixT<S>>& cond, MatrixT<S>* y, Cache* c) const {
    const Eigen::Index batch = SequenceBatch(x.cols(), len, "ConditionalResidualBlock");
    SGAD_THROW_UNLESS(cond.cols() == batch,
                      "ConditionalResidualBlock: condition has " + std::to_string(cond.cols()) +
                          " columns for " + std::to_string(batch) + " samples");
    block0_.Forward(layout, params, x, len, &c->h0, &c->b0);
    film_.Forward(layout, params, cond, &c->film);
    c->h1.resize(cout_, x.cols());
    for (Eigen::Index b = 0; b < batch; ++b) {
      const auto scale = c->film.col(b).head(cout_).array();
      const auto shift = c->film.col(b).tail(cout_).array();
      for (int l = 0; l < len; ++l) {
        c->h1.col(b * len + l).array() = scale * c->h0.col(b * len + l).array() + shift;
      }
    }
    block1_.Forward(layout, params, c->h1, len, y, &c->b1);
    if (cin_ != cout_) {
      residual_.Forward(layout, params, x, len, nullptr, &c->res);  // 1 wide: no im2col
      *y += c->res;
    } else {
      *y += x;
    }
  }

  /// Accumulates parameter gradients, writes dL/dx (dx must not be null) and adds
  /// dL/dcond into *dcond.
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& x, int len,
                const Eigen::Ref<const MatrixT<S>>& cond, Cache* c,
                const Eigen::Ref<const MatrixT<S>>& dy, VectorT<S>* grad, MatrixT<S>* dx,
                MatrixT<S>* dcond) const {
    const Eigen::Index batch = x.cols() / len;
    block1_.Backward(layout, params, c->h1, len, &c->b1, dy, grad, &c->dh1);
    c->dfilm.resize(2 * cout_, batch);
    c->dh0.resize(cout_, x.cols());
    for (Eigen::Index b = 0; b < batch; ++b) {
      const auto scale = c->film.col(b).head(cout_).array();
      auto dscale = c->dfilm.col(b).head(cout_).array();
      auto dshift = c->dfilm.col(b).tail(cout_).array();
      dscale.setZero();
      dshift.setZero();
      for (int l = 0; l < len; ++l) {
        const auto d = c->dh1.col(b * len + l).array();
        dscale += d * c->h0.col(b * len + l).array();
        dshift += d;
        c->dh0.col(b * len + l).array() = scale * d;
      }
    }
    film_.Backward(layout, params, cond, c->dfilm, grad, &c->dcond);
    *dcond += c->dcond;
    block0_.Backward(layout, params, x, len, &c->b0, c->dh0, grad, dx);
    if (cin_ != cout_) {
      residual_.Backward(layout, params, x, len, dy, nullptr, nullptr, grad, &c->dres);
      *dx += c->dres;
    } else {
      *dx += dy;
    }
  }

 private:
  int cin_ = 0, cout_ = 0;
  Conv1dBlock<S> block0_;
  Linear<S> film_;
  Conv1dBlock<S> block1_;
  Conv1d<S> residual_;
};

}  // namespace sgad
