// Highway implementation of kernels.h: compiled once per instruction set by
// foreach_target.h, and called through HWY_DYNAMIC_DISPATCH.

// Sizeless vector types (SVE, RVV) cannot be held in arrays, which the register tiles
// below are; on those machines the fixed-size NEON / portable targets are used instead.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "model/kernels/kernels.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/cache_control.h"
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <type_traits>
#include <vector>

#include "common/check/check.h"
#include "model/kernels/kernels.h"

#include <omp.h>

HWY_BEFORE_NAMESPACE();
namespace sgad::kernels {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;

/// Largest vector (in floats) any compiled target has; bounds the tail buffers.
constexpr size_t kMaxLanes = 64;

/// Vector registers of the target: tiles are sized to fit them.
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
constexpr size_t kRegisters = 32;
#else
constexpr size_t kRegisters = 16;
#endif

/// Columns of the widest register block: 8 where 32 vector registers hold its 24
/// accumulators, 4 on 16-register targets.
constexpr size_t kWideColumns = kRegisters == 32 ? 8 : 4;

/// Row vectors of a tile NR columns wide: MR * NR accumulators, the MR loaded A vectors
/// (or memory operands) and one broadcast fit the registers. A one-column tile streams
/// whole columns of A.
template <size_t NR>
constexpr size_t RowVectors() {
  if constexpr (NR == 1) return kRegisters == 32 ? 16 : 12;
  if constexpr (NR == 4) return kRegisters == 32 ? 4 : 3;
  return 3;  // NR == 8 (32 registers only)
}

/// Columns of A (k steps) ahead of the current one whose tile rows a multi-column tile
/// prefetches. A row block reads a few vectors from each of K columns lda apart, a
/// pattern the hardware prefetchers follow poorly once the weights exceed L2: on the
/// PushT network at batch 8 (one column block, so A streams from L3), 8 columns ahead cut
/// a DDIM-10 chunk from 757-770 to 591-601 us (16 ahead: 605-615); batch 16 unchanged.
/// Prefetching changes no arithmetic.
constexpr size_t kPrefetchColumns = 8;

/// Columns packed per sub-panel: a block of 4 or 8 columns is packed as 1 or 2
/// sub-panels of kSubColumns interleaved columns.
constexpr size_t kSubColumns = 4;

/// Columns' packed operand: a block of NR >= 4 columns is NR / 4 sub-panels of K x 4
/// floats; element (k, c) of the block is at panel[(c / 4) * 4 K + 4 k + c % 4]. Padded
/// columns are zero. A block of one column is the column itself when B's rows are
/// contiguous (nothing packed).
thread_local std::vector<float> tls_panel;
/// A block of NR (1, 4 or kWideColumns) consecutive columns of C, of which `valid` are
/// real and the rest zero padding; its packed panel starts at panel[offset].
struct ColumnBlock {
  size_t first = 0, width = 0, valid = 0, offset = 0;
};

/// The column blocks of the current call.
thread_local std::vector<ColumnBlock> tls_blocks;
/// A's last, partial row block packed with zero rows, (MR * lanes) x K.
thread_local std::vector<float> tls_rows;

/// One register tile: C(rows, NR cols) from A (its rows of this block, leading
/// dimension lda) and a packed panel. `rows_valid` < MR * N only for the last block, whose
/// A then comes zero-padded (so every load is a full vector) and whose C, bias go
/// through a stack buffer. The arithmetic per element never depends on MR, NR, rows_valid
/// or cols_valid.
template <size_t MR, size_t NR>
HWY_INLINE void Tile(const D d, size_t k, const float* HWY_RESTRICT a, size_t lda,
                     const float* HWY_RESTRICT panel, const float* HWY_RESTRICT bias,
                     bool accumulate, float* HWY_RESTRICT c, size_t ldc, size_t rows_valid,
                     size_t cols_valid) {
  const size_t n = hn::Lanes(d);
  V acc[MR][NR];
#pragma GCC unroll 16
  for (size_t r = 0; r < MR; ++r) {
#pragma GCC unroll 16
    for (size_t j = 0; j < NR; ++j) acc[r][j] = hn::Zero(d);
  }
  // Sub-panel j / 4 holds column j at stride 4 (a one-column panel at stride 1).
  constexpr size_t kStep = NR == 1 ? 1 : kSubColumns;
  for (size_t kk = 0; kk < k; ++kk) {
    const float* HWY_RESTRICT ak = a + kk * lda;
    const float* HWY_RESTRICT pk = panel + kk * kStep;
    V w[MR];
    if constexpr (NR > 1) {
      if (kk + kPrefetchColumns < k) {
#pragma GCC unroll 16
        for (size_t r = 0; r < MR; ++r) hwy::Prefetch(ak + kPrefetchColumns * lda + r * n);
      }
    }
#pragma GCC unroll 16
    for (size_t r = 0; r < MR; ++r) w[r] = hn::LoadU(d, ak + r * n);
#pragma GCC unroll 16
    for (size_t j = 0; j < NR; ++j) {
      const V x = hn::Set(d, pk[(j / kSubColumns) * kSubColumns * k + j % kSubColumns]);
#pragma GCC unroll 16
      for (size_t r = 0; r < MR; ++r) acc[r][j] = hn::MulAdd(w[r], x, acc[r][j]);
    }
  }
  const bool full = rows_valid == MR * n;
  alignas(64) float buf[kMaxLanes * MR];
  for (size_t j = 0; j < cols_valid; ++j) {
    float* cj = c + j * ldc;
    if (full) {
#pragma GCC unroll 16
      for (size_t r = 0; r < MR; ++r) {
        V y = acc[r][j];
        if (bias) y = hn::Add(y, hn::LoadU(d, bias + r * n));
        if (accumulate) y = hn::Add(hn::LoadU(d, cj + r * n), y);
        hn::StoreU(y, d, cj + r * n);
      }
    } else {
      // Partial block: the same adds on zero-padded copies, then only the valid rows out.
      std::fill(buf, buf + MR * n, 0.0f);
      if (accumulate) std::copy(cj, cj + rows_valid, buf);
      alignas(64) float bias_buf[kMaxLanes * MR] = {};
      if (bias) std::copy(bias, bias + rows_valid, bias_buf);
#pragma GCC unroll 16
      for (size_t r = 0; r < MR; ++r) {
        V y = acc[r][j];
        if (bias) y = hn::Add(y, hn::Load(d, bias_buf + r * n));
        if (accumulate) y = hn::Add(hn::Load(d, buf + r * n), y);
        hn::Store(y, d, buf + r * n);
      }
      std::copy(buf, buf + rows_valid, cj);
    }
  }
}

/// Runs tiles of MR row vectors (or fewer for the last block) and NR columns over C.
template <size_t NR, size_t MR>
HWY_INLINE void TileRows(const D d, size_t vecs, size_t k, const float* a, size_t lda,
                         const float* panel, const float* bias, bool accumulate, float* c,
                         size_t ldc, size_t rows_valid, size_t cols_valid) {
  if constexpr (MR > 1) {
    if (vecs < MR) {
      TileRows<NR, MR - 1>(d, vecs, k, a, lda, panel, bias, accumulate, c, ldc, rows_valid,
                           cols_valid);
      return;
    }
  }
  Tile<MR, NR>(d, k, a, lda, panel, bias, accumulate, c, ldc, rows_valid, cols_valid);
}

void MatMulImpl(const float* a, int64_t lda_in, int64_t m_in, int64_t k_in,
                const sgad::kernels::StridedMatrix& b, const float* bias, bool accumulate,
                float* c, int64_t ldc_in) {
  const D d;
  const size_t n = hn::Lanes(d);
  SGAD_DEMAND(n <= kMaxLanes);
  const size_t lda = static_cast<size_t>(lda_in), m = static_cast<size_t>(m_in),
               k = static_cast<size_t>(k_in), ldc = static_cast<size_t>(ldc_in);
  const size_t cols = static_cast<size_t>(b.cols);

  // Column blocks: a single column alone; otherwise full wide blocks and a last one
  // padded to 4 or kWideColumns columns. Every width runs the same Tile template.
  std::vector<ColumnBlock>& blocks = tls_blocks;
  if (blocks.size() < cols / kWideColumns + 1) blocks.resize(cols / kWideColumns + 1);
  ColumnBlock* list = blocks.data();
  size_t count = 0, offset = 0;
  for (size_t first = 0; first < cols;) {
    const size_t left = cols - first;
    const size_t width = cols == 1 ? 1 : left >= kWideColumns ? kWideColumns : left <= 4 ? 4 : kWideColumns;
    const size_t valid = std::min(width, left);
    list[count++] = ColumnBlock{first, width, valid, offset};
    offset += width * k;
    first += valid;
  }
  // Pack B once: every row block then reads contiguous, zero-padded column panels. A
  // single column with contiguous rows is read in place.
  const bool in_place = cols == 1 && b.row_stride == 1;
  std::vector<float>& panel = tls_panel;
  if (!in_place && panel.size() < offset) panel.resize(offset);
  for (size_t bi = 0; bi < count && !in_place; ++bi) {
    const ColumnBlock& blk = list[bi];
    float* p = panel.data() + blk.offset;
    const auto column = [&](size_t j) {
      return b.data + static_cast<ptrdiff_t>(blk.first + j) * b.col_stride;
    };
    if (blk.width == 1) {
      const float* src = column(0);
      for (size_t kk = 0; kk < k; ++kk) p[kk] = src[static_cast<ptrdiff_t>(kk) * b.row_stride];
      continue;
    }
    for (size_t s0 = 0; s0 < blk.width; s0 += kSubColumns, p += kSubColumns * k) {
      size_t kk = 0;
      if (b.row_stride == 1) {
        // Contiguous columns: four vectors of rows interleaved into the sub-panel.
        const float* src[kSubColumns];
        for (size_t j = 0; j < kSubColumns; ++j) {
          src[j] = s0 + j < blk.valid ? column(s0 + j) : nullptr;
        }
        const V zero = hn::Zero(d);
        for (; kk + n <= k; kk += n) {
          const V v0 = src[0] ? hn::LoadU(d, src[0] + kk) : zero;
          const V v1 = src[1] ? hn::LoadU(d, src[1] + kk) : zero;
          const V v2 = src[2] ? hn::LoadU(d, src[2] + kk) : zero;
          const V v3 = src[3] ? hn::LoadU(d, src[3] + kk) : zero;
          hn::StoreInterleaved4(v0, v1, v2, v3, d, p + kk * kSubColumns);
        }
      }
      for (; kk < k; ++kk) {
        for (size_t j = 0; j < kSubColumns; ++j) {
          p[kk * kSubColumns + j] =
              s0 + j < blk.valid
                  ? column(s0 + j)[static_cast<ptrdiff_t>(kk) * b.row_stride]
                  : 0.0f;
        }
      }
    }
  }

  // Row blocks as tall as the widest tile in use; each runs across all column blocks
  // while its rows of A stay in cache. When the rows would end in a block of one vector
  // (a tile that cannot hide the FMA latency), the last two blocks share their vectors
  // instead (3 + 1 -> 2 + 2); row blocking never changes an element's arithmetic.
  const size_t block_vecs = cols == 1 ? RowVectors<1>() : RowVectors<kWideColumns>();
  const size_t block_rows = block_vecs * n;
  const size_t total_vecs = (m + n - 1) / n;
  const bool balance_tail = block_vecs == 3 && total_vecs >= 4 && total_vecs % 3 == 1;
  const size_t balanced_from = balance_tail ? (total_vecs - 4) * n : m;
  for (size_t i0 = 0; i0 < m;) {
    const size_t step = i0 >= balanced_from ? 2 * n : block_rows;
    const size_t rows = std::min(step, m - i0);
    const size_t vecs = (rows + n - 1) / n;
    const float* ablock = a + i0;
    size_t ablock_ld = lda;
    if (rows % n != 0) {
      // Last block: pad A's rows to whole vectors so every load is in bounds.
      std::vector<float>& tail = tls_rows;
      const size_t padded = vecs * n;
      tail.assign(padded * k, 0.0f);
      for (size_t kk = 0; kk < k; ++kk) {
        std::memcpy(tail.data() + kk * padded, a + kk * lda + i0, rows * sizeof(float));
      }
      ablock = tail.data();
      ablock_ld = padded;
    }
    const float* bias_block = bias ? bias + i0 : nullptr;
    for (size_t bi = 0; bi < count; ++bi) {
      const ColumnBlock& blk = list[bi];
      const float* p = in_place ? b.data : panel.data() + blk.offset;
      float* cblock = c + blk.first * ldc + i0;
      // Sub-blocks of the tile height for this width (the row split never changes an
      // element's arithmetic).
      const auto run = [&](auto nr_tag) {
        constexpr size_t NR = decltype(nr_tag)::value;
        constexpr size_t MR = RowVectors<NR>();
        for (size_t v0 = 0; v0 < vecs; v0 += MR) {
          const size_t sub_vecs = std::min(MR, vecs - v0);
          const size_t sub_rows = std::min(sub_vecs * n, rows - v0 * n);
          TileRows<NR, MR>(d, sub_vecs, k, ablock + v0 * n, ablock_ld, p,
                           bias_block ? bias_block + v0 * n : nullptr, accumulate,
                           cblock + v0 * n, ldc, sub_rows, blk.valid);
        }
      };
      if (blk.width == 1) {
        run(std::integral_constant<size_t, 1>());
      } else if (blk.width == 4) {
        run(std::integral_constant<size_t, 4>());
      } else {
        run(std::integral_constant<size_t, kWideColumns>());
      }
    }
    i0 += rows;
  }
}

/// Mish of one vector (see kernels.h).
HWY_INLINE V MishVec(const D d, V x) {
  const V two = hn::Set(d, 2.0f);
  const V e = hn::Exp(d, hn::Min(x, hn::Set(d, 20.0f)));
  const V t = hn::Mul(e, hn::Add(e, two));
  return hn::Mul(x, hn::Div(t, hn::Add(t, two)));
}

/// Mish's derivative at x times dy (see kernels.h).
HWY_INLINE V MishGradVec(const D d, V x, V dy) {
  const V one = hn::Set(d, 1.0f), two = hn::Set(d, 2.0f);
  const V e = hn::Exp(d, hn::Min(x, hn::Set(d, 20.0f)));
  const V t = hn::Mul(e, hn::Add(e, two));
  const V s = hn::Div(t, hn::Add(t, two));
  const V sig = hn::Div(e, hn::Add(e, one));
  return hn::Mul(dy, hn::Add(s, hn::Mul(hn::Mul(x, sig), hn::Sub(one, hn::Mul(s, s)))));
}

void MishForwardImpl(const float* x, float* y, int64_t count) {
  const D d;
  const size_t n = hn::Lanes(d), total = static_cast<size_t>(count);
  size_t i = 0;
  for (; i + n <= total; i += n) hn::StoreU(MishVec(d, hn::LoadU(d, x + i)), d, y + i);
  if (i < total) {
    alignas(64) float buf[kMaxLanes] = {};
    std::copy(x + i, x + total, buf);
    hn::Store(MishVec(d, hn::Load(d, buf)), d, buf);
    std::copy(buf, buf + (total - i), y + i);
  }
}

void MishBackwardImpl(const float* x, const float* dy, float* dx, int64_t count) {
  const D d;
  const size_t n = hn::Lanes(d), total = static_cast<size_t>(count);
  size_t i = 0;
  for (; i + n <= total; i += n) {
    hn::StoreU(MishGradVec(d, hn::LoadU(d, x + i), hn::LoadU(d, dy + i)), d, dx + i);
  }
  if (i < total) {
    alignas(64) float xb[kMaxLanes] = {}, db[kMaxLanes] = {};
    std::copy(x + i, x + total, xb);
    std::copy(dy + i, dy + total, db);
    hn::Store(MishGradVec(d, hn::Load(d, xb), hn::Load(d, db)), d, xb);
    std::copy(xb, xb + (total - i), dx + i);
  }
}

/// `iterations` rounds of kAcc independent fused multiply-adds; returns a sum of the
/// accumulators so the loop cannot be elided. Each accumulator computes acc + acc * eps
/// with eps below half an ulp, so values stay put (no overflow, no denormals) while every
/// instruction is a real FMA whose only register operand is its accumulator.
float FmaLoopImpl(int64_t iterations, float start) {
  const D d;
  constexpr size_t kAcc = kRegisters == 32 ? 24 : 16;
  V acc[kAcc];
#pragma GCC unroll 32
  for (size_t i = 0; i < kAcc; ++i) acc[i] = hn::Set(d, start + static_cast<float>(i));
  const V eps = hn::Set(d, 1.0f / (1 << 30));
  for (int64_t it = 0; it < iterations; ++it) {
#pragma GCC unroll 32
    for (size_t i = 0; i < kAcc; ++i) acc[i] = hn::MulAdd(acc[i], eps, acc[i]);
  }
  V sum = hn::Zero(d);
#pragma GCC unroll 32
  for (size_t i = 0; i < kAcc; ++i) sum = hn::Add(sum, acc[i]);
  return hn::GetLane(hn::SumOfLanes(d, sum));
}

int64_t WideColumnsImpl() { return static_cast<int64_t>(kWideColumns); }
int64_t FmaAccumulatorsImpl() { return kRegisters == 32 ? 24 : 16; }
int64_t LanesImpl() { return static_cast<int64_t>(hn::Lanes(D())); }
const char* TargetNameImpl() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace sgad::kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sgad::kernels {
namespace {

/// Row blocks of MatMul are split between threads in multiples of this many vectors of
/// rows (the tallest register tile), so no thread's share ends in a partial tile.
constexpr int64_t kRowSplitVectors = 3;

/// Multiply-adds of one MatMul below which it is not split. A parallel region per product
/// costs more than it saves on the networks here: on a 2-core VM, splitting every
/// 256 x 256 x 16 product made a DDPM-100 decision of 16 samples 10-40% slower than one
/// thread (about 1200 regions per decision), so only products of 8M multiply-adds or more
/// (about 60 us on one core), e.g. 1024-wide layers at batch 8, are split.
constexpr int64_t kMinSplitWork = int64_t{1} << 23;

/// Threads MatMul splits its rows across: omp_get_max_threads() outside a parallel
/// region when the product is large enough and has rows for two tiles per thread;
/// 1 inside a parallel region (callers that split batches keep each product whole).
int RowThreads(int64_t m, int64_t k, int64_t n) {
  if (omp_in_parallel() || m * k * n < kMinSplitWork) return 1;
  const int64_t unit = kRowSplitVectors * VectorLanes();
  const int64_t by_rows = m / (2 * unit);
  return static_cast<int>(std::clamp<int64_t>(by_rows, 1, omp_get_max_threads()));
}

}  // namespace

HWY_EXPORT(MatMulImpl);
HWY_EXPORT(MishForwardImpl);
HWY_EXPORT(MishBackwardImpl);
HWY_EXPORT(FmaLoopImpl);
HWY_EXPORT(FmaAccumulatorsImpl);
HWY_EXPORT(WideColumnsImpl);
HWY_EXPORT(LanesImpl);
HWY_EXPORT(TargetNameImpl);

void MatMul(const float* a, int64_t lda, int64_t m, int64_t k, const StridedMatrix& b,
            const float* bias, bool accumulate, float* c, int64_t ldc) {
  SGAD_THROW_UNLESS(m >= 0 && k >= 0 && b.cols >= 0,
                    "MatMul: negative size (m " + std::to_string(m) + ", k " + std::to_string(k) +
                        ", n " + std::to_string(b.cols) + ")");
  SGAD_THROW_UNLESS(b.rows == k, "MatMul: A is " + std::to_string(m) + " x " + std::to_string(k) +
                                     " but B has " + std::to_string(b.rows) + " rows");
  SGAD_THROW_UNLESS(lda >= std::max<int64_t>(m, 1) && ldc >= std::max<int64_t>(m, 1),
                    "MatMul: leading dimensions lda " + std::to_string(lda) + ", ldc " +
                        std::to_string(ldc) + " must be at least m = " + std::to_string(m));
  if (m == 0 || b.cols == 0) return;
  SGAD_THROW_UNLESS(c != nullptr, "MatMul: C is null");
  if (k == 0) {
    // An empty sum: C = bias (+ C).
    for (int64_t j = 0; j < b.cols; ++j) {
      for (int64_t i = 0; i < m; ++i) {
        float& cij = c[j * ldc + i];
        const float sum = bias ? bias[i] : 0.0f;
        cij = accumulate ? cij + sum : sum;
      }
    }
    return;
  }
  SGAD_THROW_UNLESS(a != nullptr && b.data != nullptr, "MatMul: A or B is null");
  const int threads = RowThreads(m, k, b.cols);
  if (threads <= 1) {
    HWY_DYNAMIC_DISPATCH(MatMulImpl)(a, lda, m, k, b, bias, accumulate, c, ldc);
    return;
  }
  // Row split: each thread computes whole rows of C over the full K (its own packed panel
  // of B), so every element's instruction sequence is the one-thread sequence.
  const int64_t unit = kRowSplitVectors * VectorLanes();
  const int64_t units = (m + unit - 1) / unit;
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    const int64_t begin = std::min(m, units * t / threads * unit);
    const int64_t end = std::min(m, units * (t + 1) / threads * unit);
    if (end > begin) {
      HWY_DYNAMIC_DISPATCH(MatMulImpl)(a + begin, lda, end - begin, k, b,
                                       bias ? bias + begin : nullptr, accumulate, c + begin, ldc);
    }
  }
}

void MishForward(const float* x, float* y, int64_t n) {
  SGAD_THROW_UNLESS(n >= 0, "MishForward: negative size " + std::to_string(n));
  if (n == 0) return;
  SGAD_THROW_UNLESS(x != nullptr && y != nullptr, "MishForward: null data");
  HWY_DYNAMIC_DISPATCH(MishForwardImpl)(x, y, n);
}

void MishBackward(const float* x, const float* dy, float* dx, int64_t n) {
  SGAD_THROW_UNLESS(n >= 0, "MishBackward: negative size " + std::to_string(n));
  if (n == 0) return;
  SGAD_THROW_UNLESS(x != nullptr && dy != nullptr && dx != nullptr, "MishBackward: null data");
  HWY_DYNAMIC_DISPATCH(MishBackwardImpl)(x, dy, dx, n);
}

std::string TargetName() { return HWY_DYNAMIC_DISPATCH(TargetNameImpl)(); }

int64_t VectorLanes() { return HWY_DYNAMIC_DISPATCH(LanesImpl)(); }

int64_t ColumnBlock() { return HWY_DYNAMIC_DISPATCH(WideColumnsImpl)(); }

FmaPeak MeasureFmaPeak(double min_seconds, int rounds) {
  SGAD_THROW_UNLESS(min_seconds > 0 && rounds >= 1,
                    "MeasureFmaPeak: min_seconds must be > 0 and rounds >= 1");
  FmaPeak out;
  out.target = TargetName();
  out.lanes = VectorLanes();
  out.accumulators = static_cast<int>(HWY_DYNAMIC_DISPATCH(FmaAccumulatorsImpl)());
  const auto timed = [](int64_t iterations) {
    const auto start = std::chrono::steady_clock::now();
    volatile float sink = HWY_DYNAMIC_DISPATCH(FmaLoopImpl)(iterations, 1.0f);
    (void)sink;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // Grow the loop until one run lasts min_seconds, then keep the best of `rounds`.
  int64_t iterations = 1 << 14;
  double seconds = timed(iterations);
  while (seconds < min_seconds) {
    iterations *= 2;
    seconds = timed(iterations);
  }
  for (int r = 1; r < rounds; ++r) seconds = std::min(seconds, timed(iterations));
  out.seconds = seconds;
  out.gflops = 2.0 * static_cast<double>(iterations) * out.accumulators *
               static_cast<double>(out.lanes) / seconds / 1e9;
  return out;
}

void SetTargetsForTest(int64_t targets) { hwy::SetSupportedTargetsForTest(targets); }

std::vector<int64_t> AvailableTargets() { return hwy::SupportedAndGeneratedTargets(); }

}  // namespace sgad::kernels
#endif  // HWY_ONCE
