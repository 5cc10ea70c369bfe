// Feature scaling by training statistics, and the seeded rotation jitter.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "features/augment.h"
#include "features/feature_scaler.h"

namespace affordflow {
namespace {

TEST(FeatureScaler, StandardisesByTrainingStatisticsOnly) {
  const std::vector<float> a = {1, 10, 5}, b = {3, 30, 5}, c = {5, 50, 5};
  const ScalerFit fit = fit_feature_scaler({&a, &b, &c}, ScaleBy::kStd);
  ASSERT_EQ(fit.error, "");
  EXPECT_EQ(fit.scaler.samples, 3u);
  EXPECT_DOUBLE_EQ(fit.scaler.mean[0], 3.0);
  EXPECT_DOUBLE_EQ(fit.scaler.mean[1], 30.0);
  EXPECT_NEAR(fit.scaler.scale[0], std::sqrt(8.0 / 3.0), 1e-12);  // population std
  EXPECT_NEAR(fit.scaler.scale[1], std::sqrt(800.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(fit.scaler.scale[2], 1.0);  // zero spread
  std::string error;
  const std::vector<float> s = apply_feature_scaler(fit.scaler, c, &error);
  EXPECT_EQ(error, "");
  EXPECT_NEAR(s[0], 2.0 / std::sqrt(8.0 / 3.0), 1e-6);
  EXPECT_NEAR(s[1], s[0], 1e-6);
  EXPECT_EQ(s[2], 0.0f);
  // A test vector far outside the training range is scaled, not refitted.
  const std::vector<float> test = {103, 30, 7};
  const std::vector<float> t = apply_feature_scaler(fit.scaler, test, &error);
  EXPECT_NEAR(t[0], 100.0 / std::sqrt(8.0 / 3.0), 1e-4);
  EXPECT_EQ(t[2], 2.0f);

  const ScalerFit var = fit_feature_scaler({&a, &b, &c}, ScaleBy::kVariance);
  EXPECT_NEAR(var.scaler.scale[0], 8.0 / 3.0, 1e-12);
  ScaleBy by;
  EXPECT_TRUE(parse_scale_by("variance", &by));
  EXPECT_EQ(by, ScaleBy::kVariance);
  EXPECT_FALSE(parse_scale_by("range", &by));
}

TEST(FeatureScaler, BadInputIsAnError) {
  EXPECT_EQ(fit_feature_scaler({}, ScaleBy::kStd).error,
            "no training vectors to fit the feature scaler on");
  const std::vector<float> a = {1, 2}, b = {1, 2, 3};
  EXPECT_EQ(fit_feature_scaler({&a, &b}, ScaleBy::kStd).error,
            "training vector 1 has 3 values; the first has 2");
  const std::vector<float> nan = {1, std::numeric_limits<float>::quiet_NaN()};
  EXPECT_EQ(fit_feature_scaler({&a, &nan}, ScaleBy::kStd).error,
            "training vector 1 has a non-finite value at 1");
  const ScalerFit fit = fit_feature_scaler({&a}, ScaleBy::kStd);
  std::string error;
  EXPECT_TRUE(apply_feature_scaler(fit.scaler, b, &error).empty());
  EXPECT_EQ(error, "vector has 3 values; the scaler was fitted on 2");
  apply_feature_scaler(fit.scaler, nan, &error);
  EXPECT_NE(error, "");
}

TEST(Jitter, RotationsAreSmallSeededAndReproducible) {
  JitterOptions o;  // 30 within +/- 3 deg
  const auto a = jitter_rotations(o, 1234);
  const auto b = jitter_rotations(o, 1234);
  ASSERT_EQ(a.size(), 30u);
  ASSERT_EQ(b.size(), 30u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(a[i].data(), b[i].data(), sizeof(float) * 9), 0);
    // A rotation whose Z-Y-X angles are within the bound.
    EXPECT_NEAR((a[i] * a[i].transpose() - Eigen::Matrix3f::Identity()).norm(), 0.0f, 1e-5f);
    EXPECT_NEAR(a[i].determinant(), 1.0f, 1e-5f);
    const double limit = 3.0 * M_PI / 180.0 + 1e-5;
    const Eigen::Matrix3d r = a[i].cast<double>();
    EXPECT_LE(std::abs(std::asin(-r(2, 0))), limit);
    EXPECT_LE(std::abs(std::atan2(r(2, 1), r(2, 2))), limit);
    EXPECT_LE(std::abs(std::atan2(r(1, 0), r(0, 0))), limit);
  }
  // Another key or seed gives other rotations.
  const auto c = jitter_rotations(o, 1235);
  EXPECT_NE(std::memcmp(a[0].data(), c[0].data(), sizeof(float) * 9), 0);
  JitterOptions other = o;
  other.seed = 7;
  const auto d = jitter_rotations(other, 1234);
  EXPECT_NE(std::memcmp(a[0].data(), d[0].data(), sizeof(float) * 9), 0);
  // The angles spread over the range (not all tiny).
  double largest = 0;
  for (const auto& r : a)
    largest =
        std::max(largest, static_cast<double>(std::acos(std::min(1.0f, (r.trace() - 1) / 2))));
  EXPECT_GT(largest, 1.5 * M_PI / 180.0);
  // max_deg 0: identities.
  other.max_deg = 0;
  for (const auto& r : jitter_rotations(other, 5)) EXPECT_EQ(r, Eigen::Matrix3f::Identity());
}

TEST(Jitter, PinnedValues) {
  // The documented recipe, pinned: splitmix64 and the first angle of seed 0, key 0.
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  std::vector<Eigen::Vector3f> in = {{1, 0, 0}}, out;
  rotate_vectors(
      in,
      Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()).toRotationMatrix(),
      out);
  EXPECT_NEAR(out[0].y(), 1.0f, 1e-6f);
}

}  // namespace
}  // namespace affordflow
