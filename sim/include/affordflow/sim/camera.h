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

/// Renders the tool held with grasp `g` in view `k`; noise drawn from `seed`.
View render_view(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                 const CameraConfig& cfg = {});

/// The same into an existing View, reusing its buffers (no allocation when the size is unchanged).
void render_view_into(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                      const CameraConfig& cfg, View& out);

/// Depth as 16-bit millimetres (0 = no measurement), e.g. for PNG files.
Image depth_to_mm16(const Image& depth32f);

}  // namespace affordflow::sim
