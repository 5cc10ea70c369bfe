// The table-cleaning behaviour of the thesis's chapter 7 in the simulator: observe the table
// (an OctoMap fused from head-camera frames), pick the target by zone priority, take it with the
// hand, push it with the hand, or drag it closer with a tool chosen from its predicted
// affordances, until the table is clear (docs/table_cleaning.md).
//
// The robot decides from what it perceives: object positions from the scene map, tool identity,
// grasp and tooltip from recognition and pose estimation of rendered views, and each tool-pose's
// affordance vector from a saved model applied to the OMS-EGI of the perceived oriented model.
// The simulator's truth is used only to execute actions (physics), to score the episode, and by
// the `oracle` policy, which chooses by simulated effects.
// Frames: robot root R (metres), as world.h.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "learning/model.h"
#include "perception/recognition.h"

namespace affordflow::sim {

enum class CleaningPolicy {
  kSelection,     ///< asks for the rack's tool-pose with the best predicted effect (8.2)
  kHandover,      ///< takes a random tool in a random grasp; asks for another when it is useless
  kRandomAction,  ///< takes a random tool; drags in a random feasible direction
  kOracle         ///< asks for the tool-pose and direction with the best simulated effect
};
const char* policy_name(CleaningPolicy p);
/// False for a name that is none of selection, handover, random_action, oracle.
bool parse_policy(const std::string& name, CleaningPolicy* out);

/// One drag on a table scene, as drag_on_table takes it (`tool_name`: a built-in tool's name or
/// "hand", for a simulator server that knows its tools by name).
struct TableDrag {
  const ToolModel* tool = nullptr;
  std::string tool_name;
  Grasp grasp;
  std::vector<TableObject> objects;
  size_t target = 0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double theta_deg = 0;
  double length_m = 0.15;
  uint64_t seed = 0;
  WorldConfig cfg;
};
/// Runs drags (many at once where it can) and returns their results in order; each result must
/// be drag_on_table's for the same drag.
using TableDragRunner =
    std::function<std::vector<TableActionResult>(const std::vector<TableDrag>&)>;

struct CleaningOptions {
  TableZones zones;
  WorldConfig world;
  std::vector<double> phis = {-90, 0, 90};  ///< the grasps the robot asks for (8.2's few)
  /// Drag directions the behaviour considers (drag()'s theta; each must be one of the model's
  /// action values): right, left, towards the robot and left, towards, towards and right.
  std::vector<double> directions = {0, 180, 225, 270, 315};
  double drag_length = 0.15;         ///< the model's drags (the main experiment's 15 cm)
  double min_gain = 0.25;            ///< least predicted progress (cost units) worth an action
  double min_effect = 0.02;          ///< smaller predicted effects (metres) are not worth a drag
  double edge_margin = 0.04;         ///< no drag is aimed to end this near the workspace's edge
  double switch_margin = 0.5;        ///< a useful held tool is swapped only for this much more gain
  int tool_requests_per_target = 3;  ///< then the robot asks for help with the object
  int steps_per_object = 4;          ///< episode budget: this many steps per object, plus 2
  int failures_per_spot = 2;  ///< actions at one spot that moved nothing before asking for help
  int turns = 16;             ///< predictions averaged over this many turned copies
  double turn_deg = 3.0;
  uint64_t seed = 1;  ///< of perception noise, handovers and actuation
  /// Where the head looks to observe the table (R): table_gazes() and the near left, where
  /// objects dragged towards the robot end up and the other gazes see little.
  /// Where pushes and drags run: empty = in this process (drag_on_table).
  TableDragRunner run_drags;
  std::vector<Eigen::Vector3d> gazes = [] {
    std::vector<Eigen::Vector3d> g = table_gazes();
    g.emplace_back(-0.30, -0.28, WorldConfig{}.table_z);
    return g;
  }();
};

/// A tool-pose's affordance vector as the robot knows it: one predicted effect (metres) per
/// CleaningOptions::directions entry, and the tooltip it aims with.
struct ToolPrediction {
  bool usable = false;
  std::string reason;           ///< why not usable (not recognised, model refused ...)
  std::vector<double> effects;  ///< per direction, metres
  Eigen::Vector3d tooltip = Eigen::Vector3d::Zero();  ///< hand frame (perceived or true)
  std::string recognised;                             ///< the tool recognition named
};

/// What the robot knows about the rack's tools: their models, a recognizer trained on them and
/// the affordance model. Predictions are cached (the same tool-pose gives the same bytes);
/// thread-safe.
class ToolKnowledge {
 public:
  /// Throws std::invalid_argument for an empty rack, a model that does not predict drags in
  /// every direction of `options`, or one that is not an oriented OMS-EGI model.
  ToolKnowledge(std::vector<ToolModel> rack, std::shared_ptr<const learning::AffordanceModel> model,
                const CleaningOptions& options, int training_views, int threads);

  size_t size() const { return rack_.size(); }
  const ToolModel& tool(size_t i) const { return rack_.at(i); }
  /// Predicted from the tool's known model in the grasp (the tool is still on the rack).
  std::shared_ptr<const ToolPrediction> known(size_t tool, const Grasp& g) const;
  /// Predicted from what the robot perceives once the tool is in its hand: five rendered views,
  /// recognition and pose estimation, the perceived oriented model's OMS-EGI.
  std::shared_ptr<const ToolPrediction> perceived(size_t tool, const Grasp& g) const;

 private:
  std::shared_ptr<const ToolPrediction> predict_oriented(const PointCloud& oriented,
                                                         const std::string& key) const;

  std::vector<ToolModel> rack_;
  std::shared_ptr<const learning::AffordanceModel> model_;
  CleaningOptions options_;
  std::vector<Eigen::Index> columns_;  ///< model output column of each direction
  std::unique_ptr<ToolRecognizer> recognizer_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::shared_ptr<const ToolPrediction>> cache_;
};

/// One step of an episode, as logged.
struct CleaningStep {
  int step = 0;
  std::string action;                                 ///< take, push, drag, help, tool_request
  int object = -1;                                    ///< the true object acted on (-1: none there)
  Eigen::Vector2d seen_xy = Eigen::Vector2d::Zero();  ///< the target where the map has it
  std::string zone;                                   ///< its zone there
  std::string tool;                                   ///< held or requested tool ("hand")
  double phi_deg = 0, theta_deg = 0;
  double predicted_gain = 0;  ///< the decision's predicted progress (cost units)
  double effect_m = 0;        ///< how far the target moved (truth)
  bool failed = false;        ///< infeasible, or nothing moved or was taken
  std::string reason;         ///< why this decision
  /// Every object's (x, y) after the step, NaN once it is in the box.
  std::vector<Eigen::Vector2d> positions;
  /// Every object's pose after the step (those in the box as they were taken).
  std::vector<TableObject> objects;
  /// Where the tooltip (or hand) went down and where the motion took it; NaN without one.
  Eigen::Vector2d path_from = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector2d path_to = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct EpisodeResult {
  CleaningPolicy policy = CleaningPolicy::kSelection;
  int episode = 0;
  std::vector<TableObject> start;
  std::vector<std::string> outcome;  ///< per object: cleared, help or budget
  std::vector<CleaningStep> steps;
  int actions = 0, failed_actions = 0, tool_requests = 0, help_requests = 0;
  int observations = 0;
  bool budget_exhausted = false;
  std::vector<double> map_errors_m;  ///< perceived vs true position of each object seen, metres
  int map_missed = 0;                ///< true objects on the table the map did not find
};

/// The cost of an object at `xy` (about the actions still needed to clear it): take 1, push 2
/// (each up to 0.5 more within 5 cm of the split), tool zones 2 (left) or 3 (right) plus the
/// distance to the near zone in drag lengths plus 0.5; out of range 10.
double cleaning_cost(const TableZones& zones, const Eigen::Vector2d& xy, double drag_length);

/// Runs one episode on `scene` (its objects' true poses) with `policy`; `episode_seed` seeds its
/// perception noise, handovers and actuation (the same seed gives the same result).
EpisodeResult run_cleaning_episode(const std::vector<TableObject>& scene, CleaningPolicy policy,
                                   int episode, uint64_t episode_seed,
                                   const ToolKnowledge& knowledge, const CleaningOptions& options);

}  // namespace affordflow::sim
