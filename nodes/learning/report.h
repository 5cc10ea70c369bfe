// The report of a learning experiment: report.md (tables laid out like the thesis's Tables 6.4.1
// and 6.4.3, the thesis's figures beside ours) and pictures drawn with OpenCV: predicted vs
// recorded affordance vectors per family and grasp, both SOMs with the samples on their BMUs,
// and their U-matrices.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "affordflow/types/affordance_dataset.h"
#include "learning/architectures.h"
#include "learning/experiment.h"

namespace affordflow::learning {

struct ReportContext {
  std::string title = "affordance learning";
  /// Settings worth stating at the top (one line each), e.g. "SOMs 15 x 20 hexagonal".
  std::vector<std::string> settings;
  /// The run's set-up (tools, models, effect, tilt, observation_deg: key -> value), for the
  /// comparison with the thesis's set-up; empty = not stated.
  std::map<std::string, std::string> setup;
  /// A som-grnn model trained on the whole dataset with `model_features`, for the SOM
  /// pictures; null = no SOM pictures.
  const SomGrnnModel* model = nullptr;
  std::string model_features;
};

/// Writes report.md and the PNG pictures into `dir` (created); returns the file names written
/// (relative to dir). Throws std::runtime_error naming the file when a write fails.
std::vector<std::string> write_report(const ExperimentResults& results,
                                      const AffordanceDataset& dataset,
                                      const ReportContext& context, const std::string& dir);

}  // namespace affordflow::learning
