// `affordflow learn --dataset DIR --method M --features P[,P..] --split S[,S..] [...]`: train and
// evaluate an affordance architecture on a recorded dataset and print the metrics.

#include <cstdint>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "learning/dataset_io.h"
#include "learning/experiment.h"

namespace affordflow::cli {

namespace {

using namespace affordflow::learning;

struct LearnArgs {
  std::string dataset;
  std::string method = "som-grnn";
  std::vector<std::string> features = {"BALAN"};
  std::vector<std::string> splits = {"RAND", "1OUT"};
  int runs = 50;
  int folds = 4;
  int tool_runs = 0;
  uint64_t seed = 1;
  std::string som = "15x20";
  std::string lattice = "hexagonal";
  int epochs = 100;
  bool no_augmentation = false;
  std::string variant = "oriented";
  bool no_action_selection = false;
  std::string action_features;
  int executions = 2;
  std::string executor = "replay";
  int threads = 0;
  bool json = false;
  bool no_timing = false;
  std::string out;
  bool progress = false;
  std::string write_synthetic;
  bool synthetic_shuffled = false;
};

bool parse_shape(const std::string& text, int& rows, int& cols) {
  const size_t x = text.find('x');
  if (x == std::string::npos) return false;
  try {
    size_t used = 0;
    rows = std::stoi(text.substr(0, x), &used);
    if (used != x) return false;
    const std::string c = text.substr(x + 1);
    cols = std::stoi(c, &used);
    if (used != c.size()) return false;
  } catch (const std::exception&) {
    return false;
  }
  return rows >= 1 && cols >= 1 && rows <= 1000 && cols <= 1000;
}

int run_learn(const LearnArgs& a) {
  if (!a.write_synthetic.empty()) {
    SyntheticDatasetOptions so;
    so.seed = a.seed;
    so.presets = a.features;
    so.augmented_per_pose = 10;
    so.shuffle_effects = a.synthetic_shuffled;
    const AffordanceDataset ds = make_synthetic_dataset(so);
    if (std::string e = write_dataset(ds, a.write_synthetic); !e.empty()) {
      std::cerr << "error: " << e << "\n";
      return 1;
    }
    std::cout << "wrote a synthetic dataset of " << ds.size() << " trials to " << a.write_synthetic
              << "\n";
    return 0;
  }
  if (a.dataset.empty()) {
    std::cerr << "error: --dataset DIR is required (or --write-synthetic DIR)\n";
    return 2;
  }
  ExperimentOptions o;
  if (!parse_method(a.method, o.method)) {
    std::cerr << "error: --method: unknown method '" << a.method
              << "' (known: som-grnn, multi-model, effect-categories)\n";
    return 2;
  }
  o.splits.clear();
  for (const std::string& s : a.splits) {
    SplitKind k;
    if (!parse_split(s, k)) {
      std::cerr << "error: --split: unknown split '" << s << "' (known: RAND, 1OUT)\n";
      return 2;
    }
    o.splits.push_back(k);
  }
  SomShape shape;
  if (!parse_shape(a.som, shape.rows, shape.cols)) {
    std::cerr << "error: --som: expected ROWSxCOLS (e.g. 15x20), got '" << a.som << "'\n";
    return 2;
  }
  if (!parse_lattice(a.lattice, shape.lattice)) {
    std::cerr << "error: --lattice: expected hexagonal or rectangular, got '" << a.lattice << "'\n";
    return 2;
  }
  o.features = a.features;
  o.runs = a.runs;
  o.folds = a.folds;
  o.tool_runs = a.tool_runs;
  o.seed = a.seed;
  o.som_grnn.tool_pose_som = shape;
  o.som_grnn.affordance_som = shape;
  o.som_grnn.som_training.epochs = a.epochs;
  o.som_grnn.use_augmentation = !a.no_augmentation;
  o.multi_model.variant =
      a.variant == "canonical" ? MultiModelVariant::kCanonical : MultiModelVariant::kOriented;
  o.multi_model.som_training.epochs = a.epochs;
  o.action_selection = !a.no_action_selection;
  o.action_features = a.action_features;
  o.executions = a.executions;
  o.threads = a.threads;
  o.keep_predictions = false;
  if (a.progress)
    o.progress = [](const std::string& line) { std::cerr << "done: " << line << "\n"; };

  DatasetReadResult r = read_dataset(a.dataset);
  if (!r.error.empty()) {
    std::cerr << "error: " << r.error << "\n";
    return 1;
  }
  if (std::string e = check_experiment(r.dataset, o); !e.empty()) {
    std::cerr << "error: " << a.dataset << ": " << e << "\n";
    return 1;
  }
  ExperimentResults results;
  try {
    if (a.executor != "replay") {
      const ActionExecutorFactory factory = find_action_executor(a.executor);
      if (!factory) {
        std::string known;
        for (const auto& n : action_executor_names()) known += (known.empty() ? "" : ", ") + n;
        std::cerr << "error: --executor: unknown executor '" << a.executor << "' (known: " << known
                  << ")\n";
        return 2;
      }
      o.executor = factory(r.dataset);
      o.executor_name = a.executor;
    }
    results = run_experiment(r.dataset, o);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const std::string json = results_json(results, !a.no_timing);
  if (!a.out.empty()) {
    std::ofstream f(a.out, std::ios::binary | std::ios::trunc);
    f << json;
    if (!f) {
      std::cerr << "error: " << a.out << ": cannot write the results\n";
      return 1;
    }
  }
  std::cout << (a.json ? json : results_text(results));
  return 0;
}

}  // namespace

void add_learn_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "learn", "train and evaluate an affordance architecture on a recorded dataset");
  auto a = std::make_shared<LearnArgs>();
  cmd->add_option("--dataset", a->dataset,
                  "dataset directory (trials.csv [+ augmented.csv, dataset.json]) or trials CSV");
  cmd->add_option("--method", a->method,
                  "som-grnn (6.4), multi-model (6.3), effect-categories (6.2)")
      ->check(CLI::IsMember({"som-grnn", "multi-model", "effect-categories"}));
  cmd->add_option("--features", a->features, "feature presets, comma-separated (BALAN,EGI,OCCUP)")
      ->delimiter(',');
  cmd->add_option("--split", a->splits, "RAND and/or 1OUT, comma-separated")->delimiter(',');
  cmd->add_option("--runs", a->runs, "RAND splits (default 50, as in the thesis)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--folds", a->folds, "RAND folds (default 4)")->check(CLI::Range(2, 100));
  cmd->add_option("--tool-runs", a->tool_runs,
                  "1OUT: 0 = every tool (default), else a seeded choice of N tools")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--seed", a->seed, "seed of every random draw (default 1)");
  cmd->add_option("--som", a->som, "SOM lattice ROWSxCOLS (default 15x20)");
  cmd->add_option("--lattice", a->lattice, "hexagonal (default) or rectangular");
  cmd->add_option("--epochs", a->epochs, "batch SOM epochs (default 100)")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--no-augmentation", a->no_augmentation,
                "som-grnn: do not train the tool-pose SOM on augmented.csv");
  cmd->add_option("--variant", a->variant,
                  "multi-model: oriented (default) or canonical (reads PRESET_CANON + grasp)")
      ->check(CLI::IsMember({"oriented", "canonical"}));
  cmd->add_flag("--no-action-selection", a->no_action_selection,
                "skip action selection (otherwise run with the 1OUT models)");
  cmd->add_option("--action-features", a->action_features,
                  "preset for action selection (default: the first of --features)");
  cmd->add_option("--executions", a->executions, "executions per tool-pose (default 2)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--executor", a->executor,
                  "who executes the selected actions: replay (the dataset's recorded effects, "
                  "default) or sim (the ODE simulator, as the main experiment)");
  cmd->add_option("--threads", a->threads, "splits evaluated in parallel (0 = all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--json", a->json, "print results.json instead of tables");
  cmd->add_flag("--no-timing", a->no_timing,
                "leave timing_s out of the JSON (then the same seed gives the same bytes)");
  cmd->add_option("--out", a->out, "also write results.json to this file");
  cmd->add_flag("--progress", a->progress, "print a line to stderr per finished split");
  cmd->add_option("--write-synthetic", a->write_synthetic,
                  "write a synthetic dataset (features of --features) to DIR and exit");
  cmd->add_flag("--synthetic-shuffled", a->synthetic_shuffled,
                "with --write-synthetic: effects shuffled across trials (nothing to learn)");
  cmd->callback([=]() { *exit_code = run_learn(*a); });
}

}  // namespace affordflow::cli
