// The table-cleaning scene of the thesis's chapter 7: the workspace zones in the robot frame, the
// box the robot drops objects into, and seeded scenes of table-top objects.
// Frames: robot root R (metres): X backwards (objects in front have negative x), Y to the right.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

/// What the robot can do about an object where it lies (thesis Fig. 7.1 and its state machine).
enum class Zone {
  kTake,       ///< near and left: the hand takes it and drops it into the box
  kPush,       ///< near and right: the hand pushes it left, into the take zone
  kToolRight,  ///< far and right: a tool drags it towards the robot (else left)
  kToolLeft,   ///< far and left: a tool drags it towards the robot and to the right
  kOutOfRange  ///< outside the workspace: the robot asks for help
};

/// "take", "push", "tool_right", "tool_left", "out_of_range".
const char* zone_name(Zone z);

/// The workspace (the thesis's: x -0.60 .. -0.10, y -0.40 .. 0.25 m) split at x_split and
/// y_split into the four zones; the drop box beside the robot on its left.
struct TableZones {
  double x_min = -0.60, x_max = -0.10;
  double y_min = -0.40, y_max = 0.25;
  double x_split = -0.41;                     ///< nearer (x > x_split) the hand reaches
  double y_split = 0.05;                      ///< left of it (y < y_split) the hand can take
  Eigen::Vector2d drop_box_xy{-0.22, -0.55};  ///< centre of the drop box, on the table
  Eigen::Vector3d drop_box_size{0.16, 0.16, 0.08};

  Zone zone_of(const Eigen::Vector2d& xy) const;
};

/// One object on the table: a box or cube (size = its sides, yaw about Z) or cylinder (size =
/// diameter, diameter, height), standing on the table, or, after an action knocked it over,
/// lying as `tilt` and `centre_z` say.
struct TableObject {
  std::string shape;  ///< "cube", "box" or "cylinder"
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double yaw_deg = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  /// Its rotation after the yaw's (identity: upright) and its centre's height in R (NaN:
  /// standing on the table, half its height above it).
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();
  double centre_z = std::numeric_limits<double>::quiet_NaN();

  /// Rz(yaw) * tilt.
  Eigen::Matrix3d rotation() const;
  /// Its centre in R.
  Eigen::Vector3d centre(double table_z) const;
  /// Whether it stands upright (its own Z within 20 deg of R's).
  bool upright() const { return tilt(2, 2) > 0.94; }

  /// Radius of the circle around xy that holds its footprint.
  double footprint_radius() const;
  /// Its surface, standing on the table at height `table_z` (R).
  TriangleMesh mesh(double table_z) const;
};

struct TableSceneOptions {
  int min_objects = 3;
  int max_objects = 6;
  /// Where objects are placed (R): the workspace and a margin around it on the far and right
  /// sides, so some scenes hold objects out of range; the camera sees all of it.
  Eigen::Vector2d place_min{-0.68, -0.36};
  Eigen::Vector2d place_max{-0.18, 0.32};
  double clearance = 0.05;  ///< at least this much table between two footprints
};

/// A scene drawn from `seed`: min..max objects, each a cube (5-6 cm, the thesis's object), a
/// box (sides 4-8 cm, 3-8 cm tall) or a cylinder (4-7 cm across, 3-8 cm tall), at any yaw;
/// footprints apart by `clearance`. The same seed gives the same scene.
std::vector<TableObject> random_table_scene(uint64_t seed, const TableSceneOptions& options = {});

/// Where the head looks to see the table: its left, middle and right in front of the robot.
const std::vector<Eigen::Vector3d>& table_gazes();

}  // namespace affordflow::sim
