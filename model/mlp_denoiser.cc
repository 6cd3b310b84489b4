#include "model/mlp_denoiser.h"

#include <stdexcept>
#include <string>

#include "model/unet_denoiser.h"

namespace sgad {

// ---- FilmResidualBlock ---------------------------------------------------------------

template <typename S>
FilmResidualBlock<S>::FilmResidualBlock(ParameterLayout* layout, const std::string& name,
                                        int width, int cond_dim)
    : fc1_(layout, name + "/fc1", width, width),
      film_(layout, name + "/film", cond_dim, 2 * width),
      fc2_(layout, name + "/fc2", width, width) {}

template <typename S>
void FilmResidualBlock<S>::Init(const ParameterLayout& layout, VectorT<S>& params, Rng& rng) const {
  fc1_.Init(layout, params, rng);
  film_.Init(layout, params, rng);
  fc2_.Init(layout, params, rng);
}

template <typename S>
void FilmResidualBlock<S>::Forward(const ParameterLayout& layout, const VectorT<S>& params,
                                   const Eigen::Ref<const MatrixT<S>>& h,
                                   const Eigen::Ref<const MatrixT<S>>& cond, MatrixT<S>* y,
                                   Cache* c) const {
  fc1_.Forward(layout, params, h, &c->h1);
  MishForward<S>(c->h1, &c->a1);
  film_.Forward(layout, params, cond, &c->film);
  FilmForward<S>(c->a1, c->film, &c->f);
  fc2_.Forward(layout, params, c->f, &c->h2);
  MishForward<S>(c->h2, y);
  *y += h;
}

template <typename S>
void FilmResidualBlock<S>::Backward(const ParameterLayout& layout, const VectorT<S>& params,
                                    const Eigen::Ref<const MatrixT<S>>& h,
                                    const Eigen::Ref<const MatrixT<S>>& cond, Cache* c,
                                    const Eigen::Ref<const MatrixT<S>>& dy, VectorT<S>* grad,
                                    MatrixT<S>* dh, MatrixT<S>* dcond) const {
  MishBackward<S>(c->h2, dy, &c->dh2);
  fc2_.Backward(layout, params, c->f, c->dh2, grad, &c->df);
  FilmBackward<S>(c->a1, c->film, c->df, &c->da1, &c->dfilm);
  film_.Backward(layout, params, cond, c->dfilm, grad, &c->dcond);
  *dcond += c->dcond;
  MishBackward<S>(c->h1, c->da1, &c->dh1);
  fc1_.Backward(layout, params, h, c->dh1, grad, dh);
  *dh += dy;
}

// ---- ResidualMlpDenoiser -------------------------------------------------------------

template <typename S>
struct ResidualMlpDenoiser<S>::MlpTape final : DenoiserT<S>::Tape {
  MatrixT<S> x, emb, t1, t1a, t_emb, cond, cond_act;
  std::vector<MatrixT<S>> stream;  // stream[k] is the input of block k; back() feeds output
  std::vector<typename FilmResidualBlock<S>::Cache> blocks;
  // Backward scratch.
  MatrixT<S> dh, dh_prev, dcond_act, dcond, dt1a, dt1;
};

template <typename S>
ResidualMlpDenoiser<S>::ResidualMlpDenoiser(const NetworkConfig& config, const DenoiserShape& shape,
                                            uint64_t seed)
    : DenoiserT<S>(shape), config_(config) {
  if (shape.sample_dim() <= 0 || shape.cond_dim() < 0) {
    throw std::invalid_argument("ResidualMlpDenoiser: empty action shape");
  }
  if (config.time_embed_dim % 2 != 0 || config.hidden_dim <= 0) {
    throw std::invalid_argument("ResidualMlpDenoiser: time_embed_dim must be even, hidden_dim > 0");
  }
  ParameterLayout& layout = this->layout_;
  const int e = config.time_embed_dim;
  const int w = config.hidden_dim;
  const int cond_dim = e + shape.cond_dim();
  time_fc1_ = Linear<S>(&layout, "time/fc1", e, 4 * e);
  time_fc2_ = Linear<S>(&layout, "time/fc2", 4 * e, e);
  input_ = Linear<S>(&layout, "input", shape.sample_dim(), w);
  for (int k = 0; k < config.num_blocks; ++k) {
    blocks_.emplace_back(&layout, "blocks/" + std::to_string(k), w, cond_dim);
  }
  output_ = Linear<S>(&layout, "output", w, shape.sample_dim());
  this->AllocateParams();

  Rng rng(seed, /*stream=*/0x1417);
  VectorT<S>& p = this->params_;
  time_fc1_.Init(layout, p, rng);
  time_fc2_.Init(layout, p, rng);
  input_.Init(layout, p, rng);
  for (const auto& b : blocks_) b.Init(layout, p, rng);
  output_.Init(layout, p, rng);
}

template <typename S>
std::unique_ptr<typename DenoiserT<S>::Tape> ResidualMlpDenoiser<S>::NewTape() const {
  return std::make_unique<MlpTape>();
}

template <typename S>
void ResidualMlpDenoiser<S>::Forward(const Eigen::Ref<const MatrixT<S>>& x,
                                     const Eigen::Ref<const MatrixT<S>>& obs,
                                     const Eigen::Ref<const VectorT<S>>& level, MatrixT<S>* out,
                                     typename DenoiserT<S>::Tape* tape) const {
  const DenoiserShape& shape = this->shape_;
  if (x.rows() != shape.sample_dim() || obs.rows() != shape.cond_dim() ||
      obs.cols() != x.cols() || level.size() != x.cols()) {
    throw std::invalid_argument(
        "ResidualMlpDenoiser::Forward: expected x (" + std::to_string(shape.sample_dim()) +
        " x B), obs (" + std::to_string(shape.cond_dim()) + " x B), level (B); got x (" +
        std::to_string(x.rows()) + " x " + std::to_string(x.cols()) + "), obs (" +
        std::to_string(obs.rows()) + " x " + std::to_string(obs.cols()) + "), level (" +
        std::to_string(level.size()) + ")");
  }
  MlpTape local;
  MlpTape& t = tape ? static_cast<MlpTape&>(*tape) : local;
  const ParameterLayout& layout = this->layout_;
  const VectorT<S>& p = this->params_;
  const int e = config_.time_embed_dim;

  if (tape) t.x = x;
  SinusoidalEmbedding<S>(level, e, &t.emb);
  time_fc1_.Forward(layout, p, t.emb, &t.t1);
  MishForward<S>(t.t1, &t.t1a);
  t.cond.resize(e + shape.cond_dim(), x.cols());
  time_fc2_.Forward(layout, p, t.t1a, &t.t_emb);
  t.cond.topRows(e) = t.t_emb;
  t.cond.bottomRows(shape.cond_dim()) = obs;
  MishForward<S>(t.cond, &t.cond_act);

  const size_t nb = blocks_.size();
  t.stream.resize(nb + 1);
  t.blocks.resize(nb);
  input_.Forward(layout, p, x, &t.stream[0]);
  for (size_t k = 0; k < nb; ++k) {
    blocks_[k].Forward(layout, p, t.stream[k], t.cond_act, &t.stream[k + 1], &t.blocks[k]);
  }
  output_.Forward(layout, p, t.stream[nb], out);
}

template <typename S>
void ResidualMlpDenoiser<S>::Backward(typename DenoiserT<S>::Tape* tape,
                                      const Eigen::Ref<const MatrixT<S>>& dout, VectorT<S>* grad,
                                      MatrixT<S>* dx) const {
  auto& t = static_cast<MlpTape&>(*tape);
  const ParameterLayout& layout = this->layout_;
  const VectorT<S>& p = this->params_;
  if (grad->size() != layout.size() || t.stream.empty() || dout.cols() != t.x.cols()) {
    throw std::invalid_argument("ResidualMlpDenoiser::Backward: tape or gradient size mismatch");
  }
  const int e = config_.time_embed_dim;
  const size_t nb = blocks_.size();

  t.dcond_act.setZero(t.cond_act.rows(), t.cond_act.cols());
  output_.Backward(layout, p, t.stream[nb], dout, grad, &t.dh);
  for (size_t k = nb; k-- > 0;) {
    blocks_[k].Backward(layout, p, t.stream[k], t.cond_act, &t.blocks[k], t.dh, grad, &t.dh_prev,
                        &t.dcond_act);
    t.dh.swap(t.dh_prev);
  }
  input_.Backward(layout, p, t.x, t.dh, grad, dx);

  MishBackward<S>(t.cond, t.dcond_act, &t.dcond);
  time_fc2_.Backward(layout, p, t.t1a, t.dcond.topRows(e), grad, &t.dt1a);
  MishBackward<S>(t.t1, t.dt1a, &t.dt1);
  time_fc1_.Backward(layout, p, t.emb, t.dt1, grad, nullptr);
}

template <typename S>
int64_t ResidualMlpDenoiser<S>::MultiplyAddsPerSample() const {
  int64_t n = time_fc1_.MultiplyAdds() + time_fc2_.MultiplyAdds() + input_.MultiplyAdds() +
              output_.MultiplyAdds();
  for (const auto& b : blocks_) n += b.MultiplyAdds();
  return n;
}

DenoiserShape ShapeOf(const PolicyConfig& config) {
  if (config.obs_dim <= 0 || config.action_dim <= 0) {
    throw std::invalid_argument("policy config has no obs_dim/action_dim (set them or take them "
                                "from a dataset)");
  }
  return DenoiserShape{config.step_dim(), config.horizon,
                       config.obs_as_global_cond ? config.obs_dim : 0, config.obs_horizon};
}

template <typename S>
std::unique_ptr<DenoiserT<S>> MakeDenoiser(const NetworkConfig& config, const DenoiserShape& shape,
                                           uint64_t seed) {
  if (config.type == "residual_mlp") {
    return std::make_unique<ResidualMlpDenoiser<S>>(config, shape, seed);
  }
  if (config.type == "unet1d") return std::make_unique<UnetDenoiser<S>>(config, shape, seed);
  throw std::invalid_argument("MakeDenoiser: unknown network type '" + config.type + "'");
}

template class FilmResidualBlock<float>;
template class FilmResidualBlock<double>;
template class ResidualMlpDenoiser<float>;
template class ResidualMlpDenoiser<double>;
template std::unique_ptr<DenoiserT<float>> MakeDenoiser<float>(const NetworkConfig&,
                                                               const DenoiserShape&, uint64_t);
template std::unique_ptr<DenoiserT<double>> MakeDenoiser<double>(const NetworkConfig&,
                                                                 const DenoiserShape&, uint64_t);

}  // namespace sgad
