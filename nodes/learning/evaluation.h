// Evaluation of affordance models as the thesis does it (thesis 6.4): data splits RAND and
// 1OUT, MAE / MAE_BL / PI, and action selection with success rate S and gambling score G.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "affordflow/types/affordance_dataset.h"

namespace affordflow::learning {

/// Mean over all entries of |truth - predicted| (same shapes; the unit of the inputs).
double mean_absolute_error(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted);
/// sqrt(mean of squared entry differences).
double root_mean_square_error(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted);
/// PI = (MAE_BL - MAE) / MAE_BL in percent (thesis eq. 6.15); 0 when MAE_BL is 0.
double percentage_improvement(double mae, double mae_baseline);
/// Median (mean of the middle two for an even count); 0 for none.
double median(std::vector<double> values);

/// "tool|phi|delta": the identity of a tool-pose.
std::string tool_pose_key(const TrialInfo& info);

enum class SplitKind {
  kRandom,             ///< RAND: k-fold over trials, stratified by tool-pose, repeated
  kLeaveOneToolOut,    ///< 1OUT: all trials of one tool (all its grasps) for testing
  kLeaveOneFamilyOut,  ///< LOFO: all trials of every tool of one family for testing
  kLeaveOnePoseOut,    ///< LOPO: all trials of one tool-pose for testing (the thesis's 6.2 LOO)
};
const char* split_name(SplitKind kind);  ///< "RAND", "1OUT", "LOFO", "LOPO"
bool parse_split(const std::string& text, SplitKind& out);

struct Split {
  std::string label;  ///< "perm 0 fold 1" or the held-out tool's name
  std::vector<size_t> train;
  std::vector<size_t> test;
};

/// RAND: split s uses random partition s / folds and tests its fold s % folds; `runs` splits. A
/// partition deals the trials round-robin into the folds, tool-pose by tool-pose (both in random
/// order): each tool-pose's trials spread over different folds, fold sizes differ by at most one.
/// 1OUT: one split per tool in name order; runs > 0 and fewer than the tools keeps a seeded
/// choice of `runs` tools. LOFO: one split per family in name order (every run). Throws
/// std::invalid_argument when the split is impossible (one tool for 1OUT, one family for LOFO,
/// fewer trials than folds for RAND).
std::vector<Split> make_splits(const std::vector<TrialInfo>& trials, SplitKind kind, int runs,
                               int folds, uint64_t seed);

/// An action to execute with a tool-pose: the simulator (or a replay of recorded trials) answers
/// with the effect.
struct ActionRequest {
  TrialInfo pose;           ///< the tool-pose (trial = the execution index)
  int action_index = 0;     ///< column of the affordance vector
  double action_value = 0;  ///< e.g. theta in degrees
  int execution = 0;        ///< 0, 1, ... per tool-pose
  uint64_t seed = 0;        ///< for a randomised execution (object placement ...)
};
/// Returns the effect in metres; NaN when the action could not be executed (counts as failure).
using ActionExecutor = std::function<double(const ActionRequest&)>;

/// Answers with the recorded effect of the tool-pose's trial (execution mod its trial count,
/// in trial order) for the requested action: action selection offline, from a dataset.
ActionExecutor replay_executor(const AffordanceDataset& dataset);

/// Executors by name, so that nodes can pick one by a parameter: "replay" is built in; the
/// simulator registers its own (e.g. at static-initialisation time) with a factory that gets the
/// dataset being evaluated.
using ActionExecutorFactory = std::function<ActionExecutor(const AffordanceDataset&)>;
void register_action_executor(const std::string& name, ActionExecutorFactory factory);
/// The factory registered under `name`, or null.
ActionExecutorFactory find_action_executor(const std::string& name);
std::vector<std::string> action_executor_names();

struct ActionSelectionScore {
  int trials = 0;
  int successes = 0;
  int failures = 0;
  double s_pct = 0.0;     ///< S = 100 successes / trials
  double g_pct = 0.0;     ///< G = 100 (successes - failures * unsuccessful_options) / trials
  int goals = 0;          ///< executions that moved the object more than the goal distance
  double goal_pct = 0.0;  ///< the thesis's goal accuracy (6.2): 100 goals / trials
};

struct ActionOutcome {
  std::string family;
  double effect = 0.0;     ///< achieved, metres (NaN = not executable)
  double threshold = 0.0;  ///< the tool-pose's baseline: median of its recorded effects
};

/// The goal of the thesis's goal accuracy (6.2): the object moved more than 5 cm.
constexpr double kGoalEffectM = 0.05;

/// Success = effect > threshold (thesis 6.4.3.d); unsuccessful_options = 1 (below the baseline);
/// goals: effect > kGoalEffectM.
ActionSelectionScore score_action_selection(const std::vector<ActionOutcome>& outcomes,
                                            int unsuccessful_options = 1);
/// The same per family, in family-name order.
std::map<std::string, ActionSelectionScore> score_action_selection_by_family(
    const std::vector<ActionOutcome>& outcomes, int unsuccessful_options = 1);

/// Index of the largest entry (the first on ties).
int best_action(const Eigen::VectorXd& predicted);

}  // namespace affordflow::learning
