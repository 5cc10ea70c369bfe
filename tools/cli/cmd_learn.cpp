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
#include "cli/param_options.h"
#include "learning/dataset_io.h"
#include "learning/experiment.h"
#include "learning/learn_config.h"

namespace affordflow::cli {

namespace {

using namespace affordflow::learning;

/// What only the command has; the experiment's parameters are LearnConfig's (param_options.h).
struct LearnArgs {
  ParamOptions<LearnConfig> config;
  std::string dataset;
  std::string som;
  bool json = false;
  bool no_timing = false;
  std::string out;
  std::string save_model;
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
  std::string error;
  LearnConfig config = a.config.resolve(&error);
  if (!error.empty()) {
    std::cerr << "error: " << error << "\n";
    return 2;
  }
  if (!a.som.empty()) {
    if (!parse_shape(a.som, config.som_rows, config.som_cols)) {
      std::cerr << "error: --som: expected ROWSxCOLS (e.g. 15x20), got '" << a.som << "'\n";
      return 2;
    }
  }
  if (!a.write_synthetic.empty()) {
    SyntheticDatasetOptions so;
    so.seed = static_cast<uint64_t>(config.seed);
    so.presets = config.features;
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
  ExperimentOptions o = config.to_options();
  o.keep_predictions = false;
  if (a.progress)
    o.progress = [](const std::string& what, size_t done, size_t total) {
      std::cerr << "done: " << what << " (" << done << "/" << total << ")\n";
    };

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
    config.with_executor(r.dataset, o);
    results = run_experiment(r.dataset, o);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (!a.save_model.empty()) {
    for (const std::string& preset : o.features) {
      try {
        const AffordanceModel model = train_affordance_model(r.dataset, o, preset);
        const std::string dir = a.save_model + "/" + preset;
        if (std::string e = save_model(model, dir); !e.empty()) {
          std::cerr << "error: " << e << "\n";
          return 1;
        }
        std::cerr << "saved the " << preset << " model (trained on all " << r.dataset.size()
                  << " trials) to " << dir << "\n";
      } catch (const std::exception& e) {
        std::cerr << "error: --save-model: " << e.what() << "\n";
        return 1;
      }
    }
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
  // The experiment's options are the learn_affordances node's parameters.
  a->config.add_to(cmd, {{"splits", "--split"}});
  cmd->add_option("--som", a->som, "SOM lattice ROWSxCOLS: --som-rows and --som-cols at once");
  cmd->add_flag("--json", a->json, "print results.json instead of tables");
  cmd->add_flag("--no-timing", a->no_timing,
                "leave timing_s out of the JSON (then the same seed gives the same bytes)");
  cmd->add_option("--out", a->out, "also write results.json to this file");
  cmd->add_option("--save-model", a->save_model,
                  "also train each preset's model on every trial and save it to DIR/PRESET "
                  "(som-grnn, multi-model; read by affordflow predict and predict_affordance)");
  cmd->add_flag("--progress", a->progress, "print a line to stderr per finished split");
  cmd->add_option("--write-synthetic", a->write_synthetic,
                  "write a synthetic dataset (features of --features) to DIR and exit");
  cmd->add_flag("--synthetic-shuffled", a->synthetic_shuffled,
                "with --write-synthetic: effects shuffled across trials (nothing to learn)");
  cmd->callback([=]() { *exit_code = run_learn(*a); });
}

}  // namespace affordflow::cli
