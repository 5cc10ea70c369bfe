#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "learning/simd_matmul.h"

namespace affordflow::learning {
namespace {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class SimdMatmul : public ::testing::TestWithParam<simd::Level> {};

TEST_P(SimdMatmul, MatchesDoublePrecisionProductOnAwkwardSizes) {
  const simd::Level level = GetParam();
  if (!simd::level_supported(level)) GTEST_SKIP() << simd::level_name(level) << " not on this CPU";
  for (const auto& [m, k, n] : std::vector<std::tuple<int, int, int>>{
           {1, 1, 1}, {5, 3, 7}, {37, 13, 45}, {130, 296, 33}, {241, 64, 300}}) {
    const RowMatrixXf a = RowMatrixXf::Random(m, k);
    const RowMatrixXf b = RowMatrixXf::Random(k, n);
    const Eigen::MatrixXd expected = a.cast<double>() * b.cast<double>();
    for (bool transposed : {false, true}) {
      const RowMatrixXf bt = b.transpose();
      const simd::PackedMatrix packed =
          transposed ? simd::PackedMatrix::from_transposed(bt.data(), k, k, n, level)
                     : simd::PackedMatrix::from_rows(b.data(), n, k, n, level);
      EXPECT_EQ(packed.rows(), k);
      EXPECT_EQ(packed.cols(), n);
      // C with a leading dimension larger than n: padding columns must stay untouched.
      RowMatrixXf c = RowMatrixXf::Constant(m, n + 3, 7.0f);
      simd::matmul(a.data(), k, m, packed, c.data(), n + 3);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) {
          ASSERT_NEAR(c(i, j), expected(i, j), 1e-4 * (1.0 + k)) << m << "x" << k << "x" << n;
        }
        for (int j = n; j < n + 3; ++j) ASSERT_EQ(c(i, j), 7.0f);
      }
    }
  }
}

TEST_P(SimdMatmul, EmptyInnerDimensionGivesZeros) {
  const simd::Level level = GetParam();
  if (!simd::level_supported(level)) GTEST_SKIP();
  std::vector<float> none;
  const auto packed = simd::PackedMatrix::from_rows(none.data(), 4, 0, 4, level);
  std::vector<float> c(8, 3.0f);
  simd::matmul(none.data(), 0, 2, packed, c.data(), 4);
  for (float v : c) EXPECT_EQ(v, 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Levels, SimdMatmul,
                         ::testing::Values(simd::Level::kPortable, simd::Level::kAvx2,
                                           simd::Level::kAvx512),
                         [](const auto& p) { return std::string(simd::level_name(p.param)); });

TEST(Simd, ActiveLevelIsSupported) {
  EXPECT_TRUE(simd::level_supported(simd::active_level()));
  EXPECT_TRUE(simd::level_supported(simd::Level::kPortable));
}

}  // namespace
}  // namespace affordflow::learning

namespace affordflow::learning {
namespace {

TEST(Simd, ArgminAtEveryLevelIsTheFirstSmallest) {
  for (simd::Level level : {simd::Level::kPortable, simd::Level::kAvx2, simd::Level::kAvx512}) {
    if (!simd::level_supported(level)) continue;
    for (int n : {1, 5, 16, 17, 33, 300}) {
      std::vector<float> v(n);
      for (int j = 0; j < n; ++j) v[j] = static_cast<float>((j * 37) % 11) + 0.5f;
      int expected = 0;
      for (int j = 1; j < n; ++j)
        if (v[j] < v[expected]) expected = j;
      EXPECT_EQ(simd::argmin(v.data(), n, level), expected) << simd::level_name(level) << " " << n;
      v[n - 1] = -1.0f;
      EXPECT_EQ(simd::argmin(v.data(), n, level), n - 1);
      if (n > 2) {
        v[1] = -1.0f;  // tie: the first wins
        EXPECT_EQ(simd::argmin(v.data(), n, level), 1);
      }
    }
  }
}

}  // namespace
}  // namespace affordflow::learning

namespace affordflow::learning {
namespace {

TEST(Simd, SlicesAtRowBlockMultiplesGiveTheSameBytes) {
  const int m = 3 * simd::kRowBlock + 17;
  const RowMatrixXf a = RowMatrixXf::Random(m, 150);
  const RowMatrixXf b = RowMatrixXf::Random(150, 70);
  for (simd::Level level : {simd::Level::kPortable, simd::Level::kAvx2, simd::Level::kAvx512}) {
    if (!simd::level_supported(level)) continue;
    const auto packed = simd::PackedMatrix::from_rows(b.data(), 70, 150, 70, level);
    RowMatrixXf whole(m, 70);
    simd::matmul(a.data(), 150, m, packed, whole.data(), 70);
    RowMatrixXf sliced(m, 70);
    const int cut = 2 * simd::kRowBlock;
    simd::matmul(a.data(), 150, cut, packed, sliced.data(), 70);
    simd::matmul(a.data() + cut * 150, 150, m - cut, packed, sliced.data() + cut * 70, 70);
    EXPECT_EQ(whole, sliced) << simd::level_name(level);
  }
}

}  // namespace
}  // namespace affordflow::learning
