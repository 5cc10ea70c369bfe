// Register-blocked GEMM micro-kernels: an MR x NR block of C is held in vector registers while
// k runs over the whole (short) inner dimension; B is packed into contiguous K x NR panels so
// that its loads are sequential, A is read in place (one broadcast per row and k).
#include "learning/simd_matmul.h"

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define AFFORDFLOW_LEARNING_X86 1
#endif

namespace affordflow::learning::simd {
namespace {

// kRowBlock (the header): a multiple of both kernels' MR, small enough for A's block to stay in
// L2.
static_assert(kRowBlock % 12 == 0 && kRowBlock % 6 == 0);

#if defined(AFFORDFLOW_LEARNING_X86)

constexpr int kMr512 = 12;
constexpr int kNr512 = 32;
constexpr int kMr256 = 6;
constexpr int kNr256 = 16;

/// C[0..MR) x [0..32) = A[0..MR) x [0..k) * panel (k x 32), 24 accumulators in zmm registers.
__attribute__((target("avx512f"))) void kernel_avx512(const float* a, size_t lda,
                                                      const float* panel, int k, float* c,
                                                      size_t ldc) {
  __m512 c0[kMr512];
  __m512 c1[kMr512];
  for (int r = 0; r < kMr512; ++r) {
    c0[r] = _mm512_setzero_ps();
    c1[r] = _mm512_setzero_ps();
  }
  for (int p = 0; p < k; ++p) {
    const __m512 b0 = _mm512_loadu_ps(panel + static_cast<size_t>(p) * kNr512);
    const __m512 b1 = _mm512_loadu_ps(panel + static_cast<size_t>(p) * kNr512 + 16);
    for (int r = 0; r < kMr512; ++r) {
      const __m512 x = _mm512_set1_ps(a[r * lda + p]);
      c0[r] = _mm512_fmadd_ps(x, b0, c0[r]);
      c1[r] = _mm512_fmadd_ps(x, b1, c1[r]);
    }
  }
  for (int r = 0; r < kMr512; ++r) {
    _mm512_storeu_ps(c + r * ldc, c0[r]);
    _mm512_storeu_ps(c + r * ldc + 16, c1[r]);
  }
}

/// As kernel_avx512 with MR = 6, NR = 16 and 12 ymm accumulators.
__attribute__((target("avx2,fma"))) void kernel_avx2(const float* a, size_t lda, const float* panel,
                                                     int k, float* c, size_t ldc) {
  __m256 c0[kMr256];
  __m256 c1[kMr256];
  for (int r = 0; r < kMr256; ++r) {
    c0[r] = _mm256_setzero_ps();
    c1[r] = _mm256_setzero_ps();
  }
  for (int p = 0; p < k; ++p) {
    const __m256 b0 = _mm256_loadu_ps(panel + static_cast<size_t>(p) * kNr256);
    const __m256 b1 = _mm256_loadu_ps(panel + static_cast<size_t>(p) * kNr256 + 8);
    for (int r = 0; r < kMr256; ++r) {
      const __m256 x = _mm256_broadcast_ss(a + r * lda + p);
      c0[r] = _mm256_fmadd_ps(x, b0, c0[r]);
      c1[r] = _mm256_fmadd_ps(x, b1, c1[r]);
    }
  }
  for (int r = 0; r < kMr256; ++r) {
    _mm256_storeu_ps(c + r * ldc, c0[r]);
    _mm256_storeu_ps(c + r * ldc + 8, c1[r]);
  }
}

/// Smallest value by 16-lane minima, then the first index holding it.
__attribute__((target("avx512f"))) int argmin_avx512(const float* v, int n) {
  __m512 lanes = _mm512_set1_ps(std::numeric_limits<float>::infinity());
  int j = 0;
  for (; j + 16 <= n; j += 16)
    lanes = _mm512_mask_min_ps(lanes, 0xFFFF, lanes, _mm512_loadu_ps(v + j));
  alignas(64) float lane_values[16];
  _mm512_store_ps(lane_values, lanes);
  float best = lane_values[0];
  for (int l = 1; l < 16; ++l) best = lane_values[l] < best ? lane_values[l] : best;
  for (; j < n; ++j) best = v[j] < best ? v[j] : best;
  const __m512 target = _mm512_set1_ps(best);
  for (j = 0; j + 16 <= n; j += 16) {
    const __mmask16 hit = _mm512_cmp_ps_mask(_mm512_loadu_ps(v + j), target, _CMP_EQ_OQ);
    if (hit) return j + __builtin_ctz(static_cast<unsigned>(hit));
  }
  for (; j < n; ++j)
    if (v[j] == best) return j;
  return 0;  // every value NaN
}

using Kernel = void (*)(const float*, size_t, const float*, int, float*, size_t);

/// Blocked product over panels; full MR x NR tiles go straight to C, edge tiles through a
/// buffer (A's last rows zero-padded, C's last panel clipped to N).
void matmul_panels(Kernel kernel, int mr, int nr, const float* a, size_t lda, int m,
                   const std::vector<float>& panels, int k, int n, float* c, size_t ldc) {
  const int panel_count = (n + nr - 1) / nr;
  std::vector<float> a_edge(static_cast<size_t>(mr) * std::max(k, 1), 0.0f);
  std::vector<float> tile(static_cast<size_t>(mr) * nr);
  for (int i0 = 0; i0 < m; i0 += kRowBlock) {
    const int i1 = std::min(m, i0 + kRowBlock);
    for (int p = 0; p < panel_count; ++p) {
      const float* panel = panels.data() + static_cast<size_t>(p) * k * nr;
      const int col = p * nr;
      const int width = std::min(nr, n - col);
      for (int i = i0; i < i1; i += mr) {
        const int rows = std::min(mr, i1 - i);
        const float* a_rows = a + static_cast<size_t>(i) * lda;
        size_t a_ld = lda;
        if (rows < mr) {
          std::fill(a_edge.begin(), a_edge.end(), 0.0f);
          for (int r = 0; r < rows; ++r) {
            std::memcpy(a_edge.data() + static_cast<size_t>(r) * k, a_rows + r * lda,
                        sizeof(float) * k);
          }
          a_rows = a_edge.data();
          a_ld = static_cast<size_t>(k);
        }
        if (rows == mr && width == nr) {
          kernel(a_rows, a_ld, panel, k, c + static_cast<size_t>(i) * ldc + col, ldc);
        } else {
          kernel(a_rows, a_ld, panel, k, tile.data(), static_cast<size_t>(nr));
          for (int r = 0; r < rows; ++r) {
            std::memcpy(c + static_cast<size_t>(i + r) * ldc + col,
                        tile.data() + static_cast<size_t>(r) * nr, sizeof(float) * width);
          }
        }
      }
    }
  }
}

#endif  // AFFORDFLOW_LEARNING_X86

int argmin_scalar(const float* v, int n) {
  int best = 0;
  for (int j = 1; j < n; ++j)
    if (v[j] < v[best] || (v[best] != v[best] && v[j] == v[j])) best = j;
  return best;
}

int panel_width(Level level) {
#if defined(AFFORDFLOW_LEARNING_X86)
  if (level == Level::kAvx512) return kNr512;
  if (level == Level::kAvx2) return kNr256;
#else
  (void)level;
#endif
  return 0;
}

Level detect() {
  Level best = Level::kPortable;
#if defined(AFFORDFLOW_LEARNING_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) best = Level::kAvx2;
  if (best == Level::kAvx2 && __builtin_cpu_supports("avx512f")) best = Level::kAvx512;
#endif
  return best;
}

}  // namespace

const char* level_name(Level level) {
  switch (level) {
    case Level::kPortable:
      return "portable";
    case Level::kAvx2:
      return "avx2";
    case Level::kAvx512:
      return "avx512";
  }
  return "portable";
}

bool level_supported(Level level) {
  static const Level best = detect();
  return static_cast<int>(level) <= static_cast<int>(best);
}

Level active_level() {
  static const Level level = [] {
    Level best = detect();
    if (const char* env = std::getenv("AFFORDFLOW_SIMD")) {
      const std::string want(env);
      Level asked = best;
      if (want == "portable") asked = Level::kPortable;
      if (want == "avx2") asked = Level::kAvx2;
      if (want == "avx512") asked = Level::kAvx512;
      if (static_cast<int>(asked) < static_cast<int>(best)) best = asked;
    }
    return best;
  }();
  return level;
}

PackedMatrix PackedMatrix::from_rows(const float* b, size_t ld, int k, int n, Level level) {
  PackedMatrix p;
  p.k_ = k;
  p.n_ = n;
  p.level_ = level;
  p.nr_ = panel_width(level);
  if (p.nr_ == 0) {
    p.data_.resize(static_cast<size_t>(k) * n);
    for (int r = 0; r < k; ++r) {
      std::memcpy(p.data_.data() + static_cast<size_t>(r) * n, b + r * ld, sizeof(float) * n);
    }
    return p;
  }
  const int panels = (n + p.nr_ - 1) / p.nr_;
  p.data_.assign(static_cast<size_t>(panels) * k * p.nr_, 0.0f);
  for (int q = 0; q < panels; ++q) {
    const int col = q * p.nr_;
    const int width = std::min(p.nr_, n - col);
    float* panel = p.data_.data() + static_cast<size_t>(q) * k * p.nr_;
    for (int r = 0; r < k; ++r) {
      std::memcpy(panel + static_cast<size_t>(r) * p.nr_, b + r * ld + col, sizeof(float) * width);
    }
  }
  return p;
}

PackedMatrix PackedMatrix::from_transposed(const float* bt, size_t ld, int k, int n, Level level) {
  PackedMatrix p;
  p.k_ = k;
  p.n_ = n;
  p.level_ = level;
  p.nr_ = panel_width(level);
  if (p.nr_ == 0) {
    p.data_.resize(static_cast<size_t>(k) * n);
    for (int j = 0; j < n; ++j)
      for (int r = 0; r < k; ++r) p.data_[static_cast<size_t>(r) * n + j] = bt[j * ld + r];
    return p;
  }
  const int panels = (n + p.nr_ - 1) / p.nr_;
  p.data_.assign(static_cast<size_t>(panels) * k * p.nr_, 0.0f);
  for (int j = 0; j < n; ++j) {
    float* panel = p.data_.data() + static_cast<size_t>(j / p.nr_) * k * p.nr_ + j % p.nr_;
    const float* row = bt + j * ld;
    for (int r = 0; r < k; ++r) panel[static_cast<size_t>(r) * p.nr_] = row[r];
  }
  return p;
}

void matmul(const float* a, size_t lda, int m, const PackedMatrix& b, float* c, size_t ldc) {
  if (m <= 0 || b.n_ <= 0) return;
  if (b.k_ == 0) {
    for (int i = 0; i < m; ++i) std::fill(c + i * ldc, c + i * ldc + b.n_, 0.0f);
    return;
  }
#if defined(AFFORDFLOW_LEARNING_X86)
  if (b.level_ == Level::kAvx512) {
    matmul_panels(kernel_avx512, kMr512, kNr512, a, lda, m, b.data_, b.k_, b.n_, c, ldc);
    return;
  }
  if (b.level_ == Level::kAvx2) {
    matmul_panels(kernel_avx2, kMr256, kNr256, a, lda, m, b.data_, b.k_, b.n_, c, ldc);
    return;
  }
#endif
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Stride = Eigen::OuterStride<>;
  // Eigen picks its cache blocking from the product's sizes: fixed row blocks keep its summation
  // order, hence the bytes, independent of how callers slice A.
  Eigen::Map<const RowMajor> bm(b.data_.data(), b.k_, b.n_);
  for (int i0 = 0; i0 < m; i0 += kRowBlock) {
    const int rows = std::min(kRowBlock, m - i0);
    Eigen::Map<const RowMajor, 0, Stride> am(a + static_cast<size_t>(i0) * lda, rows, b.k_,
                                             Stride(static_cast<Eigen::Index>(lda)));
    Eigen::Map<RowMajor, 0, Stride> cm(c + static_cast<size_t>(i0) * ldc, rows, b.n_,
                                       Stride(static_cast<Eigen::Index>(ldc)));
    cm.noalias() = am * bm;
  }
}

int argmin(const float* v, int n, Level level) {
#if defined(AFFORDFLOW_LEARNING_X86)
  if (level == Level::kAvx512) return argmin_avx512(v, n);
#else
  (void)level;
#endif
  return argmin_scalar(v, n);
}

}  // namespace affordflow::learning::simd
