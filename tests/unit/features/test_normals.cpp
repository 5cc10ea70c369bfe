// Normal estimation: planes and spheres with known normals, orientation to the viewpoint,
// non-finite and degenerate input, the eigen solver against Eigen's.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "feature_test_util.h"
#include "features/normals.h"

namespace affordflow {
namespace {

PointCloud plane_at_z(float z, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  PointCloud c;
  c.frame = "hand";
  for (size_t i = 0; i < n; ++i) c.points.emplace_back(u(rng), u(rng), z);
  return c;
}

struct Setting {
  const char* name;
  NormalOptions options;
};

std::vector<Setting> settings() {
  std::vector<Setting> s;
  for (NeighbourBackend b : {NeighbourBackend::kGrid, NeighbourBackend::kKdTree}) {
    NormalOptions knn;
    knn.backend = b;
    s.push_back({b == NeighbourBackend::kGrid ? "grid knn" : "kdtree knn", knn});
    NormalOptions radius = knn;
    radius.neighbours.kind = NeighbourQuery::Kind::kRadius;
    radius.neighbours.radius = 0.02f;
    s.push_back({b == NeighbourBackend::kGrid ? "grid radius" : "kdtree radius", radius});
  }
  return s;
}

TEST(Normals, PlaneNormalsPointToTheViewpointSide) {
  const PointCloud plane = plane_at_z(0.1f, 2000, 1);
  for (const Setting& s : settings()) {
    SCOPED_TRACE(s.name);
    // The viewpoint (the hand origin) is below the plane: every normal is -Z.
    NormalEstimate e = estimate_cloud_normals(plane, s.options);
    ASSERT_EQ(e.cloud.size(), plane.size());
    ASSERT_TRUE(e.cloud.has_normals());
    EXPECT_EQ(e.degenerate, 0u);
    for (const Eigen::Vector3f& n : e.cloud.normals) {
      EXPECT_NEAR(n.z(), -1.0f, 1e-5f);
      EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
    }
    // Above the plane: +Z.
    NormalOptions above = s.options;
    above.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
    e = estimate_cloud_normals(plane, above);
    for (const Eigen::Vector3f& n : e.cloud.normals) EXPECT_NEAR(n.z(), 1.0f, 1e-5f);
  }
}

TEST(Normals, SphereNormalsAreRadialTowardsTheCentre) {
  std::mt19937 rng(2);
  std::normal_distribution<float> g;
  PointCloud sphere;
  const Eigen::Vector3f centre(0.05f, -0.1f, 0.02f);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3f d = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    sphere.points.push_back(centre + 0.05f * d);
  }
  for (const Setting& s : settings()) {
    SCOPED_TRACE(s.name);
    NormalOptions o = s.options;
    o.viewpoint = centre;
    const NormalEstimate e = estimate_cloud_normals(sphere, o);
    ASSERT_EQ(e.cloud.size(), sphere.size());
    double worst = 1.0;
    for (size_t i = 0; i < e.cloud.size(); ++i) {
      const Eigen::Vector3f inward = (centre - e.cloud.points[i]).normalized();
      worst = std::min(worst, static_cast<double>(e.cloud.normals[i].dot(inward)));
    }
    EXPECT_GT(worst, 0.98);  // within ~11 deg (the sphere's curvature over the neighbourhood)
  }
}

TEST(Normals, BackendsGiveTheSameNormals) {
  const PointCloud tool = test::tool_surface(5000, 3);
  for (bool radius : {false, true}) {
    NormalOptions grid, tree;
    tree.backend = NeighbourBackend::kKdTree;
    if (radius) {
      grid.neighbours.kind = tree.neighbours.kind = NeighbourQuery::Kind::kRadius;
      grid.neighbours.radius = tree.neighbours.radius = 0.01f;
    }
    std::vector<Eigen::Vector3f> a, b;
    estimate_normals(tool.points, grid, a);
    estimate_normals(tool.points, tree, b);
    ASSERT_EQ(a.size(), b.size());
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += a[i].dot(b[i]) > 1.0f - 1e-5f ? 0 : 1;
    EXPECT_EQ(differ, 0u) << (radius ? "radius" : "knn");
  }
}

TEST(Normals, ToolSurfaceNormalsMatchTheTruth) {
  const PointCloud tool = test::tool_surface(5000, 4);
  std::vector<Eigen::Vector3f> n;
  estimate_normals(tool.points, NormalOptions{}, n);
  size_t good = 0;
  for (size_t i = 0; i < n.size(); ++i) good += std::abs(n[i].dot(tool.normals[i])) > 0.95f;
  // Points within a neighbourhood of the head's edges (2 cm faces) see two faces; the rest must
  // be right.
  EXPECT_GT(static_cast<double>(good) / n.size(), 0.85);
}

TEST(Normals, NonFinitePointsAreDroppedAndCounted) {
  PointCloud c = plane_at_z(0.1f, 100, 5);
  c.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  c.points[50].z() = std::numeric_limits<float>::infinity();
  c.rgb.assign(c.size(), 0x123456u);
  const NormalEstimate e = estimate_cloud_normals(c, NormalOptions{});
  EXPECT_EQ(e.dropped_non_finite, 2u);
  EXPECT_EQ(e.cloud.size(), 98u);
  EXPECT_TRUE(e.cloud.has_colors());
  for (const Eigen::Vector3f& n : e.cloud.normals) EXPECT_TRUE(n.allFinite());

  PointCloud all_nan = c;
  for (auto& p : all_nan.points) p.y() = std::numeric_limits<float>::quiet_NaN();
  const NormalEstimate none = estimate_cloud_normals(all_nan, NormalOptions{});
  EXPECT_TRUE(none.cloud.empty());
  EXPECT_EQ(none.dropped_non_finite, 100u);
}

TEST(Normals, DegenerateNeighbourhoodsPointAtTheViewpoint) {
  NormalOptions o;
  o.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 0.0f);
  // One point, two points, coincident points: no plane.
  for (const std::vector<Eigen::Vector3f>& pts :
       {std::vector<Eigen::Vector3f>{{0.1f, -0.2f, 0.0f}},
        std::vector<Eigen::Vector3f>{{0.1f, -0.2f, 0.0f}, {0.1f, -0.21f, 0.0f}},
        std::vector<Eigen::Vector3f>(10, Eigen::Vector3f(0.0f, -0.1f, 0.0f))}) {
    std::vector<Eigen::Vector3f> n;
    EXPECT_EQ(estimate_normals(pts, o, n), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_TRUE(n[i].allFinite());
      EXPECT_NEAR(n[i].dot((o.viewpoint - pts[i]).normalized()), 1.0f, 1e-6f);
    }
  }
  // A point at the viewpoint itself gets +Z.
  std::vector<Eigen::Vector3f> n;
  estimate_normals({Eigen::Vector3f::Zero()}, o, n);
  EXPECT_EQ(n[0], Eigen::Vector3f::UnitZ());
  // An isolated point in radius mode.
  NormalOptions r = o;
  r.neighbours.kind = NeighbourQuery::Kind::kRadius;
  r.neighbours.radius = 0.01f;
  PointCloud c = plane_at_z(0.1f, 5000, 6);  // ~39 neighbours within 1 cm
  c.points.emplace_back(1.0f, 1.0f, 1.0f);
  const NormalEstimate e = estimate_cloud_normals(c, r);
  EXPECT_EQ(e.degenerate, 1u);
  EXPECT_NEAR(e.cloud.normals.back().dot(-Eigen::Vector3f(1, 1, 1).normalized()), 1.0f, 1e-6f);
}

TEST(Normals, CollinearNeighbourhoodGivesAPerpendicularUnitNormal) {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 30; ++i) line.emplace_back(0.01f * i, -0.1f, 0.05f);
  std::vector<Eigen::Vector3f> n;
  estimate_normals(line, NormalOptions{}, n);
  for (const Eigen::Vector3f& v : n) {
    EXPECT_NEAR(v.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(v.x(), 0.0f, 1e-5f);
  }
}

TEST(SmallestEigenvector, MatchesEigen) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 2000; ++t) {
    Eigen::Matrix3d a;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a(i, j) = u(rng);
    // Covariance-like: A A^T with one small direction, scaled like a tool neighbourhood.
    Eigen::Matrix3d c = a * a.transpose();
    const double scale = std::pow(10.0, -2.0 - 4.0 * (u(rng) + 1.0) / 2.0);
    c *= scale;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ref(c);
    const Eigen::Vector3d want = ref.eigenvectors().col(0);
    const Eigen::Vector3d values = ref.eigenvalues();
    if (values(1) - values(0) < 1e-3 * values(2)) continue;  // ill-posed direction
    Eigen::Vector3d got;
    ASSERT_TRUE(smallest_eigenvector(c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2), &got));
    EXPECT_GT(std::abs(got.dot(want)), 1.0 - 1e-6) << c;
  }
  Eigen::Vector3d v;
  EXPECT_FALSE(smallest_eigenvector(0, 0, 0, 0, 0, 0, &v));
  EXPECT_FALSE(smallest_eigenvector(2, 0, 0, 2, 0, 2, &v));  // isotropic
  EXPECT_FALSE(smallest_eigenvector(std::nan(""), 0, 0, 1, 0, 1, &v));
}

}  // namespace
}  // namespace affordflow
