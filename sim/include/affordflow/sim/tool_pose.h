// ToolPose: one tool held in one grasp (the port type "ToolPose"), shared between nodes.
#pragma once

#include <memory>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

struct ToolPose {
  std::shared_ptr<const ToolModel> tool;
  Grasp grasp;
  int index = 0;  ///< position in the sweep (tool-major, then phi, then delta)
};

}  // namespace affordflow::sim
