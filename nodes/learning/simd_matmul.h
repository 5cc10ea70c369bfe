// Single-precision matrix products for the SOM's hot loops (distances of every sample to every
// prototype, neighbourhood-weighted sums). The project builds for baseline x86-64, where Eigen's
// products run on SSE2 only; these kernels are compiled for AVX2+FMA and AVX-512 (per-function
// target attributes, no Eigen inside) and chosen at run time from what the CPU supports, with
// Eigen as the portable fallback. Results agree across levels to float rounding; on one machine
// they are bit-identical run to run.
#pragma once

#include <cstddef>
#include <vector>

namespace affordflow::learning::simd {

enum class Level { kPortable, kAvx2, kAvx512 };

const char* level_name(Level level);

/// The best level this CPU supports, lowered by the environment variable AFFORDFLOW_SIMD
/// (portable, avx2, avx512) when it is set; read once per process.
Level active_level();

/// Whether this CPU can run `level`.
bool level_supported(Level level);

/// The right-hand matrix B (K x N) of a product, laid out for the kernels of one level.
class PackedMatrix {
 public:
  PackedMatrix() = default;
  /// B from a row-major K x N matrix with leading dimension ld (>= n).
  static PackedMatrix from_rows(const float* b, size_t ld, int k, int n, Level level);
  /// B as the transpose of a row-major N x K matrix with leading dimension ld (>= k).
  static PackedMatrix from_transposed(const float* bt, size_t ld, int k, int n, Level level);

  int rows() const { return k_; }
  int cols() const { return n_; }
  Level level() const { return level_; }

 private:
  friend void matmul(const float* a, size_t lda, int m, const PackedMatrix& b, float* c,
                     size_t ldc);
  std::vector<float> data_;  ///< portable: K x N row-major; else panels of nr_ columns, K x nr_
  int k_ = 0;
  int n_ = 0;
  int nr_ = 0;
  Level level_ = Level::kPortable;
};

/// matmul works through A in blocks of this many rows: calls on slices of A that start at
/// multiples of it give the same bytes as one call on the whole (at every level).
inline constexpr int kRowBlock = 120;

/// C (m x N, row-major, leading dimension ldc) = A (m x K, row-major, lda) * B.
void matmul(const float* a, size_t lda, int m, const PackedMatrix& b, float* c, size_t ldc);

/// Index of the smallest of v[0 .. n) (n >= 1; the first on ties, NaNs never win unless all are).
int argmin(const float* v, int n, Level level);

}  // namespace affordflow::learning::simd
