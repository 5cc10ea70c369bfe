#include "perception/cloud_filters.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "perception/kdtree.h"

namespace affordflow {

PointCloud select_points(const PointCloud& cloud, const std::vector<bool>& keep) {
  PointCloud out;
  out.frame = cloud.frame;
  const bool normals = cloud.has_normals();
  const bool colors = cloud.has_colors();
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    if (!keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    if (normals) out.normals.push_back(cloud.normals[i]);
    if (colors) out.rgb.push_back(cloud.rgb[i]);
  }
  return out;
}

PointCloud transform_cloud(const PointCloud& cloud, const Eigen::Isometry3d& t,
                           const std::string& frame) {
  PointCloud out;
  out.frame = frame;
  const Eigen::Matrix3f r = t.linear().cast<float>();
  const Eigen::Vector3f p = t.translation().cast<float>();
  out.points.reserve(cloud.points.size());
  for (const auto& q : cloud.points) out.points.push_back(r * q + p);
  if (cloud.has_normals())
    for (const auto& n : cloud.normals) out.normals.push_back(r * n);
  out.rgb = cloud.rgb;
  return out;
}

PointCloud remove_sphere(const PointCloud& cloud, const Eigen::Vector3f& center, float radius) {
  if (radius <= 0) return cloud;
  std::vector<bool> keep(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    keep[i] = (cloud.points[i] - center).squaredNorm() > radius * radius;
  return select_points(cloud, keep);
}

PointCloud statistical_outlier_removal(const PointCloud& cloud, int k, double std_mul) {
  const size_t n = cloud.size();
  if (n < 2 || k < 1) return cloud;
  const KdTree tree(cloud.points);
  const size_t kk = std::min<size_t>(static_cast<size_t>(k) + 1, n);
  std::vector<uint32_t> idx(kk);
  std::vector<float> d2(kk);
  std::vector<double> mean_dist(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t found = tree.knn(cloud.points[i], kk, idx.data(), d2.data());
    double s = 0;
    for (size_t j = 1; j < found; ++j) s += std::sqrt(static_cast<double>(d2[j]));  // skip self
    mean_dist[i] = found > 1 ? s / static_cast<double>(found - 1) : 0.0;
  }
  const double mean = std::accumulate(mean_dist.begin(), mean_dist.end(), 0.0) / n;
  double var = 0;
  for (double d : mean_dist) var += (d - mean) * (d - mean);
  const double limit = mean + std_mul * std::sqrt(var / static_cast<double>(n - 1));
  std::vector<bool> keep(n);
  for (size_t i = 0; i < n; ++i) keep[i] = mean_dist[i] <= limit;
  return select_points(cloud, keep);
}

PointCloud radius_outlier_removal(const PointCloud& cloud, float radius, int min_neighbors) {
  if (cloud.empty()) return cloud;
  const KdTree tree(cloud.points);
  std::vector<bool> keep(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    keep[i] = tree.radius_count(cloud.points[i], radius) >= static_cast<size_t>(min_neighbors) + 1;
  return select_points(cloud, keep);
}

PointCloud voxel_grid(const PointCloud& cloud, float leaf) {
  PointCloud out;
  out.frame = cloud.frame;
  if (cloud.empty() || !(leaf > 0)) return leaf > 0 ? out : cloud;
  const float inv = 1.0f / leaf;
  struct Entry {
    int64_t key;
    uint32_t index;
  };
  std::vector<Entry> entries;
  entries.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    // 21 bits per axis, offset so negative coordinates map to positive integers.
    const auto cell = [&](float v) {
      return static_cast<int64_t>(std::floor(v * inv)) + (int64_t{1} << 20);
    };
    const int64_t key = (std::clamp<int64_t>(cell(p.x()), 0, (1 << 21) - 1) << 42) |
                        (std::clamp<int64_t>(cell(p.y()), 0, (1 << 21) - 1) << 21) |
                        std::clamp<int64_t>(cell(p.z()), 0, (1 << 21) - 1);
    entries.push_back({key, static_cast<uint32_t>(i)});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });
  const bool normals = cloud.has_normals();
  const bool colors = cloud.has_colors();
  for (size_t s = 0; s < entries.size();) {
    size_t e = s;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3f nsum = Eigen::Vector3f::Zero();
    while (e < entries.size() && entries[e].key == entries[s].key) {
      sum += cloud.points[entries[e].index].cast<double>();
      if (normals) nsum += cloud.normals[entries[e].index];
      ++e;
    }
    out.points.push_back((sum / static_cast<double>(e - s)).cast<float>());
    if (normals) {
      const float len = nsum.norm();
      out.normals.push_back(len > 1e-6f ? Eigen::Vector3f(nsum / len)
                                        : cloud.normals[entries[s].index]);
    }
    if (colors) out.rgb.push_back(cloud.rgb[entries[s].index]);
    s = e;
  }
  return out;
}

void estimate_normals(PointCloud& cloud, int k, const Eigen::Vector3f& viewpoint) {
  const size_t n = cloud.size();
  cloud.normals.assign(n, Eigen::Vector3f::UnitZ());
  if (n < 3) return;
  const KdTree tree(cloud.points);
  const size_t kk = std::min<size_t>(static_cast<size_t>(std::max(k, 3)), n);
  std::vector<uint32_t> idx(kk);
  std::vector<float> d2(kk);
  for (size_t i = 0; i < n; ++i) {
    const size_t found = tree.knn(cloud.points[i], kk, idx.data(), d2.data());
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (size_t j = 0; j < found; ++j) mean += cloud.points[idx[j]];
    mean /= static_cast<float>(found);
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    for (size_t j = 0; j < found; ++j) {
      const Eigen::Vector3f d = cloud.points[idx[j]] - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es(cov);
    Eigen::Vector3f nrm = es.eigenvectors().col(0);
    if (nrm.dot(viewpoint - cloud.points[i]) < 0) nrm = -nrm;
    cloud.normals[i] = nrm;
  }
}

namespace {
/// The indices subsample keeps: evenly strided.
std::vector<size_t> subsample_indices(size_t n, size_t max_points) {
  std::vector<size_t> out;
  out.reserve(max_points);
  const double step = static_cast<double>(n) / static_cast<double>(max_points);
  for (size_t i = 0; i < max_points; ++i)
    out.push_back(static_cast<size_t>(static_cast<double>(i) * step));
  return out;
}
}  // namespace

std::vector<Eigen::Vector3f> subsample(const std::vector<Eigen::Vector3f>& points,
                                       size_t max_points) {
  if (points.size() <= max_points || max_points == 0) return points;
  std::vector<Eigen::Vector3f> out;
  out.reserve(max_points);
  for (size_t i : subsample_indices(points.size(), max_points)) out.push_back(points[i]);
  return out;
}

PointCloud subsample(const PointCloud& cloud, size_t max_points) {
  if (cloud.size() <= max_points || max_points == 0) return cloud;
  PointCloud out;
  out.frame = cloud.frame;
  for (size_t i : subsample_indices(cloud.size(), max_points)) {
    out.points.push_back(cloud.points[i]);
    if (cloud.has_normals()) out.normals.push_back(cloud.normals[i]);
    if (cloud.has_colors()) out.rgb.push_back(cloud.rgb[i]);
  }
  return out;
}

}  // namespace affordflow
