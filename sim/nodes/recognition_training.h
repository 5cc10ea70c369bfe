// Tool recognition with the simulator: the known tools' training views are rendered by the
// simulated depth camera in random grasps (realistic noise, holes and self-occlusion), which
// trains the classifier better than views synthesised from the models' clouds (see the README's
// tool recognition section).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "affordflow/sim/tool_model.h"
#include "perception/recognition.h"

namespace affordflow::sim {

struct RecognizerTraining {
  int views = 24;     ///< rendered training views per known tool
  uint64_t seed = 1;  ///< of their grasps, exploration views and noise
  double delta_min_cm = -3, delta_max_cm = 3;
  int threads = 0;  ///< 0 = every core
};

/// Renders `training.views` views of `tool` held with phi uniform in [-180, 180), delta uniform
/// in the training range, from exploration views 0..3 drawn at random (view 4, the wrist pitched
/// towards the camera, often leaves the tool's head out of the image), each filtered to a
/// hand-frame cloud as `params.pose.view` filters a real view. Views without a usable tool are
/// left out.
std::vector<PointCloud> render_training_views(const ToolModel& tool, size_t tool_index,
                                              const RecognizerTraining& training,
                                              const RecognitionParams& params);

/// A recognizer over simulator tools, trained on rendered views.
std::unique_ptr<ToolRecognizer> make_recognizer(const std::vector<ToolModel>& tools,
                                                const RecognizerTraining& training,
                                                const RecognitionParams& params);

}  // namespace affordflow::sim
