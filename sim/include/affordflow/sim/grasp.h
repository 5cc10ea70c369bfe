// Grasps: how a tool is held. phi rotates the tool about the handle axis (hand Y): 0 = effector
// along hand +X ("front"), +90 = towards hand +Z ("left"), -90 = towards -Z ("right"); delta
// moves the tool along the handle (cm; positive = the tool slides further out of the hand, -Y);
// tilt then turns it about hand Z, from the handle along -Y (0) towards +X (90): the thesis's
// grasp P = Rz(tilt) * R(-Y, phi) (methods.md 6; its simulator held tools at tilt 45).
#pragma once

#include <Eigen/Geometry>

#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

struct Grasp {
  double phi_deg = 0.0;
  double delta_cm = 0.0;
  double tilt_deg = 0.0;
};

/// T_hand_tool: canonical tool frame -> hand frame for a grasp.
Eigen::Isometry3d grasp_transform(const Grasp& g);

/// The oriented model: the canonical cloud as held, frame "hand" (normals rotated too).
PointCloud oriented_cloud(const ToolModel& tool, const Grasp& g);
/// The tooltip in the hand frame for a grasp (ground truth for tool incorporation).
Eigen::Vector3d tooltip_in_hand(const ToolModel& tool, const Grasp& g);

}  // namespace affordflow::sim
