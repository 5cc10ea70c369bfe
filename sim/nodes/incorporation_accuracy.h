// Tool incorporation against the simulator's ground truth (issue 8 item 8): per tool-pose
// errors of the reconstructed model (surface distance, tooltip, phi from its tool frame) and of
// pose estimation (tooltip, phi, success), summaries per family as accuracy.json, a Markdown
// table, and pictures. Shared by `affordflow incorporate accuracy` and the node
// `incorporation_accuracy` (graphs/incorporation/accuracy.yaml).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

struct AccuracyRow {
  std::string tool, family;
  double phi = 0;
  int symmetry_period =
      360;  ///< 90 or 180 when turning the tool about its handle maps it onto itself
  double nn_mm = -1, rec_tip_mm = -1, rec_phi_err = -1;  ///< -1: not measured
  int rec_rejected = 0;
  bool pose_ok = false;
  double pose_tip_mm = -1, pose_phi_err = -1;
  double pose_ms = -1, rec_ms = -1;  ///< -1: not timed (graph runs time nodes, not rows)
  std::string error;
};

/// The symmetry period of a tool about its handle axis: 90, 180 or 360 (none), by how well the
/// turned canonical cloud matches itself (within 1.5x its own sampling mismatch + 0.3 mm).
int symmetry_period(const ToolModel& tool);
/// |estimated - true| phi in degrees, modulo the tool's symmetry period.
double phi_error_deg(double estimated, double truth, int period);
/// Mean distance (metres) of hand-frame points to the tool's true surface (its boxes; the
/// nearest canonical-cloud point for tools loaded from files).
double mean_surface_distance(const ToolModel& tool, const Grasp& g,
                             const std::vector<Eigen::Vector3f>& points);

/// accuracy.json: {"tool_poses", "reconstruction_nn_mm", "tooltip_error_mm", "phi_error_deg",
/// "pose_success_pct", "reconstruction": {...}, "per_family": {...}, "tool_pose_rows": [...]}.
/// Failures count as errors: percentages are over all tool-poses.
nlohmann::json accuracy_json(const std::vector<AccuracyRow>& rows);
/// A per-family Markdown table of accuracy_json's figures.
std::string accuracy_table(const nlohmann::json& accuracy);

}  // namespace affordflow::sim
