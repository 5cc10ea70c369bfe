// Simulated depth camera: a pinhole camera at the robot's eyes looking at the hand, rendering the
// held tool, the hand and the table by ray casting (Embree), with stereo-like noise and holes.
// Frames: robot root R (metres); camera frame x right, y down, z forward (optical axis).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/image.h"

namespace affordflow::sim {

struct CameraConfig {
  CameraIntrinsics intrinsics;              ///< default 640x480, fx = fy = 525 px
  Eigen::Vector3d eye{-0.06, 0.0, 0.34};    ///< camera centre in R
  Eigen::Vector3d hand{-0.40, 0.10, 0.28};  ///< hand origin in R during exploration
  double look_below_hand = 0.17;            ///< the camera aims this far below the hand
  double baseline_m = 0.068;                ///< stereo baseline of the noise model
  double disparity_sigma_px = 0.3;          ///< disparity noise (1 sigma)
  double disparity_step_px = 1.0 / 16.0;    ///< disparity quantisation
  double dropout = 0.02;                    ///< random missing pixels
  double edge_dropout = 0.5;                ///< chance to lose a pixel at a depth edge
  double grazing_cos = 0.12;                ///< surfaces seen more edge-on are holes
  bool noise = true;
  bool color = true;  ///< also render the shaded colour image (false: depth and labels only)
  /// An extra wrist rotation after the view's (in the hand frame), e.g. an observation pose
  /// randomised per trial; identity = the view exactly.
  Eigen::Matrix3d wrist_offset = Eigen::Matrix3d::Identity();
  /// Where the head looks when it watches the table (the drags' object start, on the table).
  Eigen::Vector3d table_gaze{-0.40, 0.10, -0.155};
};

/// The planar position of an object on the table as the head camera sees it.
struct ObjectSighting {
  bool seen = false;  ///< false: too few points above the table, or out of the image
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  ///< centre of its top face in R, metres
  double top_z = 0;                              ///< height of its top face in R
  double yaw_deg = 0;  ///< locate_box: yaw about R's Z, modulo 90 deg, in [-45, 45]
  int points = 0;      ///< depth points above the table
};

/// The exploration views (wrist rotations about hand Y and X, degrees): the thesis's five
/// (0,0), (-40,-20), (30,-20), (0,-20), (0,30).
const std::vector<Eigen::Vector2d>& exploration_views();

/// A rendered view: depth (kDepth32F metres), labels, colour, intrinsics and the camera and hand
/// poses; render_view() leaves its tool_pose and view indices unset (-1).
using View = CameraView;

/// Hand pose in R for exploration view `k` (index into exploration_views()).
Eigen::Isometry3d exploration_hand_pose(const CameraConfig& cfg, int k);
/// Camera pose in R looking from cfg.eye at the hand.
Eigen::Isometry3d camera_pose(const CameraConfig& cfg);
/// Camera pose in R at `eye` looking at `target`, image rows pointing down.
Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Renders the tool held with grasp `g` in view `k`; noise drawn from `seed`.
View render_view(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                 const CameraConfig& cfg = {});

/// The same into an existing View, reusing its buffers (no allocation when the size is unchanged).
void render_view_into(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                      const CameraConfig& cfg, View& out);

/// The head camera's view of a box-shaped object on the table with the arm withdrawn (table and
/// object only, label 4), looking at cfg.table_gaze: the window of the full image that holds the
/// object's projection plus `margin_px` (the rest of the image sees only the table), with the
/// same noise model. False, and `view` unchanged, when the object's projection leaves the image.
bool render_object_view(const Box& object, uint64_t seed, const CameraConfig& cfg, View& view,
                        int margin_px = 12);
/// The head camera's full view of the table from cfg.eye looking at `gaze` (a point in R), with
/// the table-top objects `objects` (in R; label 4 + i for objects[i]) and the robot's own `body`
/// in view (in R, e.g. the arm reaching over the table; label 2), with the same noise model.
/// At most 60000 objects.
View render_table_view(const std::vector<TriangleMesh>& objects, const TriangleMesh& body,
                       const Eigen::Vector3d& gaze, uint64_t seed, const CameraConfig& cfg = {});
/// The label of objects[i] in render_table_view's label image.
constexpr uint16_t table_object_label(size_t i) {
  return static_cast<uint16_t>(4 + i);
}

/// The object in a view: the depth points more than `min_height` above the table plane, and the
/// centroid of their top layer (within 6 mm of their 95th height percentile).
ObjectSighting locate_object(const View& view, double table_z, double min_height = 0.01);
/// The same refined by fitting a box of the known half extents `half`, resting on the table, to
/// every point above it (planar position and yaw, Huber loss on the points' distances to its
/// surface): the top layer alone is pulled towards the camera by the side faces it sees edge-on.
ObjectSighting locate_box(const View& view, double table_z, const Eigen::Vector3d& half);
/// Both: where the robot sees the box `object` (its size known), with noise drawn from `seed`.
ObjectSighting observe_object(const Box& object, double table_z, uint64_t seed,
                              const CameraConfig& cfg = {});

/// Depth as 16-bit millimetres (0 = no measurement), e.g. for PNG files.
Image depth_to_mm16(const Image& depth32f);

}  // namespace affordflow::sim
