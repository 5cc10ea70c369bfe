// CameraView: one depth camera frame of a held tool with the kinematics seg2cloud needs (the port
// type "CameraView"), and the rule that names the views of a tool-pose by their timestamps.
// Frames: robot root R (metres); camera frame x right, y down, z forward (optical axis).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "affordflow/types/image.h"

namespace affordflow {

/// The views of one tool-pose travel at consecutive timestamps: view k of tool-pose i has
/// timestamp i * kViewsPerToolPose + k (k < kViewsPerToolPose), so the tool-pose of a view is
/// its timestamp / kViewsPerToolPose. sim_camera_views names its views by this rule, and the
/// nodes that group views by tool-pose (reconstruct_tool, estimate_pose) fall back to it for
/// views that do not carry their indices (views replayed from a recording).
inline constexpr int64_t kViewsPerToolPose = 16;

/// The timestamp of view `view` (0 <= view < kViewsPerToolPose) of tool-pose `tool_pose`.
constexpr int64_t view_timestamp(int64_t tool_pose, int view) {
  return tool_pose * kViewsPerToolPose + view;
}

/// The tool-pose of the view at timestamp `timestamp` (timestamp / kViewsPerToolPose).
constexpr int64_t tool_pose_of_timestamp(int64_t timestamp) {
  return timestamp / kViewsPerToolPose;
}

struct CameraView {
  Image depth;  ///< kDepth32F metres along the optical axis (or kDepth16Mm), 0 = no measurement
  Image label;  ///< kLabel16: 0 background, 1 tool, 2 hand, 3 table, 4 object (empty when not
                ///< rendered)
  Image color;  ///< kRgb8, shaded (empty when not rendered)
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d T_robot_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_robot_hand = Eigen::Isometry3d::Identity();
  /// The tool-pose and exploration view this frame shows (set by sim_camera_views); -1 when not
  /// known, e.g. for views replayed from a recording, whose timestamps still name them (see
  /// kViewsPerToolPose). Not part of the recorded message.
  int64_t tool_pose = -1;
  int view = -1;
};

/// The tool-pose of a view that arrived at `timestamp`: its own index when it carries one, else
/// the one its timestamp names.
inline int64_t tool_pose_of(const CameraView& view, int64_t timestamp) {
  return view.tool_pose >= 0 ? view.tool_pose : tool_pose_of_timestamp(timestamp);
}

}  // namespace affordflow
