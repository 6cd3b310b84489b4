#pragma once

// Building blocks of the denoisers, each with a forward pass and a hand-written
// backward pass. Activations are matrices with one column per sample, so every layer
// runs as whole-batch matrix operations. Templated on the scalar so the gradient checks
// run in double precision; training and inference use float.
//
// All functions here are pure (no hidden state) and thread-safe for distinct outputs.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "model/parameters.h"
#include "model/rng.h"

namespace sgad {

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

  /// y = W x + b for a batch x (in x B).
  void Forward(const ParameterLayout& layout, const VectorT<S>& params,
               const Eigen::Ref<const MatrixT<S>>& x, MatrixT<S>* y) const {
    const auto w = TensorView(params, layout.tensor(weight_));
    const auto b = TensorView(params, layout.tensor(bias_));
    y->noalias() = w * x;
    y->colwise() += b.col(0);
  }

  /// Accumulates dL/dW and dL/db into `grad` (a flat vector of the layout) and, when
  /// `dx` is not null, writes dL/dx = W^T dy.
  void Backward(const ParameterLayout& layout, const VectorT<S>& params,
                const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& dy,
                VectorT<S>* grad, MatrixT<S>* dx) const {
    auto gw = TensorView(*grad, layout.tensor(weight_));
    auto gb = TensorView(*grad, layout.tensor(bias_));
    gw.noalias() += dy * x.transpose();
    gb.col(0) += dy.rowwise().sum();
    if (dx) {
      const auto w = TensorView(params, layout.tensor(weight_));
      dx->noalias() = w.transpose() * dy;
    }
  }

 private:
  int in_ = 0, out_ = 0;
  int weight_ = -1, bias_ = -1;
};

/// Mish activation y = x * tanh(softplus(x)), elementwise. Uses
/// tanh(softplus(x)) = n(n+2) / (n(n+2)+2) with n = e^x (x capped at 20, where the
/// ratio is 1 to working precision), so no log or tanh is evaluated.
template <typename S>
void MishForward(const Eigen::Ref<const MatrixT<S>>& x, MatrixT<S>* y) {
  // Two coefficient-wise passes through y's own storage: no temporaries.
  y->resize(x.rows(), x.cols());
  y->array() = x.array().min(S(20)).exp();
  const auto n = y->array();
  y->array() = x.array() * (n * (n + S(2))) / (n * (n + S(2)) + S(2));
}

/// dL/dx of Mish given x and dL/dy: tanh(sp) + x * sigmoid(x) * (1 - tanh(sp)^2).
template <typename S>
void MishBackward(const Eigen::Ref<const MatrixT<S>>& x, const Eigen::Ref<const MatrixT<S>>& dy,
                  MatrixT<S>* dx) {
  // dx first holds n = e^min(x, 20); every later read of an element precedes its write.
  dx->resize(x.rows(), x.cols());
  dx->array() = x.array().min(S(20)).exp();
  const auto n = dx->array();
  const auto tsp = (n * (n + S(2))) / (n * (n + S(2)) + S(2));
  dx->array() = dy.array() * (tsp + x.array() * (n / (n + S(1))) * (S(1) - tsp.square()));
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
  for (int i = 0; i < half; ++i) {
    const S freq = static_cast<S>(std::exp(-step * i));
    const auto arg = (level.array() * freq).transpose();
    out->row(i) = arg.sin();
    out->row(half + i) = arg.cos();
  }
}

}  // namespace sgad
