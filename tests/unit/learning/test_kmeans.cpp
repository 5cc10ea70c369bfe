#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <set>
#include <vector>

#include "learning/kmeans.h"
#include "learning/random.h"

namespace affordflow::learning {
namespace {

/// n points around each centre (Gaussian, std `spread`), with their true cluster.
Eigen::MatrixXd blobs(const std::vector<Eigen::Vector2d>& centres, int n, double spread,
                      std::vector<int>& truth, uint64_t seed = 7) {
  Rng rng(seed);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(centres.size()) * n, 2);
  truth.clear();
  Eigen::Index r = 0;
  for (size_t c = 0; c < centres.size(); ++c) {
    for (int i = 0; i < n; ++i) {
      x(r, 0) = centres[c].x() + spread * standard_normal(rng);
      x(r, 1) = centres[c].y() + spread * standard_normal(rng);
      truth.push_back(static_cast<int>(c));
      ++r;
    }
  }
  return x;
}

TEST(KMeans, RecoversKnownClusters) {
  std::vector<int> truth;
  const std::vector<Eigen::Vector2d> centres = {{0, 0}, {10, 0}, {0, 10}};
  const Eigen::MatrixXd x = blobs(centres, 50, 0.5, truth);
  Rng rng(1);
  const KMeansResult r = kmeans(x, 3, KMeansOptions{}, rng);
  ASSERT_EQ(r.labels.size(), truth.size());
  // Each true cluster maps to one found cluster, and the found centroids sit on the centres.
  std::set<int> used;
  for (int c = 0; c < 3; ++c) {
    const int found = r.labels[static_cast<size_t>(c) * 50];
    used.insert(found);
    for (int i = 0; i < 50; ++i) EXPECT_EQ(r.labels[static_cast<size_t>(c) * 50 + i], found);
    EXPECT_NEAR((r.centroids.row(found).transpose() - centres[c]).norm(), 0.0, 0.3);
  }
  EXPECT_EQ(used.size(), 3u);
}

TEST(KMeans, SameSeedSameResult) {
  std::vector<int> truth;
  const Eigen::MatrixXd x = blobs({{0, 0}, {3, 0}, {0, 3}, {3, 3}}, 20, 1.0, truth);
  Rng a(42);
  Rng b(42);
  const KMeansResult ra = kmeans(x, 4, KMeansOptions{}, a);
  const KMeansResult rb = kmeans(x, 4, KMeansOptions{}, b);
  EXPECT_EQ(ra.labels, rb.labels);
  EXPECT_EQ(ra.centroids, rb.centroids);
  EXPECT_EQ(ra.inertia, rb.inertia);
}

TEST(KMeans, IdenticalSamplesAndBadK) {
  const Eigen::MatrixXd same = Eigen::MatrixXd::Ones(5, 3);
  Rng rng(3);
  const KMeansResult r = kmeans(same, 2, KMeansOptions{}, rng);
  for (int l : r.labels) EXPECT_TRUE(l == 0 || l == 1);
  EXPECT_NEAR(r.inertia, 0.0, 1e-12);
  EXPECT_THROW(kmeans(same, 6, KMeansOptions{}, rng), std::invalid_argument);
  EXPECT_THROW(kmeans(same, 0, KMeansOptions{}, rng), std::invalid_argument);
}

TEST(DaviesBouldin, HandComputedTwoClusters) {
  // A = {(0,0), (2,0)}: centroid (1,0), scatter 1; B = {(10,0), (12,0)}: centroid (11,0),
  // scatter 1; separation 10. DB = mean of (1 + 1) / 10 for both = 0.2.
  Eigen::MatrixXd x(4, 2);
  x << 0, 0, 2, 0, 10, 0, 12, 0;
  Eigen::MatrixXd c(2, 2);
  c << 1, 0, 11, 0;
  EXPECT_DOUBLE_EQ(davies_bouldin(x, {0, 0, 1, 1}, c), 0.2);
}

TEST(DaviesBouldin, HandComputedThreeClusters) {
  // Scatters 1, 2, 0 (a single member); centroids at 0, 10, 30 on a line.
  // R01 = 3/10, R02 = 1/30, R12 = 2/20: max per cluster 0.3, 0.3, 0.1 -> DB = 0.7 / 3.
  Eigen::MatrixXd x(5, 1);
  x << -1, 1, 8, 12, 30;
  Eigen::MatrixXd c(3, 1);
  c << 0, 10, 30;
  EXPECT_NEAR(davies_bouldin(x, {0, 0, 1, 1, 2}, c), 0.7 / 3.0, 1e-12);
}

TEST(DaviesBouldin, DegenerateCases) {
  Eigen::MatrixXd x(2, 1);
  x << 0, 1;
  Eigen::MatrixXd one(1, 1);
  one << 0.5;
  EXPECT_TRUE(std::isinf(davies_bouldin(x, {0, 0}, one)));
  Eigen::MatrixXd same(2, 1);
  same << 0.5, 0.5;
  EXPECT_TRUE(std::isinf(davies_bouldin(x, {0, 1}, same)));
}

TEST(DaviesBouldin, PrefersTheTrueNumberOfClusters) {
  std::vector<int> truth;
  const Eigen::MatrixXd x = blobs({{0, 0}, {10, 0}, {0, 10}}, 40, 0.7, truth);
  Rng rng(5);
  const KSweepResult sweep = kmeans_sweep(x, 2, 8, KMeansOptions{}, rng);
  ASSERT_EQ(sweep.entries.size(), 7u);
  EXPECT_EQ(sweep.entries.front().k, 2);
  EXPECT_EQ(sweep.best_entry().k, 3);
}

TEST(ClusterBalance, HandComputed) {
  EXPECT_DOUBLE_EQ(cluster_balance({0, 0, 1, 1}, 2), 0.0);
  // h = [3, 1] / 3 = [1, 1/3]; mean 2/3; sample std = sqrt(2 (1/3)^2 / 1) = sqrt(2) / 3.
  EXPECT_NEAR(cluster_balance({0, 0, 0, 1}, 2), std::sqrt(2.0) / 3.0, 1e-12);
  // An empty cluster: h = [2, 0, 2] / 2 = [1, 0, 1]; mean 2/3; ss = 2/9 + 4/9; std = sqrt(1/3).
  EXPECT_NEAR(cluster_balance({0, 2, 0, 2}, 3), std::sqrt(1.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(cluster_quality(0.5, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(cluster_quality(0.5, 0.25, 1.0), 0.75);
}

}  // namespace
}  // namespace affordflow::learning
