#include "perception/cloud_ops.h"

#include <Eigen/Core>

namespace affordflow {

PointCloud crop_box(const PointCloud& cloud, const Eigen::Vector3f& min,
                    const Eigen::Vector3f& max) {
  PointCloud out;
  out.frame = cloud.frame;
  const bool normals = cloud.has_normals();
  const bool colors = cloud.has_colors();
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    // Written as (a <= b) tests so that NaN coordinates fail them.
    const bool inside = min.x() <= p.x() && p.x() <= max.x() && min.y() <= p.y() &&
                        p.y() <= max.y() && min.z() <= p.z() && p.z() <= max.z();
    if (!inside) continue;
    out.points.push_back(p);
    if (normals) out.normals.push_back(cloud.normals[i]);
    if (colors) out.rgb.push_back(cloud.rgb[i]);
  }
  return out;
}

PointCloud scale_cloud(const PointCloud& cloud, float factor) {
  PointCloud out = cloud;
  for (Eigen::Vector3f& p : out.points) p *= factor;
  return out;
}

CloudStats cloud_stats(const PointCloud& cloud) {
  CloudStats stats;
  stats.points = cloud.points.size();
  if (cloud.points.empty()) return stats;
  stats.min = cloud.points.front();
  stats.max = cloud.points.front();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : cloud.points) {
    stats.min = stats.min.cwiseMin(p);
    stats.max = stats.max.cwiseMax(p);
    sum += p.cast<double>();
  }
  stats.centroid = (sum / static_cast<double>(cloud.points.size())).cast<float>();
  return stats;
}

}  // namespace affordflow
