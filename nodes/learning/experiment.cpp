#include "learning/experiment.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "affordflow/common/parallel.h"
#include "learning/dataset_io.h"
#include "learning/random.h"

namespace affordflow::learning {
namespace {

using Clock = std::chrono::steady_clock;

Eigen::MatrixXd select_rows(const Eigen::MatrixXd& m, const std::vector<size_t>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (size_t r = 0; r < rows.size(); ++r)
    out.row(static_cast<Eigen::Index>(r)) = m.row(static_cast<Eigen::Index>(rows[r]));
  return out;
}

/// The dataset preset a method reads for a requested preset name.
std::string feature_column(const ExperimentOptions& o, const std::string& preset) {
  if (o.method == Method::kMultiModel && o.multi_model.variant == MultiModelVariant::kCanonical) {
    return preset + "_CANON";
  }
  return preset;
}

std::string known_presets(const AffordanceDataset& ds) {
  std::string s;
  for (const auto& [name, m] : ds.features) s += (s.empty() ? "" : ", ") + name;
  return s.empty() ? "none" : s;
}

/// Augmented rows whose tool-pose has a trial among `train`.
std::vector<size_t> augmented_rows_for(const AffordanceDataset& ds,
                                       const std::vector<size_t>& train) {
  std::set<std::string> keys;
  for (size_t i : train) keys.insert(tool_pose_key(ds.trials[i]));
  std::vector<size_t> out;
  for (size_t a = 0; a < ds.augmented.size(); ++a) {
    if (keys.count(tool_pose_key(ds.augmented[a]))) out.push_back(a);
  }
  return out;
}

TrainingData training_data(const AffordanceDataset& ds, const std::string& column,
                           const std::vector<size_t>& train, bool with_augmentation) {
  TrainingData d;
  d.features = select_rows(ds.features.at(column), train);
  d.effects = select_rows(ds.effects, train);
  for (size_t i : train) d.info.push_back(ds.trials[i]);
  d.action_values = ds.action_values;
  auto aug = ds.augmented_features.find(column);
  if (with_augmentation && aug != ds.augmented_features.end()) {
    d.augmented = select_rows(aug->second, augmented_rows_for(ds, train));
  } else {
    d.augmented.resize(0, d.features.cols());
  }
  return d;
}

std::string experiment_shape_text(const SomShape& s) {
  return std::to_string(s.rows) + " x " + std::to_string(s.cols);
}

struct Job {
  SplitKind kind = SplitKind::kRandom;
  std::string preset;
  const Split* split = nullptr;
  int run = 0;
};

struct JobOutput {
  RunMetrics metrics;
  Eigen::MatrixXd predicted;
  Eigen::MatrixXd baseline;
  double seconds = 0.0;
};

JobOutput evaluate(const AffordanceDataset& ds, const ExperimentOptions& o, const Job& job,
                   int som_threads) {
  const auto start = Clock::now();
  const std::string column = feature_column(o, job.preset);
  const uint64_t base = derive_seed(o.seed, {static_cast<uint64_t>(job.kind), hash_text(job.preset),
                                             static_cast<uint64_t>(job.run)});
  const uint64_t model_seed = derive_seed(base, {1});
  const uint64_t baseline_seed = derive_seed(base, {2});
  const std::vector<size_t>& test = job.split->test;
  const Eigen::MatrixXd test_features = select_rows(ds.features.at(column), test);
  const Eigen::MatrixXd test_effects = select_rows(ds.effects, test);
  std::vector<TrialInfo> test_info;
  for (size_t i : test) test_info.push_back(ds.trials[i]);

  JobOutput out;
  out.metrics.label = job.split->label;
  out.metrics.test_trials = test.size();
  switch (o.method) {
    case Method::kSomGrnn: {
      SomGrnnOptions so = o.som_grnn;
      so.som_training.threads = som_threads;
      const TrainingData train = training_data(ds, column, job.split->train, so.use_augmentation);
      const SomGrnnModel model = SomGrnnModel::train(train, so, model_seed);
      const SomGrnnModel shuffled = model.with_shuffled_pairing(baseline_seed);
      out.predicted = model.predict(test_features);
      out.baseline = shuffled.predict(test_features);
      out.metrics.extra["sigma"] = model.sigma_search().sigma;
      out.metrics.extra["sigma_bl"] = shuffled.sigma_search().sigma;
      out.metrics.extra["augmented_samples"] = static_cast<double>(train.augmented.rows());
      break;
    }
    case Method::kMultiModel: {
      MultiModelOptions mo = o.multi_model;
      mo.som_training.threads = som_threads;
      const TrainingData train = training_data(ds, column, job.split->train, false);
      const MultiModel model = MultiModel::train(train, mo, model_seed);
      const MultiModel shuffled = model.with_shuffled_categories(baseline_seed);
      out.predicted = model.predict(test_features, test_info);
      out.baseline = shuffled.predict(test_features, test_info);
      out.metrics.extra["categories"] = model.categories();
      out.metrics.extra["quality"] = model.quality();
      break;
    }
    case Method::kEffectCategories: {
      const TrainingData train = training_data(ds, column, job.split->train, false);
      const EffectCategoriesModel model =
          EffectCategoriesModel::train(train, o.effect_categories, model_seed);
      const EffectCategoriesModel shuffled = model.with_shuffled_labels(baseline_seed);
      const std::vector<int> truth = model.categories_of(test_effects);
      const std::vector<int> predicted = model.predict_category(test_features);
      const std::vector<int> predicted_bl = shuffled.predict_category(test_features);
      int correct = 0;
      int correct_bl = 0;
      for (size_t i = 0; i < truth.size(); ++i) {
        correct += predicted[i] == truth[i] ? 1 : 0;
        correct_bl += predicted_bl[i] == truth[i] ? 1 : 0;
      }
      out.predicted = model.predict(test_features);
      out.baseline = shuffled.predict(test_features);
      const double count = std::max<double>(1.0, static_cast<double>(truth.size()));
      out.metrics.extra["accuracy_pct"] = 100.0 * correct / count;
      out.metrics.extra["accuracy_bl_pct"] = 100.0 * correct_bl / count;
      out.metrics.extra["categories"] = model.categories();
      out.metrics.extra["svm_cv_accuracy_pct"] = 100.0 * model.svm_report().cv_accuracy;
      out.metrics.extra["rmse_cm"] = 100.0 * root_mean_square_error(test_effects, out.predicted);
      out.metrics.extra["rmse_bl_cm"] = 100.0 * root_mean_square_error(test_effects, out.baseline);
      break;
    }
  }
  out.metrics.mae_cm = 100.0 * mean_absolute_error(test_effects, out.predicted);
  out.metrics.mae_bl_cm = 100.0 * mean_absolute_error(test_effects, out.baseline);
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

double sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

SplitMetrics aggregate(std::vector<RunMetrics> runs) {
  SplitMetrics m;
  m.runs = static_cast<int>(runs.size());
  std::vector<double> mae;
  std::vector<double> bl;
  std::map<std::string, double> extra_sum;
  for (const auto& r : runs) {
    mae.push_back(r.mae_cm);
    bl.push_back(r.mae_bl_cm);
    for (const auto& [k, v] : r.extra) extra_sum[k] += v;
  }
  for (double v : mae) m.mae_cm += v;
  for (double v : bl) m.mae_bl_cm += v;
  if (m.runs > 0) {
    m.mae_cm /= m.runs;
    m.mae_bl_cm /= m.runs;
    for (const auto& [k, v] : extra_sum) m.extra[k] = v / m.runs;
  }
  m.pi_pct = percentage_improvement(m.mae_cm, m.mae_bl_cm);
  m.mae_cm_std = sample_std(mae);
  m.mae_bl_cm_std = sample_std(bl);
  m.per_run = std::move(runs);
  return m;
}

/// Split names in the thesis's order: RAND, then 1OUT; then LOFO and LOPO.
std::vector<std::string> split_order(const ExperimentResults& r) {
  std::vector<std::string> out;
  for (const char* name : {"RAND", "1OUT", "LOFO", "LOPO"}) {
    if (r.splits.count(name)) out.push_back(name);
  }
  return out;
}

}  // namespace

const char* method_name(Method method) {
  switch (method) {
    case Method::kSomGrnn:
      return "som-grnn";
    case Method::kMultiModel:
      return "multi-model";
    case Method::kEffectCategories:
      return "effect-categories";
  }
  return "som-grnn";
}

bool parse_method(const std::string& text, Method& out) {
  for (Method m : {Method::kSomGrnn, Method::kMultiModel, Method::kEffectCategories}) {
    if (text == method_name(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

std::string check_experiment(const AffordanceDataset& ds, const ExperimentOptions& o) {
  if (std::string e = check_dataset(ds); !e.empty()) return e;
  if (o.features.empty()) return "no feature preset given";
  if (o.splits.empty()) return "no split given";
  for (const std::string& preset : o.features) {
    const std::string column = feature_column(o, preset);
    if (!ds.features.count(column)) {
      std::string e = "features '" + column +
                      "' not in the dataset (its presets: " + known_presets(ds) +
                      "; the columns must be named " + column + "_0, " + column + "_1, ...)";
      if (column != preset) e += "; the canonical multi-model variant reads PRESET_CANON";
      return e;
    }
  }
  if (o.executions < 1) return "executions must be at least 1";
  if (o.runs < 1) return "runs must be at least 1";
  for (SplitKind kind : o.splits) {
    std::vector<Split> splits;
    try {
      splits = make_splits(ds.trials, kind, kind == SplitKind::kRandom ? o.runs : o.tool_runs,
                           o.folds, o.seed);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    for (const Split& s : splits) {
      const std::string where = std::string("split ") + split_name(kind) + " (" + s.label + ")";
      const auto trials = static_cast<int>(s.train.size());
      auto too_few = [&](const std::string& which, const SomShape& shape, int samples,
                         const std::string& what) {
        return std::string(method_name(o.method)) + ": " + which + " has " +
               std::to_string(shape.units()) + " units (" + experiment_shape_text(shape) +
               ") but " + where + " trains it on only " + std::to_string(samples) + " " + what +
               ": fewer samples than SOM units; use a smaller map or more trials";
      };
      if (o.method == Method::kSomGrnn) {
        int tool_pose_samples = trials;
        if (o.som_grnn.use_augmentation) {
          for (const std::string& preset : o.features) {
            if (ds.augmented_features.count(preset)) {
              tool_pose_samples = trials + static_cast<int>(augmented_rows_for(ds, s.train).size());
              break;
            }
          }
        }
        if (tool_pose_samples < o.som_grnn.tool_pose_som.units()) {
          return too_few("the tool-pose SOM", o.som_grnn.tool_pose_som, tool_pose_samples,
                         "feature vectors");
        }
        if (trials < o.som_grnn.affordance_som.units()) {
          return too_few("the affordance SOM", o.som_grnn.affordance_som, trials,
                         "affordance vectors");
        }
      } else if (o.method == Method::kMultiModel) {
        if (trials < o.multi_model.som.units()) {
          return too_few("the tool-pose SOM", o.multi_model.som, trials, "feature vectors");
        }
      }
      if (trials < 2) return where + " has fewer than 2 training trials";
    }
  }
  if (o.action_selection) {
    const std::string af = o.action_features.empty() ? o.features.front() : o.action_features;
    if (std::find(o.features.begin(), o.features.end(), af) == o.features.end()) {
      return "action selection features '" + af + "' are not among the evaluated presets";
    }
  }
  return "";
}

SomGrnnModel train_on_all(const AffordanceDataset& ds, const ExperimentOptions& o,
                          const std::string& preset) {
  if (!ds.features.count(preset)) {
    throw std::invalid_argument("features '" + preset +
                                "' not in the dataset (its presets: " + known_presets(ds) + ")");
  }
  std::vector<size_t> all(ds.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  SomGrnnOptions so = o.som_grnn;
  so.som_training.threads = o.threads;
  const TrainingData data = training_data(ds, preset, all, so.use_augmentation);
  return SomGrnnModel::train(data, so, derive_seed(o.seed, {0xA11, hash_text(preset)}));
}

AffordanceModel train_affordance_model(const AffordanceDataset& ds, const ExperimentOptions& o,
                                       const std::string& preset) {
  const std::string column = feature_column(o, preset);
  if (!ds.features.count(column)) {
    throw std::invalid_argument("features '" + column +
                                "' not in the dataset (its presets: " + known_presets(ds) + ")");
  }
  ModelInfo info;
  info.preset = column;
  info.feature_dim = static_cast<int>(ds.features.at(column).cols());
  info.action = ds.action;
  info.action_values = ds.action_values;
  info.action_unit = ds.action == "drag" ? "deg" : ds.action == "pull" ? "cm" : "";
  info.effect_unit = "m";
  std::set<std::string> seen;
  for (const TrialInfo& t : ds.trials) {
    if (!seen.insert(tool_pose_key(t)).second) continue;
    TrialInfo pose = t;
    pose.trial = 0;
    info.tool_poses.push_back(pose);
  }
  info.dataset_fingerprint = dataset_fingerprint(ds, column);
  info.trials = ds.size();
  info.seed = o.seed;
  info.parameters["method"] = method_name(o.method);
  info.parameters["features"] = preset;
  switch (o.method) {
    case Method::kSomGrnn: {
      const SomGrnnOptions& so = o.som_grnn;
      info.parameters["tool_pose_som"] = experiment_shape_text(so.tool_pose_som);
      info.parameters["affordance_som"] = experiment_shape_text(so.affordance_som);
      info.parameters["lattice"] = lattice_name(so.tool_pose_som.lattice);
      info.parameters["epochs"] = std::to_string(so.som_training.epochs);
      info.parameters["augmentation"] = so.use_augmentation ? "true" : "false";
      return AffordanceModel(std::move(info), train_on_all(ds, o, preset));
    }
    case Method::kMultiModel: {
      MultiModelOptions mo = o.multi_model;
      mo.som_training.threads = o.threads;
      info.parameters["som"] = experiment_shape_text(mo.som);
      info.parameters["lattice"] = lattice_name(mo.som.lattice);
      info.parameters["epochs"] = std::to_string(mo.som_training.epochs);
      info.parameters["variant"] =
          mo.variant == MultiModelVariant::kCanonical ? "canonical" : "oriented";
      std::vector<size_t> all(ds.size());
      for (size_t i = 0; i < all.size(); ++i) all[i] = i;
      const TrainingData data = training_data(ds, column, all, false);
      return AffordanceModel(
          std::move(info),
          MultiModel::train(data, mo, derive_seed(o.seed, {0xA11, hash_text(preset)})));
    }
    case Method::kEffectCategories: {
      info.parameters["k_min"] = std::to_string(o.effect_categories.k_min);
      info.parameters["k_max"] = std::to_string(o.effect_categories.k_max);
      std::vector<size_t> all(ds.size());
      for (size_t i = 0; i < all.size(); ++i) all[i] = i;
      const TrainingData data = training_data(ds, column, all, false);
      return AffordanceModel(std::move(info), EffectCategoriesModel::train(
                                                  data, o.effect_categories,
                                                  derive_seed(o.seed, {0xA12, hash_text(preset)})));
    }
  }
  throw std::invalid_argument(std::string("unknown method ") + method_name(o.method));
}

ExperimentResults run_experiment(const AffordanceDataset& ds, const ExperimentOptions& o) {
  if (std::string e = check_experiment(ds, o); !e.empty()) throw std::invalid_argument(e);
  const auto start = Clock::now();
  ExperimentResults results;
  results.seed = o.seed;
  results.method = o.method;
  results.trials = ds.size();
  results.tool_poses = count_tool_poses(ds.trials);
  results.tools = count_tools(ds.trials);
  results.actions = static_cast<int>(ds.actions());

  std::map<SplitKind, std::vector<Split>> splits;
  for (SplitKind kind : o.splits) {
    splits[kind] = make_splits(ds.trials, kind, kind == SplitKind::kRandom ? o.runs : o.tool_runs,
                               o.folds, o.seed);
  }
  std::vector<Job> jobs;
  for (SplitKind kind : o.splits) {
    for (const std::string& preset : o.features) {
      const auto& list = splits[kind];
      for (size_t s = 0; s < list.size(); ++s) {
        jobs.push_back(Job{kind, preset, &list[s], static_cast<int>(s)});
      }
    }
  }

  int workers = o.threads > 0 ? o.threads
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  workers = std::max(1, std::min<int>(workers, static_cast<int>(jobs.size())));
  const int som_threads = std::max(1, (o.threads > 0 ? o.threads : workers) / workers);
  std::vector<JobOutput> outputs(jobs.size());
  std::atomic<size_t> done{0};
  std::mutex progress_mutex;
  std::atomic<bool> cancelled{false};
  parallel_for(jobs.size(), workers, [&](size_t j) {
    if (cancelled.load() || (o.cancelled && o.cancelled())) {
      cancelled.store(true);
      return;
    }
    outputs[j] = evaluate(ds, o, jobs[j], som_threads);
    if (o.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);  // in order: the count never goes back
      const size_t finished = done.fetch_add(1) + 1;
      o.progress(
          std::string(split_name(jobs[j].kind)) + " " + jobs[j].preset + " " + jobs[j].split->label,
          finished, jobs.size());
    }
  });

  if (cancelled.load()) throw ExperimentCancelled();

  std::map<std::pair<int, std::string>, std::vector<size_t>> by_group;
  for (size_t j = 0; j < jobs.size(); ++j) {
    by_group[{static_cast<int>(jobs[j].kind), jobs[j].preset}].push_back(j);
  }
  for (const auto& [group, list] : by_group) {
    const auto kind = static_cast<SplitKind>(group.first);
    std::vector<RunMetrics> runs;
    double seconds = 0.0;
    for (size_t j : list) {
      runs.push_back(outputs[j].metrics);
      seconds += outputs[j].seconds;
    }
    SplitMetrics m = aggregate(std::move(runs));
    if (o.keep_predictions) {
      for (size_t j : list) {
        const auto& test = jobs[j].split->test;
        for (size_t r = 0; r < test.size(); ++r) {
          TrialPrediction p;
          p.trial = test[r];
          p.run = jobs[j].run;
          p.predicted = outputs[j].predicted.row(static_cast<Eigen::Index>(r)).transpose();
          p.baseline = outputs[j].baseline.row(static_cast<Eigen::Index>(r)).transpose();
          m.predictions.push_back(std::move(p));
        }
      }
    }
    results.splits[split_name(kind)][group.second] = std::move(m);
    results.timing_s[std::string(split_name(kind)) + "/" + group.second] = seconds;
  }

  const bool has_1out =
      std::find(o.splits.begin(), o.splits.end(), SplitKind::kLeaveOneToolOut) != o.splits.end();
  if (o.action_selection && has_1out) {
    if (o.cancelled && o.cancelled()) throw ExperimentCancelled();
    if (o.progress) o.progress("splits done; action selection", jobs.size(), jobs.size());
    const auto as_start = Clock::now();
    ActionSelectionResults as;
    as.features = o.action_features.empty() ? o.features.front() : o.action_features;
    as.executor = o.executor ? o.executor_name : "replay";
    as.executions_per_pose = o.executions;
    const ActionExecutor executor = o.executor ? o.executor : replay_executor(ds);
    std::map<std::string, std::vector<double>> recorded;
    for (size_t i = 0; i < ds.size(); ++i) {
      auto& list = recorded[tool_pose_key(ds.trials[i])];
      for (Eigen::Index k = 0; k < ds.effects.cols(); ++k) {
        list.push_back(ds.effects(static_cast<Eigen::Index>(i), k));
      }
    }
    std::vector<ActionOutcome> outcomes;
    std::vector<ActionOutcome> outcomes_bl;
    for (size_t j = 0; j < jobs.size(); ++j) {
      if (jobs[j].kind != SplitKind::kLeaveOneToolOut || jobs[j].preset != as.features) continue;
      const auto& test = jobs[j].split->test;
      std::map<std::string, std::vector<size_t>> poses;  // key -> positions in `test`
      for (size_t r = 0; r < test.size(); ++r)
        poses[tool_pose_key(ds.trials[test[r]])].push_back(r);
      for (auto& [key, positions] : poses) {
        std::stable_sort(positions.begin(), positions.end(), [&](size_t a, size_t b) {
          return ds.trials[test[a]].trial < ds.trials[test[b]].trial;
        });
        const double threshold = median(recorded[key]);
        for (int e = 0; e < o.executions; ++e) {
          const size_t r = positions[static_cast<size_t>(e) % positions.size()];
          for (int model = 0; model < 2; ++model) {
            const Eigen::MatrixXd& pred = model == 0 ? outputs[j].predicted : outputs[j].baseline;
            const Eigen::VectorXd row = pred.row(static_cast<Eigen::Index>(r)).transpose();
            ActionRequest req;
            req.pose = ds.trials[test[r]];
            req.pose.trial = e;
            req.action_index = best_action(row);
            req.action_value = ds.action_values[static_cast<size_t>(req.action_index)];
            req.execution = e;
            req.seed = derive_seed(o.seed, {0xAC, hash_text(key), static_cast<uint64_t>(e),
                                            static_cast<uint64_t>(model)});
            ActionExecution ex;
            ex.pose = req.pose;
            ex.execution = e;
            ex.baseline_model = model == 1;
            ex.action = req.action_index;
            ex.predicted_effect = row(req.action_index);
            ex.effect = executor(req);
            ex.threshold = threshold;
            ex.success = ex.effect > threshold;
            (model == 0 ? outcomes : outcomes_bl)
                .push_back(ActionOutcome{req.pose.family, ex.effect, threshold});
            as.log.push_back(ex);
          }
        }
      }
    }
    as.total = score_action_selection(outcomes);
    as.baseline = score_action_selection(outcomes_bl);
    as.per_family = score_action_selection_by_family(outcomes);
    as.per_family_baseline = score_action_selection_by_family(outcomes_bl);
    results.action_selection = std::move(as);
    results.timing_s["action_selection"] =
        std::chrono::duration<double>(Clock::now() - as_start).count();
  }
  results.timing_s["total"] = std::chrono::duration<double>(Clock::now() - start).count();
  return results;
}

std::string results_json(const ExperimentResults& r, bool include_timing) {
  using Json = nlohmann::ordered_json;
  Json j;
  j["seed"] = r.seed;
  j["method"] = method_name(r.method);
  j["dataset"] = {{"trials", r.trials},
                  {"tool_poses", r.tool_poses},
                  {"tools", r.tools},
                  {"actions", r.actions}};
  Json splits = Json::object();
  for (const std::string& split : split_order(r)) {
    const auto& presets = r.splits.at(split);
    Json sj = Json::object();
    for (const auto& [preset, m] : presets) {
      Json pj;
      pj["mae_cm"] = m.mae_cm;
      pj["mae_bl_cm"] = m.mae_bl_cm;
      pj["pi_pct"] = m.pi_pct;
      pj["runs"] = m.runs;
      pj["mae_cm_std"] = m.mae_cm_std;
      pj["mae_bl_cm_std"] = m.mae_bl_cm_std;
      for (const auto& [k, v] : m.extra) pj[k] = v;
      Json runs = Json::array();
      for (const auto& run : m.per_run) {
        Json rj{{"label", run.label},
                {"test_trials", run.test_trials},
                {"mae_cm", run.mae_cm},
                {"mae_bl_cm", run.mae_bl_cm}};
        for (const auto& [k, v] : run.extra) rj[k] = v;
        runs.push_back(std::move(rj));
      }
      pj["per_run"] = std::move(runs);
      sj[preset] = std::move(pj);
    }
    splits[split] = std::move(sj);
  }
  j["splits"] = std::move(splits);
  if (r.action_selection) {
    const ActionSelectionResults& a = *r.action_selection;
    Json aj;
    aj["features"] = a.features;
    aj["S_pct"] = a.total.s_pct;
    aj["G_pct"] = a.total.g_pct;
    aj["S_bl_pct"] = a.baseline.s_pct;
    aj["G_bl_pct"] = a.baseline.g_pct;
    aj["goal_pct"] = a.total.goal_pct;
    aj["goal_bl_pct"] = a.baseline.goal_pct;
    aj["trials"] = a.total.trials;
    aj["executions_per_pose"] = a.executions_per_pose;
    aj["executor"] = a.executor;
    Json pf = Json::object();
    for (const auto& [family, s] : a.per_family) {
      const auto bl = a.per_family_baseline.find(family);
      Json fj{
          {"S_pct", s.s_pct}, {"G_pct", s.g_pct}, {"goal_pct", s.goal_pct}, {"trials", s.trials}};
      if (bl != a.per_family_baseline.end()) {
        fj["S_bl_pct"] = bl->second.s_pct;
        fj["G_bl_pct"] = bl->second.g_pct;
        fj["goal_bl_pct"] = bl->second.goal_pct;
      }
      pf[family] = std::move(fj);
    }
    aj["per_family"] = std::move(pf);
    j["action_selection"] = std::move(aj);
  }
  if (include_timing) {
    Json t = Json::object();
    for (const auto& [k, v] : r.timing_s) t[k] = v;
    j["timing_s"] = std::move(t);
  }
  return j.dump(2) + "\n";
}

std::string results_text(const ExperimentResults& r) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s, seed %llu: %zu trials, %zu tool-poses, %zu tools, %d actions\n",
                method_name(r.method), static_cast<unsigned long long>(r.seed), r.trials,
                r.tool_poses, r.tools, r.actions);
  s += line;
  s += "\nprediction (MAE and its shuffled-pairing baseline MAE_BL in cm, PI in %)\n";
  std::snprintf(line, sizeof line, "%-6s %-14s %9s %9s %8s %6s\n", "split", "features", "MAE",
                "MAE_BL", "PI", "runs");
  s += line;
  for (const std::string& split : split_order(r)) {
    for (const auto& [preset, m] : r.splits.at(split)) {
      std::snprintf(line, sizeof line, "%-6s %-14s %9.2f %9.2f %8.1f %6d", split.c_str(),
                    preset.c_str(), m.mae_cm, m.mae_bl_cm, m.pi_pct, m.runs);
      s += line;
      auto acc = m.extra.find("accuracy_pct");
      auto acc_bl = m.extra.find("accuracy_bl_pct");
      if (acc != m.extra.end() && acc_bl != m.extra.end()) {
        std::snprintf(line, sizeof line, "   accuracy %.1f%% (baseline %.1f%%)", acc->second,
                      acc_bl->second);
        s += line;
      }
      s += "\n";
    }
  }
  if (r.action_selection) {
    const ActionSelectionResults& a = *r.action_selection;
    std::snprintf(line, sizeof line,
                  "\naction selection (1OUT models, %s features, %d executions per tool-pose, "
                  "executor %s; BL = shuffled-pairing models)\n",
                  a.features.c_str(), a.executions_per_pose, a.executor.c_str());
    s += line;
    std::snprintf(line, sizeof line, "%-10s %7s %7s %8s %8s %7s\n", "family", "S %", "G %",
                  "S_BL %", "G_BL %", "trials");
    s += line;
    for (const auto& [family, sc] : a.per_family) {
      const auto bl = a.per_family_baseline.at(family);
      std::snprintf(line, sizeof line, "%-10s %7.1f %7.1f %8.1f %8.1f %7d\n", family.c_str(),
                    sc.s_pct, sc.g_pct, bl.s_pct, bl.g_pct, sc.trials);
      s += line;
    }
    std::snprintf(line, sizeof line, "%-10s %7.1f %7.1f %8.1f %8.1f %7d\n", "total", a.total.s_pct,
                  a.total.g_pct, a.baseline.s_pct, a.baseline.g_pct, a.total.trials);
    s += line;
  }
  return s;
}

}  // namespace affordflow::learning
