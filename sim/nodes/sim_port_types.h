// Port type names of the simulator's data types (the vocabulary is in port_type_names.h).
#pragma once

#include "affordflow/engine/port_type_names.h"

namespace affordflow {
namespace sim {
struct ToolPose;
struct View;
}  // namespace sim
AFFORDFLOW_PORT_TYPE_NAME(sim::ToolPose, "ToolPose");
AFFORDFLOW_PORT_TYPE_NAME(sim::View, "CameraView");
}  // namespace affordflow
