// Iterative closest point: aligns a source point set to a target held in a k-d tree
// (nanoflann). Point-to-point (closed-form Kabsch) or point-to-plane (linearised 6x6 least
// squares, with a small point-to-point term so flat targets cannot slide freely).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "affordflow/types/point_cloud.h"
#include "perception/kdtree.h"

namespace affordflow {

struct IcpParams {
  int max_iterations = 30;
  double max_correspondence_m = 0.02;   ///< pairs further apart are not used
  double translation_epsilon_m = 1e-5;  ///< stop when an update moves less than this ...
  double rotation_epsilon_rad = 1e-4;   ///< ... and turns less than this
  bool point_to_plane = false;          ///< needs target normals
  double point_weight = 0.05;           ///< point-to-plane: weight of the point-to-point term
  /// Pairs whose normals (the source's turned by the current estimate, and the target's) differ
  /// by more than this are not used; 0 = off. Needs source and target normals. Two views of a
  /// bar that see different faces then do not pull one face onto the other.
  double max_normal_angle_deg = 0;
};

struct IcpResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  ///< source -> target
  int iterations = 0;
  bool converged = false;
  size_t inliers = 0;          ///< pairs within max_correspondence at the end
  double inlier_fraction = 0;  ///< inliers / source points
  double rmse_m = 0;           ///< RMS distance of the inlier pairs
};

/// The target of ICP: points, their k-d tree and (optionally) normals. Build once, align many.
class IcpTarget {
 public:
  explicit IcpTarget(const PointCloud& target);
  const KdTree& tree() const { return tree_; }
  bool has_normals() const { return !normals_.empty(); }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }

 private:
  KdTree tree_;
  std::vector<Eigen::Vector3f> normals_;
};

/// Aligns `source` (starting from `init`, source -> target) to `target`. Empty inputs give a
/// result with 0 inliers and converged false.
IcpResult icp(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
              const Eigen::Isometry3d& init, const IcpParams& params);
/// The same with source normals (one per source point), used by `max_normal_angle_deg`.
IcpResult icp(const std::vector<Eigen::Vector3f>& source,
              const std::vector<Eigen::Vector3f>& source_normals, const IcpTarget& target,
              const Eigen::Isometry3d& init, const IcpParams& params);

/// Inliers and RMS distance of `source` mapped by `t` against the target (no iteration).
IcpResult evaluate_alignment(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                             const Eigen::Isometry3d& t, double max_correspondence_m);

}  // namespace affordflow
