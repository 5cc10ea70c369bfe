// Point cloud filters for tool incorporation (plain C++ over PointCloud; k-d tree by nanoflann).
// Every filter keeps the input's frame and, where present, normals and colours of kept points.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "affordflow/types/point_cloud.h"

namespace affordflow {

/// The points whose flag is true (flags.size() == cloud.size()).
PointCloud select_points(const PointCloud& cloud, const std::vector<bool>& keep);

/// Every point (and normal) mapped by `t`; the result's frame is `frame`.
PointCloud transform_cloud(const PointCloud& cloud, const Eigen::Isometry3d& t,
                           const std::string& frame);

/// Removes the points within `radius` (metres) of `center` (the hand); radius <= 0 keeps all.
PointCloud remove_sphere(const PointCloud& cloud, const Eigen::Vector3f& center, float radius);

/// PCL-style statistical outlier removal: a point is kept when the mean distance to its k
/// nearest neighbours is at most mean + std_mul * stddev of that quantity over the cloud.
PointCloud statistical_outlier_removal(const PointCloud& cloud, int k, double std_mul);

/// Keeps the points with at least `min_neighbors` other points within `radius` metres.
PointCloud radius_outlier_removal(const PointCloud& cloud, float radius, int min_neighbors);

/// Voxel grid: one point per occupied cubic voxel of edge `leaf` (metres), the mean of its
/// points (normals averaged and renormalised, colour of the first point). Deterministic: voxels
/// in lexicographic order of their integer coordinates.
PointCloud voxel_grid(const PointCloud& cloud, float leaf);

/// Normals from the k nearest neighbours (smallest-eigenvalue eigenvector of their covariance),
/// turned towards `viewpoint`. Replaces any normals the cloud had.
void estimate_normals(PointCloud& cloud, int k, const Eigen::Vector3f& viewpoint);

/// Every `stride`-th point so that at most `max_points` remain (deterministic, no RNG).
std::vector<Eigen::Vector3f> subsample(const std::vector<Eigen::Vector3f>& points,
                                       size_t max_points);
/// The same points of a cloud, with their normals and colours.
PointCloud subsample(const PointCloud& cloud, size_t max_points);

}  // namespace affordflow
