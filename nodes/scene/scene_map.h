// SceneMap: the table-top scene as an OctoMap occupancy tree fused from depth frames, and the
// objects found in it as occupied clusters above the table plane.
// Frames: robot root R (metres); a frame's depth is back-projected with its intrinsics and
// T_robot_camera. Plain C++ over Eigen and liboctomap; no engine headers.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "affordflow/types/camera_view.h"
#include "affordflow/types/point_cloud.h"

namespace octomap {
class OcTree;
}

namespace affordflow::scene {

struct SceneMapOptions {
  double resolution = 0.01;  ///< voxel edge, metres (5 mm: half the error, 13 times the time)
  int pixel_stride = 5;      ///< every n-th pixel in u and v is cast (5: 7 mm apart at 70 cm)
  double max_range = 1.5;    ///< metres from the camera; longer measurements are dropped
  /// Only measurements inside this box (R) are fused; rays to them clear the space they cross.
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.80, -0.50, -0.175),
                                Eigen::Vector3d(-0.10, 0.50, 0.25)};
  /// Pixels whose label is listed are not fused: the robot's own body (hand 2, tool 1), as a
  /// kinematic self-filter that projects the robot's model into the image would mask them. No
  /// other label is read.
  std::vector<uint16_t> exclude_labels = {1, 2};
  double prob_hit = 0.7;  ///< OctoMap's sensor model (its defaults)
  double prob_miss =
      0.3;  ///< a voxel seen occupied in three frames is cleared by three that see through it
  /// No voxel's occupancy grows beyond this (OctoMap's clamping; unset: its default, 0.971):
  /// how many frames that see through a voxel clear it however often it was seen (0.8: two).
  std::optional<double> clamping_max;
  /// ... nor falls below this (unset: 0.1192): how many frames that see something new where
  /// there was free space put it in the map (0.2: two).
  std::optional<double> clamping_min;
};

struct FuseStats {
  int64_t rays = 0;      ///< measurements fused
  int64_t excluded = 0;  ///< measurements of excluded labels (the robot's body)
  int64_t outside = 0;   ///< measurements outside the workspace or beyond max_range
  int64_t occupied = 0;  ///< occupied leaves in the map after the frame
};

/// One object found in the map: a connected cluster of occupied voxels above the table.
struct SceneObject {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  ///< centre of the cluster's box in R, metres
  double top_z = 0;  ///< centre of its highest voxel layer, metres in R (within half a voxel)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< extent of its voxels, metres
  int64_t voxels = 0;
};

struct ObjectOptions {
  double table_z = -0.155;    ///< table surface height in R
  double min_height = 0.015;  ///< voxels whose centre lies lower belong to the table
  int64_t min_voxels = 6;     ///< smaller clusters are noise (a 3 x 3 cm top face has 9)
};

class SceneMap {
 public:
  explicit SceneMap(const SceneMapOptions& options = {});
  ~SceneMap();
  SceneMap(SceneMap&&) noexcept;
  SceneMap& operator=(SceneMap&&) noexcept;

  /// Fuses one depth frame (kDepth32F metres or kDepth16Mm; a label image of the same size is
  /// needed only when exclude_labels is not empty). Throws std::invalid_argument naming what is
  /// wrong with the frame.
  FuseStats insert(const CameraView& view);

  /// Marks every occupied voxel within `box` (R) free, as a robot does with what it knows is
  /// gone (an object it took away): returns how many leaves it cleared.
  int64_t clear(const Eigen::AlignedBox3d& box);

  /// The centres of the occupied leaves at the finest resolution, frame "robot".
  PointCloud occupied() const;
  /// The objects on the table: occupied clusters (26-connected) above table_z + min_height,
  /// ordered by x, then y.
  std::vector<SceneObject> objects(const ObjectOptions& options = {}) const;
  /// Writes the map as an OctoMap binary tree (.bt, octovis reads it); false on failure.
  bool write_binary(const std::string& path) const;

  const SceneMapOptions& options() const { return options_; }
  const octomap::OcTree& tree() const { return *tree_; }

 private:
  SceneMapOptions options_;
  std::unique_ptr<octomap::OcTree> tree_;
};

/// Clusters of voxel centres on a grid of edge `resolution` (26-connected), as objects; the
/// centres need not come from a SceneMap (e.g. an occupied cloud received on a port).
std::vector<SceneObject> cluster_objects(const PointCloud& voxel_centres, double resolution,
                                         const ObjectOptions& options = {});

}  // namespace affordflow::scene
