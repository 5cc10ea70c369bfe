// The configuration of a learning experiment as one parameter struct: the `learn_affordances`
// node's parameters and `affordflow learn`'s options are both derived from its visit(), and its
// defaults are the algorithms' own (ExperimentOptions and the architectures' options), so the
// graph, the CLI, the schema and docs/nodes.md cannot disagree.
#pragma once

#include <string>
#include <vector>

#include "affordflow/engine/params.h"
#include "learning/experiment.h"

namespace affordflow::learning {

struct LearnConfig {
  std::string method = method_name(defaults().method);
  std::vector<std::string> features = defaults().features;
  std::vector<std::string> splits = default_split_names();
  int runs = defaults().runs;
  int folds = defaults().folds;
  int tool_runs = defaults().tool_runs;
  int seed = static_cast<int>(defaults().seed);
  int som_rows = defaults().som_grnn.tool_pose_som.rows;
  int som_cols = defaults().som_grnn.tool_pose_som.cols;
  std::string lattice = "hexagonal";
  int epochs = defaults().som_grnn.som_training.epochs;
  bool augmentation = defaults().som_grnn.use_augmentation;
  std::string variant = "oriented";
  bool action_selection = defaults().action_selection;
  std::string action_features = defaults().action_features;
  int executions = defaults().executions;
  std::string executor = defaults().executor_name;
  int threads = defaults().threads;

  template <class V>
  void visit(V& v) {
    v("method", method, "architecture: som-grnn (6.4), multi-model (6.3), effect-categories (6.2)",
      one_of({"som-grnn", "multi-model", "effect-categories"}));
    v("features", features, "feature presets to evaluate (column prefixes, e.g. BALAN, EGI, OCCUP)",
      non_empty());
    v("splits", splits,
      "RAND (k-fold over trials), 1OUT (leave one tool out), LOFO (leave one family out), LOPO "
      "(leave one tool-pose out, the thesis's 6.2 LOO)",
      non_empty());
    v("runs", runs, "RAND splits (partition / fold pairs; the thesis: 50)", at_least(1));
    v("folds", folds, "RAND folds", range(2, 100));
    v("tool_runs", tool_runs, "1OUT: 0 = every tool once, else a seeded choice of that many tools",
      at_least(0));
    v("seed", seed, "seed of every random draw", at_least(0));
    v("som_rows", som_rows, "SOM lattice rows (som-grnn: both SOMs; multi-model: its SOM)",
      range(1, 1000));
    v("som_cols", som_cols, "SOM lattice columns", range(1, 1000));
    v("lattice", lattice, "SOM lattice", one_of({"hexagonal", "rectangular"}));
    v("epochs", epochs, "batch SOM epochs", range(1, 100000));
    v("augmentation", augmentation, "som-grnn: train the tool-pose SOM on augmented vectors too");
    v("variant", variant, "multi-model: oriented features, or canonical features + grasp",
      one_of({"oriented", "canonical"}));
    v("action_selection", action_selection, "run action selection with the 1OUT models");
    v("action_features", action_features, "preset for action selection; empty = the first");
    v("executions", executions, "action-selection executions per tool-pose", range(1, 1000));
    v("executor", executor,
      "who executes selected actions: replay (the dataset's recorded effects) or one a simulator "
      "registered (sim)");
    v("threads", threads, "splits evaluated in parallel (0 = all cores)", range(0, 256));
  }

  /// Cross-parameter checks: "" or what is wrong, naming the parameter.
  std::string validate() const;
  /// The experiment these parameters describe (the executor is chosen by with_executor()).
  ExperimentOptions to_options() const;
  /// Sets `o`'s executor for `dataset` from `executor`.
  void with_executor(const AffordanceDataset& dataset, ExperimentOptions& o) const;

  static std::vector<std::string> default_split_names();
  /// A default ExperimentOptions, the source of every default above.
  static const ExperimentOptions& defaults();
};

}  // namespace affordflow::learning
