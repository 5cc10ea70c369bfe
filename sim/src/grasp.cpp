#include "affordflow/sim/grasp.h"

namespace affordflow::sim {

namespace {
constexpr double kGraspPi = 3.14159265358979323846;
}

Eigen::Isometry3d grasp_transform(const Grasp& g) {
  // Rotation about hand Y by -phi takes the effector direction +X to +Z for phi = +90.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(-g.phi_deg * kGraspPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  if (g.tilt_deg != 0.0)
    t.linear() = Eigen::AngleAxisd(g.tilt_deg * kGraspPi / 180.0, Eigen::Vector3d::UnitZ())
                     .toRotationMatrix() *
                 t.linear();
  t.translation() = Eigen::Vector3d(0, -g.delta_cm / 100.0, 0);  // along the hand's -Y
  return t;
}

PointCloud oriented_cloud(const ToolModel& tool, const Grasp& g) {
  const Eigen::Isometry3d t = grasp_transform(g);
  const Eigen::Matrix3f r = t.linear().cast<float>();
  const Eigen::Vector3f p = t.translation().cast<float>();
  PointCloud out;
  out.frame = "hand";
  out.points.reserve(tool.cloud.points.size());
  for (const auto& q : tool.cloud.points) out.points.push_back(r * q + p);
  for (const auto& n : tool.cloud.normals) out.normals.push_back(r * n);
  out.rgb = tool.cloud.rgb;
  return out;
}

Eigen::Vector3d tooltip_in_hand(const ToolModel& tool, const Grasp& g) {
  return grasp_transform(g) * tool.tooltip;
}

}  // namespace affordflow::sim
