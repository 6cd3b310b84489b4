// Every kernel against a plain reference, on every instruction set this CPU supports;
// bitwise batch invariance of MatMul and the activations at batch sizes 1..64.

#include "model/kernels/kernels.h"

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <hwy/targets.h>
#include <omp.h>

#include <catch2/catch.hpp>

namespace sgad::kernels {
namespace {

std::vector<float> Random(size_t n, uint32_t seed, float scale = 1.0f) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> normal(0.0f, scale);
  std::vector<float> v(n);
  for (float& x : v) x = normal(gen);
  return v;
}

bool SameBits(const float* a, const float* b, size_t n) {
  return std::memcmp(a, b, n * sizeof(float)) == 0;
}

/// Restores full dispatch when a test that restricted it ends, even by an exception.
struct TargetGuard {
  ~TargetGuard() { SetTargetsForTest(0); }
};

/// Whether the target's MulAdd is a fused multiply-add (x86 with FMA and ARM NEON);
/// SSE4 and the portable targets multiply and add with two roundings.
bool Fused(int64_t target) { return (target & (HWY_AVX2 | HWY_AVX3 | HWY_AVX3_DL)) != 0; }

/// The documented order of MatMul, one element at a time: a zero accumulator, one
/// multiply-add per k in order (fused or not), then + bias, then C + the result.
std::vector<float> OrderedReference(const std::vector<float>& a, int64_t lda, int64_t m, int64_t k,
                                    const StridedMatrix& b, const float* bias, bool accumulate,
                                    std::vector<float> c, int64_t ldc, bool fused) {
  for (int64_t j = 0; j < b.cols; ++j) {
    for (int64_t i = 0; i < m; ++i) {
      float acc = 0.0f;
      for (int64_t kk = 0; kk < k; ++kk) {
        const float x = b.data[kk * b.row_stride + j * b.col_stride];
        if (fused) {
          acc = std::fma(a[static_cast<size_t>(kk * lda + i)], x, acc);
        } else {
          volatile float product = a[static_cast<size_t>(kk * lda + i)] * x;  // own rounding
          acc = product + acc;
        }
      }
      if (bias) acc = acc + bias[i];
      float& out = c[static_cast<size_t>(j * ldc + i)];
      out = accumulate ? out + acc : acc;
    }
  }
  return c;
}

/// Plain double-precision reference and a bound on float rounding error per element.
void DoubleReference(const std::vector<float>& a, int64_t lda, int64_t m, int64_t k,
                     const StridedMatrix& b, const float* bias, std::vector<double>* ref,
                     std::vector<double>* bound) {
  ref->assign(static_cast<size_t>(m * b.cols), 0.0);
  bound->assign(ref->size(), 0.0);
  for (int64_t j = 0; j < b.cols; ++j) {
    for (int64_t i = 0; i < m; ++i) {
      double s = bias ? bias[i] : 0.0, mag = bias ? std::abs(bias[i]) : 0.0;
      for (int64_t kk = 0; kk < k; ++kk) {
        const double p = static_cast<double>(a[static_cast<size_t>(kk * lda + i)]) *
                         b.data[kk * b.row_stride + j * b.col_stride];
        s += p;
        mag += std::abs(p);
      }
      (*ref)[static_cast<size_t>(j * m + i)] = s;
      (*bound)[static_cast<size_t>(j * m + i)] = (k + 2) * std::ldexp(mag, -23) + 1e-30;
    }
  }
}

void CheckAgainstReferences(int64_t target) {
  const bool fused = Fused(target);
  // Shapes with full and partial vectors, tiles and column blocks, and the network's own.
  for (const int64_t m : {1, 3, 8, 17, 40, 64, 100, 256}) {
    for (const int64_t k : {1, 7, 64, 104}) {
      for (const int64_t n : {1, 2, 3, 5, 16, 17}) {
        INFO("target " << hwy::TargetName(target) << " m " << m << " k " << k << " n " << n);
        const int64_t lda = m + 3, ldc = m + 1;
        const std::vector<float> a = Random(static_cast<size_t>(lda * k), 1);
        const std::vector<float> bias = Random(static_cast<size_t>(m), 2);
        const std::vector<float> bdata = Random(static_cast<size_t>(k * n), 3);
        const std::vector<float> c0 = Random(static_cast<size_t>(ldc * n), 4);
        // B column-major, and the same values read through a transposed layout.
        const StridedMatrix b{bdata.data(), k, n, 1, k};
        std::vector<float> bt(static_cast<size_t>(k * n));
        for (int64_t kk = 0; kk < k; ++kk) {
          for (int64_t j = 0; j < n; ++j) bt[static_cast<size_t>(kk * n + j)] = bdata[static_cast<size_t>(j * k + kk)];
        }
        const StridedMatrix b_transposed{bt.data(), k, n, n, 1};

        std::vector<float> c = c0;
        MatMul(a.data(), lda, m, k, b, bias.data(), false, c.data(), ldc);
        std::vector<double> ref, bound;
        DoubleReference(a, lda, m, k, b, bias.data(), &ref, &bound);
        double worst = 0;
        for (int64_t j = 0; j < n; ++j) {
          for (int64_t i = 0; i < m; ++i) {
            const size_t at = static_cast<size_t>(j * m + i);
            worst = std::max(worst, std::abs(c[static_cast<size_t>(j * ldc + i)] - ref[at]) / bound[at]);
          }
          // The padding rows between columns are untouched.
          CHECK(c[static_cast<size_t>(j * ldc + m)] == c0[static_cast<size_t>(j * ldc + m)]);
        }
        CHECK(worst <= 1.0);
        CHECK(SameBits(c.data(), OrderedReference(a, lda, m, k, b, bias.data(), false, c0, ldc, fused).data(),
                       c.size()));

        std::vector<float> acc = c0;
        MatMul(a.data(), lda, m, k, b_transposed, nullptr, true, acc.data(), ldc);
        CHECK(SameBits(acc.data(), OrderedReference(a, lda, m, k, b, nullptr, true, c0, ldc, fused).data(),
                       acc.size()));
      }
    }
  }
}

/// Column j of a 64-column B computed alone and inside every batch that contains it.
void CheckBatchInvariance(int64_t m, int64_t k) {
  constexpr int64_t kMax = 64;
  const std::vector<float> a = Random(static_cast<size_t>(m * k), 11);
  const std::vector<float> bias = Random(static_cast<size_t>(m), 12);
  const std::vector<float> bdata = Random(static_cast<size_t>(k * kMax), 13);
  std::vector<float> alone(static_cast<size_t>(m * kMax));
  for (int64_t j = 0; j < kMax; ++j) {
    const StridedMatrix col{bdata.data() + j * k, k, 1, 1, k};
    MatMul(a.data(), m, m, k, col, bias.data(), false, alone.data() + j * m, m);
  }
  std::vector<float> c(static_cast<size_t>(m * kMax));
  for (int64_t batch = 1; batch <= kMax; ++batch) {
    // Batches starting at several offsets, so every column takes every position.
    for (const int64_t first : {int64_t{0}, (kMax - batch) / 2, kMax - batch}) {
      INFO("m " << m << " k " << k << " batch " << batch << " from column " << first);
      const StridedMatrix b{bdata.data() + first * k, k, batch, 1, k};
      MatMul(a.data(), m, m, k, b, bias.data(), false, c.data(), m);
      CHECK(SameBits(c.data(), alone.data() + first * m, static_cast<size_t>(m * batch)));
    }
  }
  // And from run to run.
  std::vector<float> again(static_cast<size_t>(m * kMax));
  const StridedMatrix all{bdata.data(), k, kMax, 1, k};
  MatMul(a.data(), m, m, k, all, bias.data(), false, c.data(), m);
  MatMul(a.data(), m, m, k, all, bias.data(), false, again.data(), m);
  CHECK(SameBits(c.data(), again.data(), c.size()));
}

double MishReference(double x) { return x * std::tanh(std::log1p(std::exp(x))); }

double MishGradReference(double x) {
  const double sp = std::log1p(std::exp(x)), t = std::tanh(sp);
  return t + x * (1.0 / (1.0 + std::exp(-x))) * (1.0 - t * t);
}

void CheckMish() {
  std::vector<float> x = Random(1000, 21, 4.0f);
  x.insert(x.end(), {0.0f, -0.0f, 19.9f, 20.0f, 20.1f, 50.0f, -30.0f, -87.0f, -200.0f, 1e-7f});
  const std::vector<float> dy = Random(x.size(), 22);
  std::vector<float> y(x.size()), dx(x.size());
  MishForward(x.data(), y.data(), static_cast<int64_t>(x.size()));
  MishBackward(x.data(), dy.data(), dx.data(), static_cast<int64_t>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    INFO("x = " << x[i]);
    const double ry = MishReference(x[i]);
    CHECK(std::abs(y[i] - ry) <= 4e-7 * std::abs(ry) + 1e-38);
    const double rdx = dy[i] * MishGradReference(x[i]);
    CHECK(std::abs(dx[i] - rdx) <= 1e-6 * (std::abs(dy[i]) * (1 + std::abs(x[i]))) + 1e-38);
  }
  // Each element's bits do not depend on the array it is in or its place there.
  for (size_t len = 1; len <= 64; ++len) {
    for (size_t first = 0; first + len <= 70; first += 5) {
      std::vector<float> part(len), grad(len);
      MishForward(x.data() + first, part.data(), static_cast<int64_t>(len));
      MishBackward(x.data() + first, dy.data() + first, grad.data(), static_cast<int64_t>(len));
      CHECK(SameBits(part.data(), y.data() + first, len));
      CHECK(SameBits(grad.data(), dx.data() + first, len));
    }
  }
  // In place.
  std::vector<float> inplace = x;
  MishForward(inplace.data(), inplace.data(), static_cast<int64_t>(inplace.size()));
  CHECK(SameBits(inplace.data(), y.data(), y.size()));
}

TEST_CASE("MatMul follows the documented order of operations on every instruction set") {
  TargetGuard guard;
  const std::vector<int64_t> targets = AvailableTargets();
  REQUIRE(!targets.empty());
  for (int64_t target : targets) {
    SetTargetsForTest(target);
    REQUIRE(TargetName() == hwy::TargetName(target));
    CheckAgainstReferences(target);
  }
}

TEST_CASE("A column's MatMul bits do not depend on its batch, on every instruction set") {
  TargetGuard guard;
  for (int64_t target : AvailableTargets()) {
    SetTargetsForTest(target);
    INFO("target " << TargetName());
    CheckBatchInvariance(256, 256);  // the network's hidden layers
    CheckBatchInvariance(104, 64);   // partial vectors on every target
    CheckBatchInvariance(3, 5);
  }
}

TEST_CASE("MatMul splits its rows between threads without changing a bit") {
  TargetGuard guard;
  const int before = omp_get_max_threads();
  for (int64_t target : AvailableTargets()) {
    SetTargetsForTest(target);
    // Products large enough to be split (2^23 multiply-adds), with a partial last vector
    // of rows (1000, 333) and a partial column block (17).
    for (const auto& shape : {std::vector<int64_t>{1024, 1024, 8}, {1000, 512, 17}, {333, 1024, 32}}) {
      const int64_t m = shape[0], k = shape[1], n = shape[2];
      INFO("target " << TargetName() << " m " << m << " k " << k << " n " << n);
      const std::vector<float> a = Random(static_cast<size_t>(m * k), 31);
      const std::vector<float> bias = Random(static_cast<size_t>(m), 32);
      const std::vector<float> bdata = Random(static_cast<size_t>(k * n), 33);
      const StridedMatrix b{bdata.data(), k, n, 1, k};
      std::vector<float> one(static_cast<size_t>(m * n)), many(one.size());
      omp_set_num_threads(1);
      MatMul(a.data(), m, m, k, b, bias.data(), false, one.data(), m);
      for (const int threads : {2, 3, 8}) {
        omp_set_num_threads(threads);
        std::fill(many.begin(), many.end(), -1.0f);
        MatMul(a.data(), m, m, k, b, bias.data(), false, many.data(), m);
        CHECK(SameBits(one.data(), many.data(), one.size()));
      }
    }
  }
  omp_set_num_threads(before);
}

TEST_CASE("Mish forward and backward match the reference and are position-invariant") {
  TargetGuard guard;
  for (int64_t target : AvailableTargets()) {
    SetTargetsForTest(target);
    INFO("target " << TargetName());
    CheckMish();
  }
}

TEST_CASE("Instruction sets agree within float rounding") {
  TargetGuard guard;
  const int64_t m = 256, k = 256, n = 16;
  const std::vector<float> a = Random(static_cast<size_t>(m * k), 31);
  const std::vector<float> bdata = Random(static_cast<size_t>(k * n), 32);
  const StridedMatrix b{bdata.data(), k, n, 1, k};
  std::vector<float> best(static_cast<size_t>(m * n)), y(static_cast<size_t>(m * n));
  MatMul(a.data(), m, m, k, b, nullptr, false, best.data(), m);
  const std::vector<float> x = Random(4096, 33, 4.0f);
  std::vector<float> mish_best(x.size()), mish(x.size());
  MishForward(x.data(), mish_best.data(), static_cast<int64_t>(x.size()));
  for (int64_t target : AvailableTargets()) {
    SetTargetsForTest(target);
    INFO("target " << TargetName());
    MatMul(a.data(), m, m, k, b, nullptr, false, y.data(), m);
    double worst = 0;
    for (size_t i = 0; i < y.size(); ++i) worst = std::max(worst, double(std::abs(y[i] - best[i])));
    CHECK(worst < 1e-3);  // 256 products of unit normals: K * 2^-24 * sum |a b| ~ 2.5e-3 at worst
    MishForward(x.data(), mish.data(), static_cast<int64_t>(x.size()));
    for (size_t i = 0; i < x.size(); ++i) {
      CHECK(std::abs(mish[i] - mish_best[i]) <= 1e-6f * (1 + std::abs(mish_best[i])));
    }
  }
}

TEST_CASE("Bad MatMul arguments are rejected with a message") {
  std::vector<float> a(6), b(6), c(9);
  const StridedMatrix b32{b.data(), 2, 3, 1, 2};
  CHECK_THROWS_WITH(MatMul(a.data(), 3, 3, 3, b32, nullptr, false, c.data(), 3),
                    Catch::Contains("B has 2 rows"));
  CHECK_THROWS_WITH(MatMul(a.data(), 2, 3, 2, b32, nullptr, false, c.data(), 3),
                    Catch::Contains("leading dimensions"));
  CHECK_THROWS_WITH(MatMul(nullptr, 3, 3, 2, b32, nullptr, false, c.data(), 3),
                    Catch::Contains("null"));
  CHECK_THROWS_AS(MishForward(a.data(), c.data(), -1), std::invalid_argument);
  // K = 0 is an empty sum: C = bias.
  const std::vector<float> bias{1, 2, 3};
  const StridedMatrix empty{b.data(), 0, 2, 1, 0};
  MatMul(a.data(), 3, 3, 0, empty, bias.data(), false, c.data(), 3);
  CHECK(c[0] == 1);
  CHECK(c[5] == 3);
}

TEST_CASE("The FMA peak loop runs on the dispatched instruction set") {
  const FmaPeak peak = MeasureFmaPeak(0.01, 2);
  CHECK(peak.target == TargetName());
  CHECK(peak.accumulators >= 16);
  CHECK(peak.lanes == VectorLanes());
  CHECK(peak.lanes >= 4);
  CHECK(peak.gflops > 0.5);
  CHECK_THROWS_AS(MeasureFmaPeak(0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace sgad::kernels
