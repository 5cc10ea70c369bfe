#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>

#include "perception/cloud_ops.h"

namespace affordflow {
namespace {

PointCloud random_cloud(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
  PointCloud cloud;
  cloud.frame = "hand";
  for (size_t i = 0; i < n; ++i) {
    cloud.points.emplace_back(coord(rng), coord(rng), coord(rng));
    cloud.normals.push_back(Eigen::Vector3f(coord(rng), coord(rng), 1.0f).normalized());
    cloud.rgb.push_back(static_cast<uint32_t>(rng()) & 0xFFFFFFu);
  }
  return cloud;
}

TEST(CropBox, KeepsExactlyThePointsInsideTheBox) {
  PointCloud cloud = random_cloud(2000, 7);
  const Eigen::Vector3f min(-0.25f, -0.5f, 0.0f);
  const Eigen::Vector3f max(0.5f, 0.25f, 0.75f);
  // Points on the faces and corners (inclusive), and non-finite points (never kept).
  cloud.points[0] = min;
  cloud.points[1] = max;
  cloud.points[2] = Eigen::Vector3f(min.x(), 0.0f, max.z());
  cloud.points[3] = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.5f);
  cloud.points[4] = Eigen::Vector3f(0.0f, 0.0f, std::numeric_limits<float>::infinity());

  PointCloud expected;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    bool inside = true;
    for (int k = 0; k < 3; ++k) inside = inside && p[k] >= min[k] && p[k] <= max[k];
    if (!inside) continue;
    expected.points.push_back(p);
    expected.normals.push_back(cloud.normals[i]);
    expected.rgb.push_back(cloud.rgb[i]);
  }
  ASSERT_GT(expected.size(), 3u);

  const PointCloud out = crop_box(cloud, min, max);
  EXPECT_EQ(out.frame, "hand");
  ASSERT_EQ(out.size(), expected.size());
  ASSERT_TRUE(out.has_normals());
  ASSERT_TRUE(out.has_colors());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out.points[i], expected.points[i]) << i;
    EXPECT_EQ(out.normals[i], expected.normals[i]) << i;
    EXPECT_EQ(out.rgb[i], expected.rgb[i]) << i;
  }
  EXPECT_EQ(out.points[0], min);
  EXPECT_EQ(out.points[1], max);
}

TEST(CropBox, WithoutNormalsOrColours) {
  PointCloud cloud;
  cloud.points = {{0.0f, 0.0f, 0.0f}, {2.0f, 0.0f, 0.0f}};
  const PointCloud out =
      crop_box(cloud, Eigen::Vector3f::Constant(-1.0f), Eigen::Vector3f::Constant(1.0f));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out.normals.empty());
  EXPECT_TRUE(out.rgb.empty());
}

TEST(ScaleCloud, ScalesPointsOnly) {
  const PointCloud cloud = random_cloud(100, 3);
  const PointCloud out = scale_cloud(cloud, 2.5f);
  EXPECT_EQ(out.frame, cloud.frame);
  ASSERT_EQ(out.size(), cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(out.points[i], cloud.points[i] * 2.5f) << i;
    EXPECT_EQ(out.normals[i], cloud.normals[i]) << i;
    EXPECT_EQ(out.rgb[i], cloud.rgb[i]) << i;
  }
}

TEST(CloudStats, BoundsAndCentroid) {
  PointCloud cloud;
  cloud.points = {{0.0f, 0.0f, 0.0f}, {1.0f, 2.0f, 3.0f}, {-1.0f, 4.0f, 0.0f}};
  const CloudStats s = cloud_stats(cloud);
  EXPECT_EQ(s.points, 3u);
  EXPECT_EQ(s.min, Eigen::Vector3f(-1.0f, 0.0f, 0.0f));
  EXPECT_EQ(s.max, Eigen::Vector3f(1.0f, 4.0f, 3.0f));
  EXPECT_TRUE(s.centroid.isApprox(Eigen::Vector3f(0.0f, 2.0f, 1.0f), 1e-6f))
      << s.centroid.transpose();
}

TEST(CloudStats, EmptyCloudIsAllZeros) {
  const CloudStats s = cloud_stats(PointCloud());
  EXPECT_EQ(s.points, 0u);
  EXPECT_EQ(s.min, Eigen::Vector3f::Zero());
  EXPECT_EQ(s.max, Eigen::Vector3f::Zero());
  EXPECT_EQ(s.centroid, Eigen::Vector3f::Zero());
}

TEST(CloudStats, MatchesABruteForceLoop) {
  const PointCloud cloud = random_cloud(500, 11);
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) {
    for (int k = 0; k < 3; ++k) {
      min[k] = std::min(min[k], p[k]);
      max[k] = std::max(max[k], p[k]);
    }
    sum += p.cast<double>();
  }
  const CloudStats s = cloud_stats(cloud);
  EXPECT_EQ(s.points, cloud.size());
  EXPECT_EQ(s.min, min);
  EXPECT_EQ(s.max, max);
  EXPECT_TRUE(s.centroid.isApprox((sum / 500.0).cast<float>(), 1e-5f));
}

}  // namespace
}  // namespace affordflow
