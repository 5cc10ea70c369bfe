// Surface normals of a point cloud (metres, any frame; normals are unit vectors in that frame).
//
// Per point: the neighbourhood (k nearest, the point itself included, or every point within a
// radius), its covariance about the neighbourhood's mean, and the eigenvector of the smallest
// eigenvalue (Newton on the characteristic cubic, double precision) as the normal, flipped so that
// it points towards the viewpoint: n . (viewpoint - p) >= 0 (PCL's convention). A point whose
// neighbourhood has fewer than 3 points, or whose covariance gives no direction, is "degenerate":
// its normal is the unit vector from it towards the viewpoint (+Z of the frame if it is the
// viewpoint). Points with a NaN/inf coordinate are dropped and counted; they never enter a
// neighbourhood.
//
// Defaults: k = 20 nearest neighbours (the thesis's text estimates normals from the
// k-neighbourhood; 20 is PCL's common choice and resolves the 2 mm-voxel tool models without
// smoothing across thin parts). The thesis's code used a 5 cm radius instead: choose
// Kind::kRadius with radius 0.05 to reproduce it. Viewpoint default: the frame origin, which
// for hand-frame clouds is the hand, as in the thesis's code.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "affordflow/types/point_cloud.h"
#include "features/neighbour_search.h"

namespace affordflow {

struct NormalOptions {
  NeighbourQuery neighbours;  ///< default: k = 20 nearest
  NeighbourBackend backend = NeighbourBackend::kGrid;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< metres, in the cloud's frame
};

/// Normals for finite points (pre-condition), one per point, into `normals`; returns the number
/// of degenerate points.
size_t estimate_normals(const std::vector<Eigen::Vector3f>& points, const NormalOptions& options,
                        std::vector<Eigen::Vector3f>& normals);

struct NormalEstimate {
  PointCloud cloud;               ///< finite points with their normals (and rgb); input frame
  size_t dropped_non_finite = 0;  ///< input points dropped for a NaN/inf coordinate
  size_t degenerate = 0;          ///< points whose normal points at the viewpoint (see above)
};

/// Drops non-finite points, then estimates every remaining point's normal (any given normals
/// are replaced). An empty or all-non-finite cloud gives an empty cloud.
NormalEstimate estimate_cloud_normals(const PointCloud& cloud, const NormalOptions& options);

/// Unit eigenvector of the smallest eigenvalue of the symmetric positive semi-definite matrix
/// (a covariance) [[a00 a01 a02] [a01 a11 a12] [a02 a12 a22]]; false when it has none (zero,
/// a multiple of the identity, or non-finite).
bool smallest_eigenvector(double a00, double a01, double a02, double a11, double a12, double a22,
                          Eigen::Vector3d* out);

}  // namespace affordflow
