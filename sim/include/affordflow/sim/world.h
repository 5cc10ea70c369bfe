// The simulated world and actions (robot root frame R, metres: X backwards, so objects in front
// have negative x; Y to the robot's right; Z up). A table of known height, a cube on it, a tool
// held rigidly in a kinematically driven hand. Each action builds a fresh ODE world, so no state
// leaks between actions and results depend only on (tool, grasp, action, seed).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

struct WorldConfig {
  double table_z = -0.155;                   ///< table surface height (cube centre at -0.13)
  double cube_size = 0.05;                   ///< edge, metres (the thesis's simulator used 5 cm)
  double cube_mass = 0.1;                    ///< kg
  double friction_table = 0.5;               ///< cube-table Coulomb friction
  double friction_tool = 0.3;                ///< cube-tool Coulomb friction
  Eigen::Vector2d object_mean{-0.40, 0.10};  ///< cube start (x, y): 40 cm in front, 10 cm right
  double object_jitter = 0.04;  ///< uniform +/- jitter of the start, per axis, from the seed
  /// Actuation noise, drawn from the action's seed like the object's start: the hand reaches
  /// its start point with a Gaussian error of this standard deviation per planar axis (metres)
  /// and moves in a direction off by a Gaussian angle of direction_noise_deg. Without it a
  /// tool-pose's trials differ only by a translation of the whole scene, so they give the same
  /// effect to 1e-12 m; a robot arm's reaching error is of the order of a centimetre.
  double placement_noise = 0.005;
  double direction_noise_deg = 2.0;
  double clearance = 0.003;  ///< lowest tool point above the table while acting
  double lift = 0.08;        ///< hand lifted this much before and after the action
  double dt = 0.004;         ///< physics step, seconds
  double reach = 0.70;       ///< hand must stay within this planar distance of the torso
  /// The tooltip the robot aims, in the hand frame of the grasp, as it perceives it (e.g. from
  /// pose estimation): actions place and move this point, as a robot's kinematic chain extended
  /// by the estimated tooltip would, while the true tool does the physics. Unset: the true one.
  std::optional<Eigen::Vector3d> aim_tooltip_hand;
};

/// How the hand holds tools during actions: hand +X -> robot +X (towards the robot), hand +Y ->
/// robot +Z (so the handle, along -Y, points down at the table), hand +Z -> robot -Y (left).
/// A grasp's tilt is turned back by the wrist during actions (the handle still points down), so
/// actions do not depend on it.
Eigen::Matrix3d hand_orientation_for_actions();

struct ActionResult {
  bool feasible = true;
  std::string reason;         ///< why infeasible
  double effect_m = 0;        ///< planar displacement of the cube, metres
  double dx_m = 0, dy_m = 0;  ///< in R
  double direction_deg = 0;   ///< atan2(dy, dx) in R, degrees
  double rotation_deg = 0;    ///< yaw change of the cube, degrees
  Eigen::Vector3d object_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_end = Eigen::Vector3d::Zero();
  double min_object_z = 0;      ///< lowest the cube centre went
  double max_object_speed = 0;  ///< m/s
  bool touched = false;         ///< the tool touched the cube
  double sim_time_s = 0;        ///< simulated time
  int steps = 0;
};

/// The hand's placement error (x, y, metres) and direction error (degrees) for a seed, drawn
/// independently of the object's start (placement_noise / direction_noise_deg; zero when off).
Eigen::Vector3d actuation_noise_for_seed(const WorldConfig& cfg, uint64_t seed);

/// Cube start position for a seed (uniform jitter around object_mean).
Eigen::Vector2d object_start_for_seed(const WorldConfig& cfg, uint64_t seed);

/// Drag: tooltip placed just behind the cube relative to direction theta (0 = +Y right,
/// 90 = -X away, 180 = left, 270 = +X towards the robot), moved 15 cm along it.
ActionResult drag(const ToolModel& tool, const Grasp& g, double theta_deg, uint64_t seed,
                  const WorldConfig& cfg = {}, double length_m = 0.15);
/// Pull: tooltip aimed 3 cm behind the cube (away from the robot) with lateral offset alpha
/// (cm, +Y), moved 20 cm towards the robot.
ActionResult pull(const ToolModel& tool, const Grasp& g, double alpha_cm, uint64_t seed,
                  const WorldConfig& cfg = {});
/// Push (table cleaning): tooltip in front of the cube, moved `length_m` away from the robot.
ActionResult push(const ToolModel& tool, const Grasp& g, double alpha_cm, uint64_t seed,
                  const WorldConfig& cfg = {}, double length_m = 0.15);
/// Slide (table cleaning): sideways drag, +1 = to the right (+Y), -1 = to the left.
ActionResult slide(const ToolModel& tool, const Grasp& g, int side, uint64_t seed,
                   const WorldConfig& cfg = {}, double length_m = 0.15);
/// No tool motion at all for `seconds` (physics check: the cube must stay put).
ActionResult idle(double seconds, uint64_t seed, const WorldConfig& cfg = {});

/// How many messages ODE's solver printed so far (degenerate contact sets); for diagnostics.
long solver_messages();

/// A stable 64-bit seed from a base seed and a key (FNV-1a + splitmix64): same key, same seed
/// on every machine.
uint64_t derive_seed(uint64_t base, const std::string& key);

}  // namespace affordflow::sim
