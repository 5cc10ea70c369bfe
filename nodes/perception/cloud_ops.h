// Basic point cloud algorithms on PointCloud (Eigen only). All keep the input's frame.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "affordflow/types/point_cloud.h"

namespace affordflow {

/// Points with min <= p <= max on every axis (inclusive; metres, in the cloud's frame), with
/// their normals and colours. Non-finite points are never kept.
PointCloud crop_box(const PointCloud& cloud, const Eigen::Vector3f& min,
                    const Eigen::Vector3f& max);

/// Every point multiplied by `factor` (about the frame origin); normals and colours unchanged.
PointCloud scale_cloud(const PointCloud& cloud, float factor);

struct CloudStats {
  size_t points = 0;
  Eigen::Vector3f min = Eigen::Vector3f::Zero();       ///< metres, per axis
  Eigen::Vector3f max = Eigen::Vector3f::Zero();       ///< metres, per axis
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< mean of the points, metres
};

/// Point count, bounding box and centroid over all points; all zeros for an empty cloud.
CloudStats cloud_stats(const PointCloud& cloud);

}  // namespace affordflow
