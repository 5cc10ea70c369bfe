// Port type names of the simulator's data types (the vocabulary is in port_type_names.h; the
// simulator's views travel as CameraView, a type of engine/types).
#pragma once

#include "affordflow/engine/port_type_names.h"

namespace affordflow {
namespace sim {
struct ToolPose;
}  // namespace sim
AFFORDFLOW_PORT_TYPE_NAME(sim::ToolPose, "ToolPose");
}  // namespace affordflow
