// Affordance datasets on disk and their checks. A dataset is a directory:
//
//   trials.csv     one row per trial (required)
//     tool, family      text: tool name ("rake3") and family ("rake")
//     phi               grasp orientation, degrees (-90 right, 0 front, 90 left)
//     delta             grasp displacement along the handle, cm
//     trial             trial index within the tool-pose (integer)
//     eff_0 .. eff_K-1  effect of each action of the repertoire, metres (object displacement),
//                       in the order of dataset.json's action_values
//     P_0 .. P_S-1      a feature vector per preset P (e.g. BALAN_0 .. BALAN_295, EGI_0 ..
//                       EGI_215, OCCUP_0 .. OCCUP_292; canonical variants P_CANON_0 ..)
//   augmented.csv  optional: extra feature vectors for training the tool-pose SOM only
//     tool, family, phi, delta, sample, then P_0 .. like trials.csv (no effects)
//   dataset.json   optional: {"action": "drag", "action_values": [0, 45, ..., 315],
//                  "effect_unit": "m"}; without it the action is a drag and the K effect
//                  columns are K directions evenly spaced from 0 deg.
//
// Other columns (not of the form NAME_INDEX) are ignored. Readers return "" or an error naming
// the file, the column and the row.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "affordflow/types/affordance_dataset.h"
#include "io/table_io.h"

namespace affordflow::learning {

struct DatasetReadResult {
  AffordanceDataset dataset;
  std::string error;  ///< "" on success
};

/// Reads a dataset directory (see above), or a single trials CSV file.
DatasetReadResult read_dataset(const std::string& path);

/// Builds a dataset from parsed tables (as read_csv_file returns them); `augmented` may be null.
/// `names` prefix error messages (e.g. the file names). action_values empty = default drag.
DatasetReadResult dataset_from_tables(const TableReadResult& trials,
                                      const TableReadResult* augmented,
                                      const std::string& trials_name,
                                      const std::string& augmented_name, const std::string& action,
                                      const std::vector<double>& action_values);

/// Writes trials.csv, augmented.csv (when there are augmented rows) and dataset.json into `dir`
/// (created if needed). Returns "" or an error naming the path. Numbers are written in the
/// shortest form that reads back to the same double: write + read is lossless.
std::string write_dataset(const AffordanceDataset& dataset, const std::string& dir);

/// Structural checks: matching sizes, finite effects and features, at least one trial and one
/// action. "" or the first problem found.
std::string check_dataset(const AffordanceDataset& dataset);

/// Drag directions 0, 360/K, ... degrees.
std::vector<double> default_action_values(int actions);

/// Number of distinct tool-poses (tool, phi, delta) and tools.
size_t count_tool_poses(const std::vector<TrialInfo>& trials);
size_t count_tools(const std::vector<TrialInfo>& trials);

/// A dataset whose effects follow from the tools' (hidden) shape and grasp, and whose features
/// are noisy nonlinear functions of the same: for tests, benchmarks and trying the CLI without
/// the simulator. With shuffle_effects the effect rows are permuted across trials, so that
/// features say nothing about effects.
struct SyntheticDatasetOptions {
  int families = 5;  ///< named rake, hoe, hook, shovel, stick, f5, ...
  int tools_per_family = 4;
  std::vector<double> phi_deg = {-90, 0, 90};  ///< grasps per tool
  int trials = 4;                              ///< per tool-pose
  int actions = 8;                             ///< drag directions
  std::vector<std::string> presets = {"BALAN"};
  int feature_length = 24;     ///< values per preset
  int augmented_per_pose = 0;  ///< augmented feature vectors per tool-pose
  double effect_noise_m = 0.005;
  double feature_noise = 0.02;
  bool shuffle_effects = false;
  bool canonical_presets = false;  ///< also P_CANON: the features of the tool held at phi = 0
  uint64_t seed = 1;
};
AffordanceDataset make_synthetic_dataset(const SyntheticDatasetOptions& options);

}  // namespace affordflow::learning
