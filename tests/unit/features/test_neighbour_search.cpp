// The neighbour search against brute force, for both backends.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "feature_test_util.h"
#include "features/neighbour_search.h"

namespace affordflow {
namespace {

struct Case {
  std::string name;
  std::vector<Eigen::Vector3f> points;
};

std::vector<Case> clouds() {
  std::vector<Case> cases;
  cases.push_back({"uniform_volume", test::random_cloud(3000, 1, false).points});
  cases.push_back({"tool_surface", test::tool_surface(5000, 2).points});
  {
    // A plane (one flat axis) and a far outlier that stretches the grid.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 0.2f);
    Case c{"plane_with_outlier", {}};
    for (int i = 0; i < 2000; ++i) c.points.emplace_back(u(rng), u(rng), 0.05f);
    c.points.emplace_back(5.0f, -3.0f, 2.0f);
    cases.push_back(c);
  }
  {
    // Duplicated points (ties) and two distant clusters.
    Case c{"duplicates_and_clusters", {}};
    const auto base = test::random_cloud(400, 4, false).points;
    for (const auto& p : base) {
      c.points.push_back(p);
      c.points.push_back(p);
      c.points.push_back(p + Eigen::Vector3f(1.0f, 0.0f, 0.0f));
    }
    cases.push_back(c);
  }
  cases.push_back({"line", {}});
  for (int i = 0; i < 500; ++i) cases.back().points.emplace_back(0.001f * i, 0.0f, 0.0f);
  return cases;
}

class NeighbourSearch : public ::testing::TestWithParam<NeighbourBackend> {};

TEST_P(NeighbourSearch, NearestEqualBruteForce) {
  for (const Case& c : clouds()) {
    for (int k : {1, 7, 20, 45}) {
      SCOPED_TRACE(c.name + " k=" + std::to_string(k));
      NeighbourQuery q;
      q.k = k;
      std::vector<int> visits(c.points.size(), 0);
      size_t mismatches = 0;
      for_each_neighbourhood(c.points, q, GetParam(), [&](const Neighbourhood& n) {
        const uint32_t i = n.point;
        const uint32_t* nb = n.index;
        const size_t count = n.size;
        ++visits[i];
        ASSERT_EQ(count, static_cast<size_t>(k));
        std::vector<float> got;
        bool self = false;
        for (size_t j = 0; j < count; ++j) {
          const Eigen::Vector3f d = c.points[nb[j]] - c.points[i];
          got.push_back(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
          self = self || nb[j] == i;
          // The coordinates handed over are the neighbours' own.
          if (Eigen::Vector3f(n.x[j], n.y[j], n.z[j]) != c.points[nb[j]]) ++mismatches;
        }
        std::sort(got.begin(), got.end());
        const std::vector<float> all = test::sorted_distances(c.points, i, count);
        // Ties at distance 0 may exclude the point itself.
        if (!self && got.back() > 0.0f) ++mismatches;
        for (size_t j = 0; j < count; ++j)
          if (got[j] != all[j]) ++mismatches;
      });
      EXPECT_EQ(mismatches, 0u);
      EXPECT_TRUE(std::all_of(visits.begin(), visits.end(), [](int v) { return v == 1; }));
    }
  }
}

TEST_P(NeighbourSearch, RadiusEqualsBruteForce) {
  for (const Case& c : clouds()) {
    for (float radius : {0.004f, 0.02f}) {
      SCOPED_TRACE(c.name + " r=" + std::to_string(radius));
      NeighbourQuery q;
      q.kind = NeighbourQuery::Kind::kRadius;
      q.radius = radius;
      size_t mismatches = 0, visited = 0;
      for_each_neighbourhood(c.points, q, GetParam(), [&](const Neighbourhood& n) {
        const uint32_t i = n.point;
        ++visited;
        std::vector<uint32_t> got(n.index, n.index + n.size), want;
        for (size_t j = 0; j < n.size; ++j)
          if (Eigen::Vector3f(n.x[j], n.y[j], n.z[j]) != c.points[n.index[j]]) ++mismatches;
        for (size_t j = 0; j < c.points.size(); ++j) {
          const Eigen::Vector3f d = c.points[j] - c.points[i];
          if (d.x() * d.x() + d.y() * d.y() + d.z() * d.z() <= radius * radius)
            want.push_back(static_cast<uint32_t>(j));
        }
        std::sort(got.begin(), got.end());
        if (got != want) ++mismatches;
      });
      EXPECT_EQ(visited, c.points.size());
      EXPECT_EQ(mismatches, 0u);
    }
  }
}

TEST_P(NeighbourSearch, MoreNeighboursThanPointsGivesTheWholeCloud) {
  const std::vector<Eigen::Vector3f> points = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  NeighbourQuery q;
  q.k = 20;
  size_t visits = 0;
  for_each_neighbourhood(points, q, GetParam(), [&](const Neighbourhood& n) {
    ++visits;
    EXPECT_EQ(n.size, 3u);
    for (size_t j = 0; j < n.size; ++j) EXPECT_EQ(n.x[j], points[n.index[j]].x());
  });
  EXPECT_EQ(visits, 3u);
  for_each_neighbourhood({}, q, GetParam(), [&](const Neighbourhood&) {
    ADD_FAILURE() << "an empty cloud has no neighbourhoods";
  });
}

INSTANTIATE_TEST_SUITE_P(Backends, NeighbourSearch,
                         ::testing::Values(NeighbourBackend::kGrid, NeighbourBackend::kKdTree),
                         [](const ::testing::TestParamInfo<NeighbourBackend>& p) {
                           return p.param == NeighbourBackend::kGrid ? "grid" : "kdtree";
                         });

TEST(NeighbourBackendName, Parses) {
  NeighbourBackend b;
  EXPECT_TRUE(parse_neighbour_backend("grid", &b));
  EXPECT_EQ(b, NeighbourBackend::kGrid);
  EXPECT_TRUE(parse_neighbour_backend("kdtree", &b));
  EXPECT_EQ(b, NeighbourBackend::kKdTree);
  EXPECT_FALSE(parse_neighbour_backend("octree", &b));
}

}  // namespace
}  // namespace affordflow
