// The table-cleaning scene as visualisation markers (ROS 2 visualization_msgs/MarkerArray on DDS
// and in MCAP): zones, drop box, objects, the action's path and a status line, frame "robot".
#pragma once

#include "affordflow/sim/table_scene.h"
#include "affordflow/types/markers.h"
#include "table_cleaning.h"

namespace affordflow::sim {

/// The scene of episode `r` after step `step` (-1: as it starts, with a DELETEALL first, so a
/// viewer drops the previous episode's markers). Objects in the box are deleted; the action's
/// path is an arrow (red when the action failed).
MarkerArray table_scene_markers(const EpisodeResult& r, int step, const TableZones& zones,
                                double table_z);

}  // namespace affordflow::sim
