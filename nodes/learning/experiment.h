// A learning experiment over a dataset: one architecture, feature presets, splits, runs; every
// model beside its shuffled-pairing baseline; action selection on the 1OUT models. All runs are
// seeded from one seed: the same inputs and seed give the same results, whatever the thread
// count (timings aside).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "affordflow/types/affordance_dataset.h"
#include "learning/architectures.h"
#include "learning/evaluation.h"
#include "learning/model.h"

namespace affordflow::learning {

enum class Method { kSomGrnn, kMultiModel, kEffectCategories };
const char* method_name(Method method);  ///< "som-grnn", "multi-model", "effect-categories"
bool parse_method(const std::string& text, Method& out);

struct ExperimentOptions {
  Method method = Method::kSomGrnn;
  std::vector<std::string> features = {"BALAN"};  ///< presets; canonical multi-model adds _CANON
  std::vector<SplitKind> splits = {SplitKind::kRandom, SplitKind::kLeaveOneToolOut};
  int runs = 50;      ///< RAND splits (thesis: 50)
  int folds = 4;      ///< RAND folds (thesis: 4)
  int tool_runs = 0;  ///< 1OUT: 0 = one run per tool; else a seeded choice of that many tools
  uint64_t seed = 1;
  SomGrnnOptions som_grnn;
  MultiModelOptions multi_model;
  EffectCategoriesOptions effect_categories;
  /// Action selection with the 1OUT models of `action_features` (default: the first preset):
  /// per test tool-pose, `executions` times the action with the largest predicted effect.
  bool action_selection = true;
  std::string action_features;
  int executions = 2;
  ActionExecutor executor;               ///< null = replay_executor(dataset)
  std::string executor_name = "replay";  ///< reported in the results
  int threads = 0;                       ///< splits evaluated in parallel (0 = all cores)
  bool keep_predictions = true;          ///< store every test prediction in the results
  /// After each finished split (`done` of `total`) and once as action selection starts (done ==
  /// total); called from one thread at a time.
  std::function<void(const std::string& what, size_t done, size_t total)> progress;
  /// Polled before each split and before action selection (from any thread): when it returns
  /// true, run_experiment skips the rest and throws ExperimentCancelled.
  std::function<bool()> cancelled;
};

/// What run_experiment throws when ExperimentOptions::cancelled said so.
struct ExperimentCancelled : std::runtime_error {
  ExperimentCancelled() : std::runtime_error("the experiment was cancelled") {}
};

struct RunMetrics {
  std::string label;
  size_t test_trials = 0;
  double mae_cm = 0.0;
  double mae_bl_cm = 0.0;
  std::map<std::string, double> extra;  ///< e.g. accuracy_pct, sigma, categories
};

struct TrialPrediction {
  size_t trial = 0;  ///< row of the dataset
  int run = 0;
  Eigen::VectorXd predicted;  ///< metres
  Eigen::VectorXd baseline;   ///< metres, from the shuffled-pairing model
};

struct SplitMetrics {
  double mae_cm = 0.0;      ///< mean over runs
  double mae_bl_cm = 0.0;   ///< mean over runs
  double pi_pct = 0.0;      ///< from the two means
  double mae_cm_std = 0.0;  ///< across runs (n - 1)
  double mae_bl_cm_std = 0.0;
  int runs = 0;
  std::map<std::string, double> extra;  ///< means of the runs' extras
  std::vector<RunMetrics> per_run;
  std::vector<TrialPrediction> predictions;
};

struct ActionExecution {
  TrialInfo pose;  ///< trial = execution index
  int execution = 0;
  bool baseline_model = false;  ///< chosen by the shuffled-pairing model
  int action = 0;
  double predicted_effect = 0.0;  ///< metres
  double effect = 0.0;            ///< metres, from the executor
  double threshold = 0.0;         ///< median of the tool-pose's recorded effects, metres
  bool success = false;
};

struct ActionSelectionResults {
  std::string features;
  std::string executor;
  int executions_per_pose = 0;
  ActionSelectionScore total;
  ActionSelectionScore baseline;  ///< with the shuffled-pairing models
  std::map<std::string, ActionSelectionScore> per_family;
  std::map<std::string, ActionSelectionScore> per_family_baseline;
  std::vector<ActionExecution> log;
};

struct ExperimentResults {
  uint64_t seed = 0;
  Method method = Method::kSomGrnn;
  size_t trials = 0;
  size_t tool_poses = 0;
  size_t tools = 0;
  int actions = 0;
  /// splits[split name][preset]
  std::map<std::string, std::map<std::string, SplitMetrics>> splits;
  std::optional<ActionSelectionResults> action_selection;
  std::map<std::string, double> timing_s;
};

/// "" when the experiment can run on the dataset, else what prevents it (a missing preset, one
/// tool only for 1OUT, fewer training samples than SOM units, ...).
std::string check_experiment(const AffordanceDataset& dataset, const ExperimentOptions& options);

/// Runs the experiment; throws std::invalid_argument with check_experiment's message when it
/// cannot run.
ExperimentResults run_experiment(const AffordanceDataset& dataset,
                                 const ExperimentOptions& options);

/// A som-grnn model of `preset` trained on every trial of the dataset (with its augmentation when
/// the options use it), seeded from options.seed: for pictures of the SOMs, not for evaluation.
SomGrnnModel train_on_all(const AffordanceDataset& dataset, const ExperimentOptions& options,
                          const std::string& preset);

/// The model of `preset` an experiment's options describe, trained on every trial of the dataset
/// (for som-grnn the same model as train_on_all), with its manifest information: what a robot
/// uses after the evaluation, for every method; throws std::invalid_argument for a preset the
/// dataset lacks.
AffordanceModel train_affordance_model(const AffordanceDataset& dataset,
                                       const ExperimentOptions& options, const std::string& preset);

/// The results as JSON (layout: seed, splits.SPLIT.PRESET.{mae_cm, mae_bl_cm,
/// pi_pct, runs}, action_selection.{features, S_pct, G_pct, per_family}, timing_s; plus extra
/// keys). Timings are the only part that changes from run to run; include_timing = false leaves
/// them out.
std::string results_json(const ExperimentResults& results, bool include_timing = true);

/// The results as text tables (laid out like the thesis's Tables 6.4.1 and 6.4.3).
std::string results_text(const ExperimentResults& results);

}  // namespace affordflow::learning
