// A 3-D k-d tree over float points (nanoflann inside; the header keeps it out of users' builds).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace affordflow {

class KdTree {
 public:
  /// Copies the points; an empty set is allowed (every query then finds nothing).
  explicit KdTree(std::vector<Eigen::Vector3f> points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector3f>& points() const { return points_; }

  /// Nearest point: false when the tree is empty.
  bool nearest(const Eigen::Vector3f& q, uint32_t& index, float& dist_sq) const;
  /// Up to k nearest points, closest first (indices and squared distances).
  size_t knn(const Eigen::Vector3f& q, size_t k, uint32_t* indices, float* dist_sq) const;
  /// Number of points within `radius` (metres) of q, q itself included when it is in the tree.
  size_t radius_count(const Eigen::Vector3f& q, float radius) const;

 private:
  struct Impl;
  std::vector<Eigen::Vector3f> points_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affordflow
