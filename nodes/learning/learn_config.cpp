#include "learning/learn_config.h"

namespace affordflow::learning {

const ExperimentOptions& LearnConfig::defaults() {
  static const ExperimentOptions o;
  return o;
}

std::vector<std::string> LearnConfig::default_split_names() {
  std::vector<std::string> names;
  for (SplitKind k : defaults().splits) names.emplace_back(split_name(k));
  return names;
}

std::string LearnConfig::validate() const {
  for (const auto& s : splits) {
    SplitKind k;
    if (!parse_split(s, k))
      return "splits: unknown split '" + s + "' (known: RAND, 1OUT, LOFO, LOPO)";
  }
  if (!find_action_executor(executor)) {
    std::string known;
    for (const auto& n : action_executor_names()) known += (known.empty() ? "" : ", ") + n;
    return "executor: unknown executor '" + executor + "' (known: " + known + ")";
  }
  return "";
}

ExperimentOptions LearnConfig::to_options() const {
  ExperimentOptions o;
  parse_method(method, o.method);
  o.features = features;
  o.splits.clear();
  for (const auto& s : splits) {
    SplitKind k;
    if (parse_split(s, k)) o.splits.push_back(k);
  }
  o.runs = runs;
  o.folds = folds;
  o.tool_runs = tool_runs;
  o.seed = static_cast<uint64_t>(seed);
  Lattice l = Lattice::kHexagonal;
  parse_lattice(lattice, l);
  const SomShape shape{som_rows, som_cols, l};
  o.som_grnn.tool_pose_som = shape;
  o.som_grnn.affordance_som = shape;
  o.som_grnn.som_training.epochs = epochs;
  o.som_grnn.use_augmentation = augmentation;
  o.multi_model.som = shape;
  o.multi_model.som_training.epochs = epochs;
  o.multi_model.variant =
      variant == "canonical" ? MultiModelVariant::kCanonical : MultiModelVariant::kOriented;
  o.action_selection = action_selection;
  o.action_features = action_features;
  o.executions = executions;
  o.executor_name = executor;
  o.threads = threads;
  return o;
}

void LearnConfig::with_executor(const AffordanceDataset& dataset, ExperimentOptions& o) const {
  if (const ActionExecutorFactory factory = find_action_executor(executor)) {
    o.executor = factory(dataset);
    o.executor_name = executor;
  }
}

}  // namespace affordflow::learning
