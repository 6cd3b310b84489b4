#pragma once

// Batch-invariant float32 kernels of the networks, vectorized with Google Highway and
// dispatched at run time to the best instruction set of the CPU (AVX-512, AVX2+FMA, SSE4,
// or portable 128-bit code; NEON on ARM), so one binary runs every machine at its best.
//
// Batch invariance. Output element C(i, j) of MatMul is always computed by the same
// instruction sequence: one vector lane accumulator, started at zero, updated by a fused
// multiply-add with A(i, k) * B(k, j) for k = 0, 1, ..., K-1 in that order (never split
// over K, never reordered), then the bias and the accumulated C added, in that order.
// Columns are register-blocked: a tile of rows x ColumnBlock() columns shares each load
// of A. A batch that is not a multiple of the block ends with one block padded with zero
// columns to 4 or ColumnBlock() columns, and a batch of exactly one column runs the tile
// one column wide; every width is the same Tile template, whose per-element instruction
// sequence does not depend on the width (no scalar remainder path). The elementwise
// kernels run the same vector code on every element, the last partial vector on a
// zero-padded copy. Hence a column's bits do not depend on the batch it is computed in,
// on its position in it, or on the run.
//
// What holds across instruction sets: on one machine and one dispatched target, results
// are bitwise reproducible, at any batch size. Different targets (AVX-512 vs AVX2 vs
// SSE4, another CPU) use the same order of operations but different exp polynomials and
// FMA availability (SSE4 and the portable target emulate the fused multiply-add by a
// multiply and an add), so results agree within float rounding: a relative error of
// order K * 2^-24 for MatMul and a few ulp for the elementwise functions, not bitwise.
//
// Threads. Called outside an OpenMP parallel region, MatMul splits the rows of C between
// up to omp_get_max_threads() threads when the product has at least 2^23 multiply-adds
// and two register tiles of rows per thread; each thread computes whole rows over the
// full K with the one-thread instruction sequence, so the result is bitwise the same for
// any thread count. Inside a parallel region (callers that split a batch by columns) it
// runs on the calling thread.
//
// All functions are thread-safe; each thread packs its operands in its own scratch.

#include <cstdint>
#include <string>
#include <vector>

namespace sgad::kernels {

/// A read-only float matrix with arbitrary strides: element (r, c) is at
/// data[r * row_stride + c * col_stride]. A column-major (rows x cols) matrix with
/// leading dimension ld is {data, rows, cols, 1, ld}; its transpose is
/// {data, cols, rows, ld, 1}.
struct StridedMatrix {
  const float* data = nullptr;  ///< element (0, 0)
  int64_t rows = 0;             ///< number of rows
  int64_t cols = 0;             ///< number of columns
  int64_t row_stride = 1;       ///< elements between (r, c) and (r + 1, c)
  int64_t col_stride = 0;       ///< elements between (r, c) and (r, c + 1)
};

/// C = A B (+ bias broadcast over columns) (+ C when `accumulate`), in float32.
/// A is column-major (m x k) with leading dimension lda >= m; B is (k x n), any strides;
/// C is column-major (m x n) with leading dimension ldc >= m and must not overlap A or B.
/// `bias` (m elements) may be null. Element order: see the file comment. Throws
/// std::invalid_argument on negative sizes, short leading dimensions or null data.
/// Large products run on several threads (see the file comment).
void MatMul(const float* a, int64_t lda, int64_t m, int64_t k, const StridedMatrix& b,
            const float* bias, bool accumulate, float* c, int64_t ldc);

/// Mish activation y = x * (t / (t + 2)) with t = e (e + 2) and e = exp(min(x, 20)),
/// which is x * tanh(softplus(x)) to float precision, over `n` contiguous elements.
/// y may be x (in place).
void MishForward(const float* x, float* y, int64_t n);

/// Derivative of MishForward applied to dy: dx = dy * (s + (x * (e / (e + 1))) * (1 - s^2))
/// with s = t / (t + 2) and t, e as in MishForward over `n`
/// contiguous elements. dx may be x or dy.
void MishBackward(const float* x, const float* dy, float* dx, int64_t n);

/// Name of the instruction set the kernels dispatch to on this CPU, e.g. "AVX2",
/// "AVX3" (AVX-512), "SSE4", "EMU128" (portable).
std::string TargetName();

/// Floats per vector of the dispatched instruction set (8 for AVX2, 16 for AVX-512).
int64_t VectorLanes();

/// Columns of MatMul's widest register block on the dispatched instruction set (8 with
/// 32 vector registers, 4 with 16).
int64_t ColumnBlock();

/// Result of the FMA-throughput loop.
struct FmaPeak {
  std::string target;       ///< instruction set it ran on
  int accumulators = 0;     ///< independent vector accumulators in the loop
  int64_t lanes = 0;        ///< floats per vector
  double seconds = 0;       ///< wall time of the timed loop
  double gflops = 0;        ///< 2 * FMAs / seconds / 1e9 (one core)
};

/// Measures one core's float32 FMA throughput on the dispatched instruction set with a
/// loop of independent vector accumulators (24 on targets with 32 vector registers, 16
/// otherwise), for at least `min_seconds`; the best of `rounds` timings.
/// Throws std::invalid_argument unless min_seconds > 0 and rounds >= 1.
FmaPeak MeasureFmaPeak(double min_seconds = 0.05, int rounds = 3);

/// Restricts dispatch to the instruction sets in `targets` (Highway target bits; 0
/// restores all the CPU supports), e.g. to compare targets in tests. Not thread-safe:
/// call while no kernel runs.
void SetTargetsForTest(int64_t targets);

/// Highway target bits of every instruction set compiled in and supported by this CPU.
std::vector<int64_t> AvailableTargets();

}  // namespace sgad::kernels
