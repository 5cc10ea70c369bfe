// AffordanceDataset: the trials of a tool-use experiment, ready for learning. One trial = one
// tool-pose (tool held in one grasp) observed once and acted on with every action of the
// repertoire (e.g. 8 drag directions). Units: effects in metres, grasp orientation phi in degrees,
// grasp displacement delta in centimetres (the thesis's grasp parameters), action values in the
// action's own unit (drag: theta in degrees).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

namespace affordflow {

/// Who produced a row: the tool, its family and the grasp. (tool, phi_deg, delta_cm) names a
/// tool-pose.
struct TrialInfo {
  std::string tool;    ///< e.g. "rake3"
  std::string family;  ///< e.g. "rake"
  double phi_deg = 0.0;
  double delta_cm = 0.0;
  int64_t trial = 0;  ///< trial index within the tool-pose (augmented rows: sample index)
};

struct AffordanceDataset {
  std::string action = "drag";
  /// One value per effect column, in order (drag: theta in degrees, 0, 45, ..., 315).
  std::vector<double> action_values;
  std::vector<TrialInfo> trials;
  /// trials.size() x action_values.size(); effect (object displacement) of each action, metres.
  Eigen::MatrixXd effects;
  /// Feature vectors by preset name ("BALAN", "EGI", "OCCUP", "BALAN_CANON", ...), one row per
  /// trial.
  std::map<std::string, Eigen::MatrixXd> features;
  /// Extra feature vectors (data augmentation: slight rotations of the oriented model), used only
  /// to train the tool-pose SOM; rows described by `augmented`, presets as in `features`.
  std::vector<TrialInfo> augmented;
  std::map<std::string, Eigen::MatrixXd> augmented_features;
  /// The tooltip (hand frame, metres) the robot aimed each tool-pose's actions with, as it
  /// perceived it, by (tool, phi_deg, delta_cm); a tool-pose not here aimed the true tooltip.
  /// An executor of new actions aims the same. In the frame of the grasp without its tilt,
  /// which the wrist turns back for actions.
  using AimMap = std::map<std::tuple<std::string, double, double>, Eigen::Vector3d>;
  AimMap aims;

  size_t size() const { return trials.size(); }
  Eigen::Index actions() const { return effects.cols(); }
};

}  // namespace affordflow
