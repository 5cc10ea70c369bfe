// Tool intrinsic frame f, tooltip, base frame b and canonization (thesis 4.4 and 4.5.1).
// Axes in the cloud's frame: X = f_eff (effector "forward"), Y = f_han (towards the handle),
// Z = f_sym = X x Y (normal of the symmetry plane).
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "affordflow/types/point_cloud.h"

namespace affordflow {

struct ToolFrameParams {
  int mirror_samples = 600;            ///< points used to score each candidate symmetry plane
  double tip_density_radius_m = 0.02;  ///< tooltip candidates need neighbours within this ...
  int tip_min_neighbors = 20;          ///< ... at least this many (the thesis code's rule)
  /// A tool whose effector reaches less than this many handle half-widths in front of the
  /// handle axis has no effector (a stick): its tooltip is the handle's end.
  double stick_ratio = 2.5;
  /// A stick's axes follow its faces (from the cloud's normals, when it has them) when the
  /// normals across the handle agree this well modulo 90 degrees (0..1).
  double stick_face_agreement = 0.3;
  /// f_eff is the candidate axis along which the effector reaches out to one side of the handle
  /// when it does so by at least min_asymmetry_m and asymmetry_ratio times more than along the
  /// other candidate; otherwise the mirrored distances decide.
  double min_asymmetry_m = 0.01;
  double asymmetry_ratio = 2.0;
};

struct ToolFrame {
  bool ok = false;
  std::string error;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();      ///< o
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      ///< columns f_eff, f_han, f_sym
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();   ///< along f_eff, f_han, f_sym
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< b: axes, origin at the handle top
  Eigen::Vector3d tooltip = Eigen::Vector3d::Zero();       ///< cloud frame
  double symmetry_mirror_m = 0;  ///< mean mirrored distance of the chosen symmetry plane
  double other_mirror_m = 0;     ///< ... of the rejected candidate (effector plane)
  bool stick = false;            ///< no effector found: tooltip = handle end
};

/// Frame, base frame and tooltip of a tool cloud (at least 50 finite points). The hand origin
/// (0,0,0 of the cloud's frame) decides the handle side.
ToolFrame estimate_tool_frame(const PointCloud& cloud, const ToolFrameParams& params = {});

/// Canonization: the cloud expressed in the base frame b (frame "tool"): handle along -Y from
/// the origin, effector towards +X.
PointCloud canonize(const PointCloud& cloud, const ToolFrame& frame);

/// Grasp parameters of a pose P = T_hand_tool (canonical -> hand): phi (deg, rotation about
/// hand Y: 0 front, +90 left), delta (cm along the handle), tilt (deg about Z), roll (deg
/// about the effector axis).
struct GraspAngles {
  double phi_deg = 0, delta_cm = 0, tilt_deg = 0, roll_deg = 0;
};
GraspAngles grasp_angles(const Eigen::Isometry3d& P);

}  // namespace affordflow
