#pragma once

// Building blocks of the denoisers, each with a forward pass and a hand-written
// backward pass. Activations are matrices with one column per sample, so every layer
// runs as whole-batch matrix operations. Templated on the scalar so the gradient checks
// run in double precision; training and inference use float, whose matrix products and
// Mish run on the batch-invariant kernels of model/kernels/kernels.h (float32 products
// accumulated in float32, as before): a sample's result has the same bits in any batch.
// The other elementwise steps are single IEEE operations per element, exact whatever the
// vectorization, and the sinusoidal embedding is evaluated one element at a time.
//
// All functions here are pure (no hidden state) and thread-safe for distinct outputs.

#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "common/check/check.h"
#include "model/kernels/kernels.h"
#include "model/parameters.h"
#include "model/rng.h"

namespace sgad {

/// A column-major float matrix (or a block of columns of one) as a kernels operand.
inline kernels::StridedMatrix KernelOperand(const Eigen::Ref<const MatrixT<float>>& m) {
  return kernels::StridedMatrix{m.data(), m.rows(), m.cols(), 1, m.outerStride()};
}

/// The transpose of KernelOperand(m).
inline kernels::StridedMatrix KernelOperandTransposed(const Eigen::Ref<const MatrixT<float>>& m) {
  return kernels::StridedMatrix{m.data(), m.cols(), m.rows(), m.outerStride(), 1};
}

/// Fully connected layer y = W x + b with W (out x in), b (out). Holds only the indices
/// of its tensors in a ParameterLayout; the values live in a flat parameter vector.
template <typename S>
class Linear {
 public:
  Linear() = default;
  /// Registers "<name>/weight" (out x in) and "<name>/bias" (out) in `layout`.
  Linear(ParameterLayout* layout, const std::string& name, int in, int out)
      : in_(in), out_(out),
        weight_(layout->AddMatrix(name + "/weight", out, in)),
        bias_(layout->AddVector(name + "/bias", out)) {}

  /// Input size.
  int in() const { return in_; }
  /// Output size.
  int out() const { return out_; }
  /// Multiply-adds per sample of one forward pass.
  int64_t MultiplyAdds() const { return static_cast<int64_t>(in_) * out_; }

  /// PyTorch's default initialization: W and b uniform in +-1/sqrt(in).
  void Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const {
    const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
    for (int id : {weight_, bias_}) {
      auto t = TensorView(params, layout.tensor(id));
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        t.data()[i] = static_cast<S>((2.0 * rng.Uniform() - 1.0) * bound);
      }
    }
  }

  /// y = W x + b for a batch x (in x B); y must not be x. For float, every column of y
  /// is computed as in a batch of one (kernels::MatMul).
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, MatrixT<S>* y) const {
    const auto w = TensorView(params, layout.tensor(weight_));
    const auto b = TensorView(params, layout.tensor(bias_));
    if constexpr (std::is_same_v<S, float>) {
      SGAD_THROW_UNLESS(x.rows() == in_, "Linear: input has " + std::to_string(x.rows()) +
                                             " rows, expected " + std::to_string(in_));
      y->resize(out_, x.cols());
      kernels::MatMul(w.data(), out_, out_, in_, KernelOperand(x), b.data(), false, y->data(),
                      out_);
    } else {
      y->noalias() = w * x;
      y->colwise() += b.col(0);
    }
  }

  /// Accumulates dL/dW and dL/db into `grad` (a flat vector of the layout) and, when
  /// `dx` is not null, writes dL/dx = W^T dy. For float, dL/dW sums over the batch's
  /// columns in order and dL/dx takes the transposed weights (kept per thread).
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& dy,
                VectorT<S>* grad, MatrixT<S>* dx) const {
    auto gw = TensorView(*grad, layout.tensor(weight_));
    auto gb = TensorView(*grad, layout.tensor(bias_));
    if constexpr (std::is_same_v<S, float>) {
      SGAD_THROW_UNLESS(x.rows() == in_ && dy.rows() == out_ && x.cols() == dy.cols(),
                        "Linear::Backward: expected x (" + std::to_string(in_) + " x B) and dy (" +
                            std::to_string(out_) + " x B), got " + std::to_string(x.rows()) +
                            " x " + std::to_string(x.cols()) + " and " +
                            std::to_string(dy.rows()) + " x " + std::to_string(dy.cols()));
      // gw (out x in) += dy (out x B) x^T (B x in).
      kernels::MatMul(dy.data(), dy.outerStride(), out_, dy.cols(), KernelOperandTransposed(x),
                      nullptr, true, gw.data(), out_);
      gb.col(0) += dy.rowwise().sum();
      if (dx) {
        thread_local MatrixT<float> wt;
        wt = TensorView(params, layout.tensor(weight_)).transpose();
        dx->resize(in_, dy.cols());
        kernels::MatMul(wt.data(), in_, in_, out_, KernelOperand(dy), nullptr, false, dx->data(),
                        in_);
      }
    } else {
      gw.noalias() += dy * x.transpose();
      gb.col(0) += dy.rowwise().sum();
      if (dx) {
        const auto w = TensorView(params, layout.tensor(weight_));
        dx->noalias() = w.transpose() * dy;
      }
    }
  }

 private:
  int in_ = 0, out_ = 0;
  int weight_ = -1, bias_ = -1;
};

/// Mish activation y = x * tanh(softplus(x)), elementwise. Uses
/// tanh(softplus(x)) = t / (t + 2) with t = n(n+2), n = e^x (x capped at 20, where the
/// ratio is 1 to working precision), so no log or tanh is evaluated. y must not be x.
template <typename S>
void MishForward(const Eigen::Ref<const MatrixT<S>>& x, MatrixT<S>* y) {
  y->resize(x.rows(), x.cols());
  if constexpr (std::is_same_v<S, float>) {
    if (x.outerStride() == x.rows()) {
      kernels::MishForward(x.data(), y->data(), x.size());
    } else {
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        kernels::MishForward(x.col(j).data(), y->col(j).data(), x.rows());
      }
    }
  } else {
    // Two coefficient-wise passes through y's own storage: no temporaries.
    y->array() = x.array().min(S(20)).exp();
    const auto n = y->array();
    const auto t = n * (n + S(2));
    y->array() = x.array() * (t / (t + S(2)));
  }
}

/// dL/dx of Mish given x and dL/dy: tanh(sp) + x * sigmoid(x) * (1 - tanh(sp)^2).
/// dx must not be x or dy.
template <typename S>
void MishBackward(const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& dy,
                  MatrixT<S>* dx) {
  dx->resize(x.rows(), x.cols());
  if constexpr (std::is_same_v<S, float>) {
    if (x.outerStride() == x.rows() && dy.outerStride() == dy.rows()) {
      kernels::MishBackward(x.data(), dy.data(), dx->data(), x.size());
    } else {
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        kernels::MishBackward(x.col(j).data(), dy.col(j).data(), dx->col(j).data(), x.rows());
      }
    }
  } else {
    // dx first holds n = e^min(x, 20); every later read of an element precedes its write.
    dx->array() = x.array().min(S(20)).exp();
    const auto n = dx->array();
    const auto tsp = (n * (n + S(2))) / (n * (n + S(2)) + S(2));
    dx->array() = dy.array() * (tsp + x.array() * (n / (n + S(1))) * (S(1) - tsp.square()));
  }
}

/// FiLM modulation y = (1 + scale) .* h + shift, where `film` (2W x B) stacks scale
/// (rows 0..W-1) over shift (rows W..2W-1) for h (W x B).
template <typename S>
void FilmForward(const Eigen::Ref<const MatrixT<S>>& h, const Eigen::Ref<const MatrixT<S>>& film,
                 MatrixT<S>* y) {
  const Eigen::Index w = h.rows();
  *y = (S(1) + film.topRows(w).array()) * h.array() + film.bottomRows(w).array();
}

/// Backward of FilmForward: writes dL/dh and dL/dfilm.
template <typename S>
void FilmBackward(const Eigen::Ref<const MatrixT<S>>& h, const Eigen::Ref<const MatrixT<S>>& film,
                  const Eigen::Ref<const MatrixT<S>>& dy, MatrixT<S>* dh, MatrixT<S>* dfilm) {
  const Eigen::Index w = h.rows();
  *dh = (S(1) + film.topRows(w).array()) * dy.array();
  dfilm->resize(2 * w, h.cols());
  dfilm->topRows(w) = h.array() * dy.array();
  dfilm->bottomRows(w) = dy;
}

/// Sinusoidal embedding of one scalar per sample (Diffusion Policy's SinusoidalPosEmb):
/// row i < dim/2 is sin(level * f_i), row dim/2 + i is cos(level * f_i), with
/// f_i = exp(-ln(10000) * i / (dim/2 - 1)). `level` is in the scheduler's units
/// (a timestep index, or a scaled log-sigma / flow time). No parameters, no gradient.
template <typename S>
void SinusoidalEmbedding(const Eigen::Ref<const VectorT<S>>& level, int dim, MatrixT<S>* out) {
  const int half = dim / 2;
  const double step = half > 1 ? std::log(10000.0) / (half - 1) : 0.0;
  out->resize(dim, level.size());
  VectorT<S> freq(half);
  for (int i = 0; i < half; ++i) freq[i] = static_cast<S>(std::exp(-step * i));
  for (Eigen::Index j = 0; j < level.size(); ++j) {
    if (j > 0 && std::memcmp(level.data() + j, level.data() + j - 1, sizeof(S)) == 0) {
      // Sampling steps share one level across the batch: the same bits in, the same out.
      out->col(j) = out->col(j - 1);
      continue;
    }
    // One scalar sin and cos per element: no vectorized path that depends on the batch.
    for (int i = 0; i < half; ++i) {
      const S arg = level[j] * freq[i];
      (*out)(i, j) = std::sin(arg);
      (*out)(half + i, j) = std::cos(arg);
    }
  }
}

}  // namespace sgad
