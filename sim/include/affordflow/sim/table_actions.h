// Actions on a table-cleaning scene: the tool (or the hand) moves one object among several, and
// every object is simulated, so a drag can push a neighbour along or knock it over.
// Frames: robot root R (metres), as world.h.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {

/// Objects other than the thesis's cube weigh what a solid of this density (kg/m^3) would: the
/// 5 cm cube's 0.1 kg (world.h).
inline constexpr double kObjectDensity = 800.0;

struct TableActionResult {
  ActionResult target;             ///< the action on the target object (its start and end)
  std::vector<TableObject> after;  ///< every object as it rests afterwards, in the same order
};

/// Drags `objects[target]`: the tooltip goes down at `tip_start` (the robot puts it behind the
/// object as it sees it; the physics uses where the objects are) and moves `length_m` in
/// direction theta (as drag(): 0 = +Y, 90 = away, 180 = left, 270 = towards the robot), with
/// the actuation noise of `seed`. Every object is a dynamic body. Infeasible actions (out of
/// reach, a tool that passes over the object) leave `after` equal to `objects`. Throws
/// std::invalid_argument for a bad target, a non-finite start or a length outside (0, 1) m.
TableActionResult drag_on_table(const ToolModel& tool, const Grasp& g,
                                const std::vector<TableObject>& objects, size_t target,
                                const Eigen::Vector2d& tip_start, double theta_deg, double length_m,
                                uint64_t seed, const WorldConfig& cfg = {});

/// "" when the hand holding a tool in grasp `g`, whose tooltip it believes at `tooltip_hand`
/// (hand frame), can put the tooltip down at `tip_start` and move it `length_m` along theta;
/// else why not, as drag_on_table reports it (the kinematic check the robot can make before
/// acting; drag_on_table adds the actuation noise).
std::string drag_reach_problem(const Grasp& g, const Eigen::Vector3d& tooltip_hand,
                               const Eigen::Vector2d& tip_start, double theta_deg, double length_m,
                               const WorldConfig& cfg = {});

/// A table object as 17 numbers (shape 0 cube, 1 box, 2 cylinder; size x y z; x y; yaw_deg;
/// tilt row-major; centre_z) appended to `out`, for messages; the numbers rebuild it exactly.
void append_table_object(const TableObject& o, std::vector<double>& out);
inline constexpr size_t kTableObjectValues = 17;
/// The object from 17 numbers; throws std::invalid_argument for an unknown shape code or
/// non-finite or implausible values (sizes outside (0, 1) m, positions beyond 10 m).
TableObject table_object_from(const double* values);

/// The robot's open hand as a pusher (a paddle 8 cm wide, 6 cm tall, 2 cm thick), for pushing
/// an object with drag_on_table in grasp phi 0.
const ToolModel& hand_pusher();

}  // namespace affordflow::sim
