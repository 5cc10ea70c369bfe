// Learning nodes over the plain algorithms of nodes/learning:
//
//   dataset_source      -> dataset (Dataset)            reads a dataset directory or trials CSV
//   dataset_sink        dataset (Dataset) ->            writes trials.csv, augmented.csv,
//   dataset.json records_to_dataset  trials (Record, collect), augmented (Record, collect,
//   optional)
//                       -> dataset (Dataset)            rows with the dataset columns -> a dataset
//   learn_affordances   dataset (Dataset) -> metrics (Record), action_selection (Record)
//                       runs an experiment (architecture x presets x splits, baselines, action
//                       selection) and writes results.json
#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/record.h"
#include "io/table_io.h"
#include "learning/dataset_io.h"
#include "learning/experiment.h"
#include "learning/learn_config.h"
#include "learning/report.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;
using namespace learning;

struct DatasetSourceParams {
  std::string path;
  template <class V>
  void visit(V& v) {
    v("path", path,
      "dataset directory (trials.csv, optional augmented.csv and dataset.json) or a trials CSV "
      "file (relative to the graph file)",
      non_empty());
  }
};

class DatasetSource : public Node {
 public:
  static constexpr const char* kType = "dataset_source";
  using Params = DatasetSourceParams;

  struct Ports {
    OutputPort<AffordanceDataset> dataset;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Reads an affordance dataset (per trial: tool, family, phi deg, delta cm, trial, "
        "eff_0.. in metres, feature presets P_0..) and emits it once.");
    return {d.output<AffordanceDataset>("dataset", "the whole dataset, one packet")};
  }

  DatasetSource(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    DatasetReadResult r = read_dataset(env.read_path(p_.path));
    if (!r.error.empty()) return Status::Error(r.error);
    dataset_ = std::make_shared<const AffordanceDataset>(std::move(r.dataset));
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (dataset_ && !ctx.stop_requested()) ctx.emit(ports_.dataset, dataset_, 0);
    dataset_.reset();
    ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::shared_ptr<const AffordanceDataset> dataset_;
};

struct DatasetSinkParams {
  std::string path = "dataset";
  template <class V>
  void visit(V& v) {
    v("path", path, "directory to write (relative to the run directory)", non_empty().written());
  }
};

class DatasetSink : public Node {
 public:
  static constexpr const char* kType = "dataset_sink";
  using Params = DatasetSinkParams;

  struct Ports {
    InputPort<AffordanceDataset> dataset;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Writes every dataset it receives as trials.csv (+ augmented.csv) and dataset.json in "
        "a directory; a later dataset overwrites an earlier one.");
    return {d.input<AffordanceDataset>("dataset", "dataset to write")};
  }

  DatasetSink(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    dir_ = env.write_path(p_.path);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.dataset)) return Status::Ok();
    const std::string e = write_dataset(ctx.get(ports_.dataset), dir_);
    return e.empty() ? Status::Ok() : Status::Error(e);
  }

 private:
  Params p_;
  Ports ports_;
  std::string dir_;
};

struct RecordsToDatasetParams {
  std::string action = "drag";
  std::vector<double> action_values;
  template <class V>
  void visit(V& v) {
    v("action", action, "name of the action the effect columns belong to", non_empty());
    v("action_values", action_values,
      "the action parameter of each effect column eff_k (drag: theta in degrees); empty = K "
      "directions evenly spaced from 0");
  }
};

/// Gathers Records (rows with the dataset CSV's columns) into a table.
std::string table_of(const std::vector<Packet>& packets, const char* port, TableReadResult& t) {
  for (const Packet& p : packets) {
    const Record& r = p.get<Record>();
    if (std::string e = check_record_columns(t.columns, r); !e.empty()) {
      return std::string(port) + ": " + e;
    }
    if (!t.columns) t.columns = r.columns;
    t.rows.push_back(r.values);
  }
  if (!t.columns) t.columns = std::make_shared<const std::vector<std::string>>();
  return "";
}

class RecordsToDataset : public Node {
 public:
  static constexpr const char* kType = "records_to_dataset";
  using Params = RecordsToDatasetParams;

  struct Ports {
    InputPort<Record> trials;
    InputPort<Record> augmented;
    OutputPort<AffordanceDataset> dataset;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Collects trial records (columns tool, family, phi, delta, trial, eff_0.., P_0..) and "
        "optional augmented feature records (tool, family, phi, delta, sample, P_0..) into one "
        "dataset at the end of the streams.");
    return {d.input<Record>("trials", "one record per trial").make_collect(),
            d.input<Record>("augmented", "augmented feature vectors (tool-pose SOM only)")
                .make_collect()
                .make_optional(),
            d.output<AffordanceDataset>("dataset", "the collected dataset")};
  }

  RecordsToDataset(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    TableReadResult trials;
    if (std::string e = table_of(ctx.collected(ports_.trials), "trials", trials); !e.empty()) {
      return Status::Error(e);
    }
    TableReadResult augmented;
    const std::vector<Packet>& aug = ctx.collected(ports_.augmented);
    if (std::string e = table_of(aug, "augmented", augmented); !e.empty()) {
      return Status::Error(e);
    }
    DatasetReadResult r = dataset_from_tables(trials, aug.empty() ? nullptr : &augmented, "trials",
                                              "augmented", p_.action, p_.action_values);
    if (!r.error.empty()) return Status::Error(r.error);
    ctx.emit(ports_.dataset, std::make_shared<const AffordanceDataset>(std::move(r.dataset)));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
};

/// The experiment's configuration (learn_config.h, shared with `affordflow learn`) and where
/// its results go.
struct LearnParams : LearnConfig {
  std::string results = "results.json";
  std::string report;
  std::string title;
  std::string models;
  std::vector<std::string> setup;

  template <class V>
  void visit(V& v) {
    LearnConfig::visit(v);
    v("setup", setup,
      "the run's set-up as key=value entries (tools, models, effect, tilt, observation_deg), "
      "listed in report.md and read by its comparison with the thesis's set-up");
    v("results", results, "results JSON file (relative to the run directory); empty = none",
      written_path());
    v("report", report,
      "directory for report.md and the pictures (relative to the run directory, '.' = the run "
      "directory itself); empty = no report",
      written_path());
    v("title", title, "title of report.md; empty = \"Affordance learning report\"");
    v("models", models,
      "directory for the models trained on every trial, one model directory per preset "
      "(relative to the run directory); empty = none",
      written_path());
  }

  std::string validate() const {
    if (std::string e = LearnConfig::validate(); !e.empty()) return e;
    return "";
  }
};

class LearnAffordances : public Node {
 public:
  static constexpr const char* kType = "learn_affordances";
  using Params = LearnParams;

  struct Ports {
    InputPort<AffordanceDataset> dataset;
    OutputPort<Record> metrics;
    OutputPort<Record> action_selection;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Trains and evaluates an affordance architecture on a dataset: every model beside its "
        "shuffled-pairing baseline over RAND / 1OUT splits, then action selection (S, G) with "
        "the 1OUT models; writes results.json.");
    return {
        d.input<AffordanceDataset>("dataset", "the gathered dataset"),
        d.output<Record>("metrics",
                         "one per split and preset: split, features, mae_cm, mae_bl_cm, pi_pct, "
                         "runs"),
        d.output<Record>("action_selection",
                         "one per family and a total: family, S_pct, G_pct, S_bl_pct, G_bl_pct, "
                         "trials")};
  }

  LearnAffordances(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    results_path_ = p_.results.empty() ? std::string() : env.write_path(p_.results);
    report_dir_ = p_.report.empty() ? std::string() : env.write_path(p_.report);
    models_dir_ = p_.models.empty() ? std::string() : env.write_path(p_.models);
    title_ = p_.title.empty() ? std::string("Affordance learning report") : p_.title;
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.dataset)) return Status::Ok();
    const AffordanceDataset& ds = ctx.get(ports_.dataset);
    ExperimentOptions o = p_.to_options();
    o.keep_predictions = !p_.report.empty();  // the report plots the test predictions
    o.progress = [&ctx](const std::string& what, size_t done, size_t total) {
      ctx.report_progress(what, total ? static_cast<double>(done) / total : 1.0);
    };
    // A stop request (Ctrl-C, SIGTERM) ends the learning between splits, before any result is
    // written: an interrupted run has no results rather than partial ones (a stop while the
    // models are saved keeps those saved so far).
    o.cancelled = [&ctx] { return ctx.stop_requested(); };
    ExperimentResults r;
    try {
      p_.with_executor(ds, o);
      r = run_experiment(ds, o);
    } catch (const ExperimentCancelled&) {
      return Status::Ok();
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    if (!results_path_.empty()) {
      const fs::path parent = fs::path(results_path_).parent_path();
      std::error_code ec;
      if (!parent.empty()) fs::create_directories(parent, ec);
      std::ofstream out(results_path_, std::ios::binary | std::ios::trunc);
      out << results_json(r);
      if (!out) return Status::Error(results_path_ + ": write failed");
    }
    if (!report_dir_.empty()) {
      if (Status s = write_report_files(ds, o, r); !s.ok()) return s;
    }
    if (!models_dir_.empty()) {
      for (size_t i = 0; i < o.features.size(); ++i) {
        if (ctx.stop_requested()) return Status::Ok();
        const std::string& preset = o.features[i];
        ctx.report_progress("saving the " + preset + " model",
                            static_cast<double>(i) / static_cast<double>(o.features.size()));
        try {
          const AffordanceModel model = train_affordance_model(ds, o, preset);
          const std::string dir = (fs::path(models_dir_) / preset).string();
          if (std::string e = save_model(model, dir); !e.empty()) return Status::Error(e);
        } catch (const std::exception& e) {
          return Status::Error(std::string("models: ") + e.what());
        }
      }
    }
    emit_records(ctx, r);
    return Status::Ok();
  }

 private:
  Status write_report_files(const AffordanceDataset& ds, const ExperimentOptions& o,
                            const ExperimentResults& r) const {
    try {
      ReportContext rc;
      rc.title = title_;
      const SomShape& a = o.som_grnn.tool_pose_som;
      rc.settings.push_back(
          std::string("SOMs ") + std::to_string(a.rows) + " x " + std::to_string(a.cols) + " " +
          lattice_name(a.lattice) + ", " + std::to_string(p_.epochs) + " batch epochs" +
          (o.method == Method::kSomGrnn
               ? std::string(", tool-pose SOM trained ") +
                     (p_.augmentation && !ds.augmented.empty() ? "with" : "without") +
                     " the augmented feature vectors"
               : std::string()));
      rc.settings.push_back(
          "RAND: " + std::to_string(p_.runs) + " runs of " + std::to_string(p_.folds) +
          "-fold splits; 1OUT: " +
          (p_.tool_runs > 0 ? std::to_string(p_.tool_runs) : std::string("every")) +
          " tool(s) held out in turn" +
          (std::find(o.splits.begin(), o.splits.end(), SplitKind::kLeaveOneFamilyOut) !=
                   o.splits.end()
               ? std::string("; LOFO: every family held out in turn")
               : std::string()) +
          (std::find(o.splits.begin(), o.splits.end(), SplitKind::kLeaveOnePoseOut) !=
                   o.splits.end()
               ? std::string("; LOPO: every tool-pose held out in turn")
               : std::string()));
      for (const std::string& kv : p_.setup) {
        const size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          return Status::Error("setup entry '" + kv + "' is not key=value");
        rc.setup[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
      if (!rc.setup.empty()) {
        std::string line = "set-up:";
        for (const auto& [k, v] : rc.setup) line += " " + k + " " + v + ",";
        line.back() = ' ';
        while (!line.empty() && line.back() == ' ') line.pop_back();
        rc.settings.push_back(line);
      }
      rc.settings.push_back("results.json holds every figure of this report");
      SomGrnnModel model;
      const std::string preset = o.action_features.empty() ? o.features.front() : o.action_features;
      if (o.method == Method::kSomGrnn) {
        model = train_on_all(ds, o, preset);
        rc.model = &model;
        rc.model_features = preset;
      }
      write_report(r, ds, rc, report_dir_);
    } catch (const std::exception& e) {
      return Status::Error(std::string("report: ") + e.what());
    }
    return Status::Ok();
  }

  void emit_records(ProcessContext& ctx, const ExperimentResults& r) {
    auto metric_columns = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"split", "features", "mae_cm", "mae_bl_cm", "pi_pct", "runs"});
    int64_t ts = 0;
    for (const char* split : {"RAND", "1OUT", "LOFO", "LOPO"}) {
      if (!r.splits.count(split)) continue;
      for (const auto& [preset, m] : r.splits.at(split)) {
        auto rec = std::make_shared<Record>();
        rec->columns = metric_columns;
        rec->values = {std::string(split), preset,   m.mae_cm,
                       m.mae_bl_cm,        m.pi_pct, int64_t{m.runs}};
        ctx.emit(ports_.metrics, std::move(rec), ts++);
      }
    }
    if (!r.action_selection) return;
    auto as_columns = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"family", "S_pct", "G_pct", "S_bl_pct", "G_bl_pct", "trials"});
    const ActionSelectionResults& a = *r.action_selection;
    ts = 0;
    auto emit_row = [&](const std::string& family, const ActionSelectionScore& s,
                        const ActionSelectionScore& bl) {
      auto rec = std::make_shared<Record>();
      rec->columns = as_columns;
      rec->values = {family, s.s_pct, s.g_pct, bl.s_pct, bl.g_pct, int64_t{s.trials}};
      ctx.emit(ports_.action_selection, std::move(rec), ts++);
    };
    for (const auto& [family, s] : a.per_family)
      emit_row(family, s, a.per_family_baseline.at(family));
    emit_row("total", a.total, a.baseline);
  }

  Params p_;
  Ports ports_;
  std::string results_path_;
  std::string report_dir_;
  std::string models_dir_;
  std::string title_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(DatasetSource);
AFFORDFLOW_REGISTER_NODE(DatasetSink);
AFFORDFLOW_REGISTER_NODE(RecordsToDataset);
AFFORDFLOW_REGISTER_NODE(LearnAffordances);

}  // namespace affordflow
