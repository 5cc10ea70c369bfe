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
  /// Both candidate planes count as symmetry planes when their mirrored distances differ by
  /// less than this factor; f_eff is then the thinner axis across the handle.
  double both_symmetric_ratio = 1.5;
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

/// Where canonize_model took the handle's end (the grasp point) from.
enum class HandleSide {
  Shape,   ///< the end of the long axis whose cross-section is smaller (away from the effector)
  Origin,  ///< both ends alike (a stick): the end nearer the model's origin
};

/// A tool model given in any frame, put in the canonical hand frame.
struct Canonization {
  bool ok = false;
  std::string error;
  ToolFrame frame;  ///< in the model's own frame
  /// Model frame -> canonical hand frame (handle base at the origin, handle along -Y,
  /// effector towards +X, Z = X x Y): apply to the model's points.
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tooltip = Eigen::Vector3d::Zero();  ///< canonical frame
  HandleSide handle_side = HandleSide::Shape;
  double end_spread_ratio = 1;  ///< cross-section spread, effector end / handle end
  double handle_end_spread_m = 0, effector_end_spread_m = 0;  ///< the two spreads
};

/// Finds the tool frame of a model in any frame (a mesh file's, a scan's, a reconstruction's)
/// and the transform to the canonical hand frame. The grasp point it assumes is the far end of
/// the handle, on its axis: the thesis's tools are all held there (handle base at the hand
/// origin), and it is the one point of a tool that its shape alone determines. The handle's
/// end is the end of the long axis whose cross-section spreads least (`min_end_ratio` times
/// and `min_end_difference_m` less than the other end: an effector); when both ends are alike
/// (a stick, even one with a thicker grip) it is the end nearer the model's origin, as for an
/// oriented model in the hand frame.
Canonization canonize_model(const PointCloud& model, const ToolFrameParams& params = {},
                            double min_end_ratio = 1.3, double min_end_difference_m = 0.01);

/// Grasp parameters of a pose P = T_hand_tool (canonical -> hand): phi (deg, rotation about
/// hand Y: 0 front, +90 left), delta (cm along the handle), tilt (deg about Z), roll (deg
/// about the effector axis).
struct GraspAngles {
  double phi_deg = 0, delta_cm = 0, tilt_deg = 0, roll_deg = 0;
};
GraspAngles grasp_angles(const Eigen::Isometry3d& P);

}  // namespace affordflow
