#include "model/unet_denoiser.h"

#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace sgad {
namespace {

[[noreturn]] void FailKey(const std::string& key, const std::string& what) {
  throw ConfigError(fmt::format("<config>: key '{}': {}", key, what));
}

/// Parameters of one ConditionalResidualBlock.
int64_t ResParams(int64_t cin, int64_t cout, int64_t cond, int64_t k) {
  int64_t n = cout * k * cin + cout + 2 * cout;     // conv0, norm0
  n += cond * 2 * cout + 2 * cout;                  // film
  n += cout * k * cout + cout + 2 * cout;           // conv1, norm1
  if (cin != cout) n += cout * cin + cout;          // residual
  return n;
}

}  // namespace

void ValidateUnetConfig(const NetworkConfig& c, int horizon, const std::string& prefix,
                        const std::string& horizon_key) {
  if (c.down_dims.empty()) FailKey(prefix + "down_dims", "must list at least one width");
  for (size_t i = 0; i < c.down_dims.size(); ++i) {
    if (c.down_dims[i] <= 0) {
      FailKey(fmt::format("{}down_dims[{}]", prefix, i),
              fmt::format("must be positive, got {}", c.down_dims[i]));
    }
  }
  if (c.kernel_size <= 0 || c.kernel_size % 2 == 0) {
    FailKey(prefix + "kernel_size",
            fmt::format("must be odd (the convolutions keep the length), got {}", c.kernel_size));
  }
  if (c.n_groups <= 0) FailKey(prefix + "n_groups", "must be positive");
  for (size_t i = 0; i < c.down_dims.size(); ++i) {
    if (c.down_dims[i] % c.n_groups != 0) {
      FailKey(prefix + "n_groups",
              fmt::format("{} does not divide down_dims[{}] = {} (GroupNorm needs whole groups)",
                          c.n_groups, i, c.down_dims[i]));
    }
  }
  if (c.time_embed_dim % 2 != 0) FailKey(prefix + "time_embed_dim", "must be even");
  const int levels = static_cast<int>(c.down_dims.size());
  if (levels - 1 >= 30 || horizon % (1 << (levels - 1)) != 0) {
    FailKey(horizon_key,
            fmt::format("{} is not divisible by 2^(levels - 1) = {} for the {} levels of "
                        "down_dims (each level but the last halves the length)",
                        horizon, levels - 1 >= 30 ? std::string("2^") + std::to_string(levels - 1)
                                                  : std::to_string(1 << (levels - 1)),
                        levels));
  }
}

int64_t UnetParameterCount(const NetworkConfig& c, int step_dim, int cond_dim) {
  const int64_t e = c.time_embed_dim, k = c.kernel_size, d = step_dim;
  const int64_t cond = e + cond_dim;
  const std::vector<int>& dims = c.down_dims;
  const int n = static_cast<int>(dims.size());
  if (n == 0) return 0;
  int64_t p = (e * 4 * e + 4 * e) + (4 * e * e + e);
  for (int i = 0; i < n; ++i) {
    const int64_t in = i == 0 ? d : dims[i - 1], out = dims[i];
    p += ResParams(in, out, cond, k) + ResParams(out, out, cond, k);
    if (i < n - 1) p += out * 3 * out + out;
  }
  p += 2 * ResParams(dims[n - 1], dims[n - 1], cond, k);
  for (int i = n - 1; i >= 1; --i) {
    const int64_t in = dims[i - 1], out = dims[i];
    p += ResParams(2 * out, in, cond, k) + ResParams(in, in, cond, k);
    p += in * 3 * in + in;
  }
  const int64_t d0 = dims[0];
  p += d0 * k * d0 + d0 + 2 * d0;  // final conv block
  p += d * d0 + d;                 // final 1-wide conv
  return p;
}

// ---- UnetDenoiser --------------------------------------------------------------------

template <typename S>
struct UnetDenoiser<S>::UnetTape final : DenoiserT<S>::Tape {
  Eigen::Index batch = 0;
  MatrixT<S> x;                                   // (D x H*B)
  MatrixT<S> emb, t1, t1a, t_emb, g, cond;        // cond = Mish(g)
  std::vector<MatrixT<S>> level_in;               // input of down level i
  std::vector<MatrixT<S>> act;                    // output of residual block r
  std::vector<MatrixT<S>> cat, up, upc;           // per up level: concat, upsampled, conv'd
  MatrixT<S> fb;                                  // final Conv1dBlock output
  MatrixT<S> out;                                 // final output as (D x H*B)
  std::vector<typename ConditionalResidualBlock<S>::Cache> res;
  typename Conv1dBlock<S>::Cache final_cache;
  // Scratch (forward and backward); one im2col pair per resampling conv keeps its size.
  std::vector<MatrixT<S>> down_col, up_col;
  MatrixT<S> dcol, d, dnext, dup, dcond, dg, dt1a, dt1, dx;
  std::vector<MatrixT<S>> dskip;
};

template <typename S>
UnetDenoiser<S>::UnetDenoiser(const NetworkConfig& config, const DenoiserShape& shape,
                              uint64_t seed)
    : DenoiserT<S>(shape), config_(config) {
  SGAD_THROW_UNLESS(shape.sample_dim() > 0 && shape.cond_dim() >= 0,
                    "UnetDenoiser: empty action shape");
  ValidateUnetConfig(config, shape.horizon, "network.", "horizon");
  ParameterLayout& layout = this->layout_;
  const int e = config.time_embed_dim, k = config.kernel_size, groups = config.n_groups;
  const int cond = e + shape.cond_dim();
  const std::vector<int>& dims = config.down_dims;
  const int n = static_cast<int>(dims.size());
  levels_ = n;
  time_fc1_ = Linear<S>(&layout, "time/fc1", e, 4 * e);
  time_fc2_ = Linear<S>(&layout, "time/fc2", 4 * e, e);
  const auto res = [&](const std::string& name, int cin, int cout) {
    res_.emplace_back(&layout, name, cin, cout, cond, k, groups);
  };
  for (int i = 0; i < n; ++i) {
    const std::string base = "down/" + std::to_string(i);
    res(base + "/res/0", i == 0 ? shape.step_dim : dims[i - 1], dims[i]);
    res(base + "/res/1", dims[i], dims[i]);
    if (i < n - 1) {
      downsample_.emplace_back(&layout, base + "/downsample", dims[i], dims[i], 3, 2, 1);
    }
  }
  res("mid/0", dims[n - 1], dims[n - 1]);
  res("mid/1", dims[n - 1], dims[n - 1]);
  for (int u = 0; u + 1 < n; ++u) {
    const int i = n - 1 - u;
    const std::string base = "up/" + std::to_string(u);
    res(base + "/res/0", 2 * dims[i], dims[i - 1]);
    res(base + "/res/1", dims[i - 1], dims[i - 1]);
    upsample_.emplace_back(&layout, base + "/upsample", dims[i - 1], dims[i - 1], 3, 1, 1);
  }
  final_block_ = Conv1dBlock<S>(&layout, "final/conv", "final/norm", dims[0], dims[0], k, groups);
  final_out_ = Conv1d<S>(&layout, "final/out", dims[0], shape.step_dim, 1, 1, 0);
  this->AllocateParams();
  SGAD_DEMAND(layout.size() == UnetParameterCount(config, shape.step_dim, shape.cond_dim()));

  // Initialize in the order of the tensors.
  Rng rng(seed, /*stream=*/0x0E71);
  VectorT<S>& p = this->params_;
  time_fc1_.Init(layout, p, rng);
  time_fc2_.Init(layout, p, rng);
  size_t r = 0;
  for (int i = 0; i < n; ++i) {
    res_[r++].Init(layout, p, rng);
    res_[r++].Init(layout, p, rng);
    if (i < n - 1) downsample_[static_cast<size_t>(i)].Init(layout, p, rng);
  }
  res_[r++].Init(layout, p, rng);
  res_[r++].Init(layout, p, rng);
  for (int u = 0; u + 1 < n; ++u) {
    res_[r++].Init(layout, p, rng);
    res_[r++].Init(layout, p, rng);
    upsample_[static_cast<size_t>(u)].Init(layout, p, rng);
  }
  final_block_.Init(layout, p, rng);
  final_out_.Init(layout, p, rng);
}

template <typename S>
std::unique_ptr<typename DenoiserT<S>::Tape> UnetDenoiser<S>::NewTape() const {
  return std::make_unique<UnetTape>();
}

template <typename S>
void UnetDenoiser<S>::Forward(const Eigen::Ref<const MatrixT<S>>& x,
                              const Eigen::Ref<const MatrixT<S>>& obs,
                              const Eigen::Ref<const VectorT<S>>& level, MatrixT<S>* out,
                              typename DenoiserT<S>::Tape* tape) const {
  const DenoiserShape& shape = this->shape_;
  SGAD_THROW_UNLESS(
      x.rows() == shape.sample_dim() && obs.rows() == shape.cond_dim() &&
          obs.cols() == x.cols() && level.size() == x.cols(),
      "UnetDenoiser::Forward: expected x (" + std::to_string(shape.sample_dim()) +
          " x B), obs (" + std::to_string(shape.cond_dim()) + " x B), level (B); got x (" +
          std::to_string(x.rows()) + " x " + std::to_string(x.cols()) + "), obs (" +
          std::to_string(obs.rows()) + " x " + std::to_string(obs.cols()) + "), level (" +
          std::to_string(level.size()) + ")");
  UnetTape local;
  UnetTape& t = tape ? static_cast<UnetTape&>(*tape) : local;
  const ParameterLayout& layout = this->layout_;
  const VectorT<S>& p = this->params_;
  const int e = config_.time_embed_dim, n = levels_, d = shape.step_dim, h = shape.horizon;
  const Eigen::Index batch = x.cols();
  t.batch = batch;

  // Global condition.
  SinusoidalEmbedding<S>(level, e, &t.emb);
  time_fc1_.Forward(layout, p, t.emb, &t.t1);
  MishForward<S>(t.t1, &t.t1a);
  time_fc2_.Forward(layout, p, t.t1a, &t.t_emb);
  t.g.resize(e + shape.cond_dim(), batch);
  t.g.topRows(e) = t.t_emb;
  t.g.bottomRows(shape.cond_dim()) = obs;
  MishForward<S>(t.g, &t.cond);

  // The trajectory as a (D x H*B) sequence.
  t.x.resize(d, h * batch);
  for (Eigen::Index b = 0; b < batch; ++b) {
    t.x.middleCols(b * h, h) = Eigen::Map<const MatrixT<S>>(x.col(b).data(), d, h);
  }

  const size_t nres = res_.size();
  t.act.resize(nres);
  t.res.resize(nres);
  t.level_in.resize(static_cast<size_t>(n));
  t.cat.resize(static_cast<size_t>(n - 1));
  t.up.resize(static_cast<size_t>(n - 1));
  t.upc.resize(static_cast<size_t>(n - 1));
  t.down_col.resize(static_cast<size_t>(n - 1));
  t.up_col.resize(static_cast<size_t>(n - 1));
  int len = h;
  size_t r = 0;
  const auto run = [&](const MatrixT<S>& in) {
    res_[r].Forward(layout, p, in, len, t.cond, &t.act[r], &t.res[r]);
    ++r;
  };
  for (int i = 0; i < n; ++i) {
    run(i == 0 ? t.x : t.level_in[static_cast<size_t>(i)]);
    run(t.act[r - 1]);
    if (i < n - 1) {
      downsample_[static_cast<size_t>(i)].Forward(layout, p, t.act[r - 1], len,
                                                  &t.down_col[static_cast<size_t>(i)],
                                                  &t.level_in[static_cast<size_t>(i + 1)]);
      len /= 2;
    }
  }
  run(t.act[r - 1]);
  run(t.act[r - 1]);
  const MatrixT<S>* cur = &t.act[r - 1];
  for (int u = 0; u + 1 < n; ++u) {
    const int i = n - 1 - u;
    const MatrixT<S>& skip = t.act[static_cast<size_t>(2 * i + 1)];
    MatrixT<S>& cat = t.cat[static_cast<size_t>(u)];
    cat.resize(cur->rows() + skip.rows(), cur->cols());
    cat.topRows(cur->rows()) = *cur;
    cat.bottomRows(skip.rows()) = skip;
    run(cat);
    run(t.act[r - 1]);
    UpsampleNearest2Forward<S>(t.act[r - 1], len, &t.up[static_cast<size_t>(u)]);
    len *= 2;
    upsample_[static_cast<size_t>(u)].Forward(layout, p, t.up[static_cast<size_t>(u)], len,
                                              &t.up_col[static_cast<size_t>(u)],
                                              &t.upc[static_cast<size_t>(u)]);
    cur = &t.upc[static_cast<size_t>(u)];
  }
  SGAD_DEMAND(len == h && r == nres);
  final_block_.Forward(layout, p, *cur, h, &t.fb, &t.final_cache);
  // The (D x H*B) result is the same memory as out (D*H x B).
  final_out_.Forward(layout, p, t.fb, h, nullptr, &t.out);  // 1 wide: no im2col
  out->resize(shape.sample_dim(), batch);
  Eigen::Map<MatrixT<S>>(out->data(), d, h * batch) = t.out;
}

template <typename S>
void UnetDenoiser<S>::Backward(typename DenoiserT<S>::Tape* tape,
                               const Eigen::Ref<const MatrixT<S>>& dout, VectorT<S>* grad,
                               MatrixT<S>* dx) const {
  auto& t = static_cast<UnetTape&>(*tape);
  const ParameterLayout& layout = this->layout_;
  const VectorT<S>& p = this->params_;
  const DenoiserShape& shape = this->shape_;
  SGAD_THROW_UNLESS(grad->size() == layout.size() && !t.act.empty() &&
                        dout.cols() == t.batch && dout.rows() == shape.sample_dim(),
                    "UnetDenoiser::Backward: tape, dout or gradient size mismatch");
  const int e = config_.time_embed_dim, n = levels_, d = shape.step_dim, h = shape.horizon;
  const Eigen::Index batch = t.batch;
  const auto sz = [](int i) { return static_cast<size_t>(i); };

  // dL/d(final output) as a (D x H*B) sequence.
  t.dnext.resize(d, h * batch);
  for (Eigen::Index b = 0; b < batch; ++b) {
    t.dnext.middleCols(b * h, h) = Eigen::Map<const MatrixT<S>>(dout.col(b).data(), d, h);
  }
  t.dcond.setZero(t.cond.rows(), t.cond.cols());
  final_out_.Backward(layout, p, t.fb, h, t.dnext, nullptr, nullptr, grad, &t.d);
  const MatrixT<S>& fin_in = n > 1 ? t.upc[sz(n - 2)] : t.act[res_.size() - 1];
  final_block_.Backward(layout, p, fin_in, h, &t.final_cache, t.d, grad, &t.dnext);
  t.d.swap(t.dnext);  // t.d: dL/d(final block input)

  size_t r = res_.size();
  const auto back = [&](const MatrixT<S>& in, int len) {
    --r;
    res_[r].Backward(layout, p, in, len, t.cond, &t.res[r], t.d, grad, &t.dnext, &t.dcond);
    t.d.swap(t.dnext);
  };
  t.dskip.resize(sz(n));
  int len = h;
  for (int u = n - 2; u >= 0; --u) {
    const int i = n - 1 - u;
    upsample_[sz(u)].Backward(layout, p, t.up[sz(u)], len, t.d, &t.up_col[sz(u)], &t.dcol, grad,
                              &t.dup);
    len /= 2;
    UpsampleNearest2Backward<S>(t.dup, len, &t.d);
    back(t.act[r - 2], len);
    back(t.cat[sz(u)], len);
    const Eigen::Index top = t.cat[sz(u)].rows() - t.act[sz(2 * i + 1)].rows();
    t.dskip[sz(i)] = t.d.bottomRows(t.d.rows() - top);
    t.dnext = t.d.topRows(top);
    t.d.swap(t.dnext);
  }
  back(t.act[r - 2], len);  // mid/1
  back(t.act[r - 2], len);  // mid/0: its input is skip_{n-1}
  for (int i = n - 1; i >= 0; --i) {
    if (i < n - 1) {
      // t.d is dL/d(level_in[i + 1]): through the downsampling to skip_i.
      downsample_[sz(i)].Backward(layout, p, t.act[sz(2 * i + 1)], len * 2, t.d,
                                  &t.down_col[sz(i)], &t.dcol, grad, &t.dnext);
      t.d.swap(t.dnext);
      len *= 2;
    }
    if (i > 0) t.d += t.dskip[sz(i)];  // the up path's share (skip_0 is not used)
    back(t.act[sz(2 * i)], len);
    back(i == 0 ? t.x : t.level_in[sz(i)], len);
  }
  SGAD_DEMAND(r == 0 && len == h);
  if (dx) {
    dx->resize(shape.sample_dim(), batch);
    for (Eigen::Index b = 0; b < batch; ++b) {
      Eigen::Map<MatrixT<S>>(dx->col(b).data(), d, h) = t.d.middleCols(b * h, h);
    }
  }

  MishBackward<S>(t.g, t.dcond, &t.dg);
  time_fc2_.Backward(layout, p, t.t1a, t.dg.topRows(e), grad, &t.dt1a);
  MishBackward<S>(t.t1, t.dt1a, &t.dt1);
  time_fc1_.Backward(layout, p, t.emb, t.dt1, grad, nullptr);
}

template <typename S>
int64_t UnetDenoiser<S>::MultiplyAddsPerSample() const {
  const int n = levels_, h = this->shape_.horizon;
  int64_t m = time_fc1_.MultiplyAdds() + time_fc2_.MultiplyAdds();
  int len = h;
  size_t r = 0;
  for (int i = 0; i < n; ++i) {
    m += res_[r++].MultiplyAdds(len);
    m += res_[r++].MultiplyAdds(len);
    if (i < n - 1) {
      m += downsample_[static_cast<size_t>(i)].MultiplyAdds(len);
      len /= 2;
    }
  }
  m += res_[r++].MultiplyAdds(len);
  m += res_[r++].MultiplyAdds(len);
  for (int u = 0; u + 1 < n; ++u) {
    m += res_[r++].MultiplyAdds(len);
    m += res_[r++].MultiplyAdds(len);
    len *= 2;
    m += upsample_[static_cast<size_t>(u)].MultiplyAdds(len);
  }
  m += final_block_.MultiplyAdds(h) + final_out_.MultiplyAdds(h);
  return m;
}

template class UnetDenoiser<float>;
template class UnetDenoiser<double>;

}  // namespace sgad
