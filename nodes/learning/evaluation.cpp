#include "learning/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>

#include "io/table_io.h"
#include "learning/random.h"

namespace affordflow::learning {

double mean_absolute_error(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted) {
  if (truth.rows() != predicted.rows() || truth.cols() != predicted.cols()) {
    throw std::invalid_argument("MAE: shapes differ");
  }
  if (truth.size() == 0) return 0.0;
  return (truth - predicted).cwiseAbs().mean();
}

double root_mean_square_error(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted) {
  if (truth.rows() != predicted.rows() || truth.cols() != predicted.cols()) {
    throw std::invalid_argument("RMSE: shapes differ");
  }
  if (truth.size() == 0) return 0.0;
  return std::sqrt((truth - predicted).array().square().mean());
}

double percentage_improvement(double mae, double mae_baseline) {
  if (!(mae_baseline > 0.0)) return 0.0;
  return 100.0 * (mae_baseline - mae) / mae_baseline;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string tool_pose_key(const TrialInfo& info) {
  return info.tool + "|" + format_double(info.phi_deg) + "|" + format_double(info.delta_cm);
}

const char* split_name(SplitKind kind) {
  switch (kind) {
    case SplitKind::kRandom:
      return "RAND";
    case SplitKind::kLeaveOneToolOut:
      return "1OUT";
    case SplitKind::kLeaveOneFamilyOut:
      return "LOFO";
    case SplitKind::kLeaveOnePoseOut:
      return "LOPO";
  }
  return "?";
}

bool parse_split(const std::string& text, SplitKind& out) {
  if (text == "RAND" || text == "rand") {
    out = SplitKind::kRandom;
    return true;
  }
  if (text == "1OUT" || text == "1out") {
    out = SplitKind::kLeaveOneToolOut;
    return true;
  }
  if (text == "LOFO" || text == "lofo") {
    out = SplitKind::kLeaveOneFamilyOut;
    return true;
  }
  if (text == "LOPO" || text == "lopo") {
    out = SplitKind::kLeaveOnePoseOut;
    return true;
  }
  return false;
}

std::vector<Split> make_splits(const std::vector<TrialInfo>& trials, SplitKind kind, int runs,
                               int folds, uint64_t seed) {
  std::vector<Split> out;
  const size_t n = trials.size();
  if (kind == SplitKind::kLeaveOneFamilyOut) {
    std::set<std::string> families;
    for (const auto& t : trials) families.insert(t.family);
    if (families.size() < 2) {
      throw std::invalid_argument(
          "split LOFO leaves one family out for testing, but the dataset has only one family "
          "('" +
          (families.empty() ? std::string() : *families.begin()) +
          "'): LOFO needs at least 2 families");
    }
    for (const std::string& family : families) {
      Split s;
      s.label = family;
      for (size_t i = 0; i < n; ++i) (trials[i].family == family ? s.test : s.train).push_back(i);
      out.push_back(std::move(s));
    }
    return out;
  }
  if (kind == SplitKind::kLeaveOnePoseOut) {
    std::set<std::string> keys;
    for (const auto& t : trials) keys.insert(tool_pose_key(t));
    if (keys.size() < 2)
      throw std::invalid_argument(
          "split LOPO leaves one tool-pose out for testing, but the "
          "dataset has only one tool-pose: LOPO needs at least 2");
    for (const std::string& key : keys) {
      Split s;
      s.label = key;
      for (size_t i = 0; i < n; ++i)
        (tool_pose_key(trials[i]) == key ? s.test : s.train).push_back(i);
      out.push_back(std::move(s));
    }
    return out;
  }
  if (kind == SplitKind::kLeaveOneToolOut) {
    std::set<std::string> names;
    for (const auto& t : trials) names.insert(t.tool);
    if (names.size() < 2) {
      throw std::invalid_argument(
          "split 1OUT leaves one tool out for testing, but the dataset has only one tool ('" +
          (names.empty() ? std::string() : *names.begin()) + "'): 1OUT needs at least 2 tools");
    }
    std::vector<std::string> tools(names.begin(), names.end());
    if (runs > 0 && static_cast<size_t>(runs) < tools.size()) {
      Rng rng(derive_seed(seed, {0x10, 1}));
      shuffle_in_place(tools, rng);
      tools.resize(static_cast<size_t>(runs));
      std::sort(tools.begin(), tools.end());
    }
    for (const std::string& tool : tools) {
      Split s;
      s.label = tool;
      for (size_t i = 0; i < n; ++i) (trials[i].tool == tool ? s.test : s.train).push_back(i);
      out.push_back(std::move(s));
    }
    return out;
  }
  if (folds < 2) throw std::invalid_argument("split RAND needs at least 2 folds");
  if (n < static_cast<size_t>(folds)) {
    throw std::invalid_argument("split RAND with " + std::to_string(folds) +
                                " folds needs at least " + std::to_string(folds) +
                                " trials, the dataset has " + std::to_string(n));
  }
  std::vector<std::string> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = tool_pose_key(trials[i]);
  std::vector<size_t> by_key(n);
  for (size_t i = 0; i < n; ++i) by_key[i] = i;
  std::stable_sort(by_key.begin(), by_key.end(),
                   [&](size_t a, size_t b) { return keys[a] < keys[b]; });
  const int total = std::max(1, runs);
  std::vector<int> fold_of(n);
  for (int s = 0; s < total; ++s) {
    const int partition = s / folds;
    const int fold = s % folds;
    if (fold == 0) {
      // Tool-poses in a random order, each one's trials shuffled, all dealt round-robin with one
      // running counter: a tool-pose's trials land in different folds, and fold sizes differ by
      // at most one.
      Rng rng(derive_seed(seed, {0x20, static_cast<uint64_t>(partition)}));
      std::vector<std::vector<size_t>> groups;
      for (size_t g = 0; g < n;) {
        size_t e = g;
        while (e < n && keys[by_key[e]] == keys[by_key[g]]) ++e;
        groups.emplace_back(by_key.begin() + static_cast<std::ptrdiff_t>(g),
                            by_key.begin() + static_cast<std::ptrdiff_t>(e));
        g = e;
      }
      shuffle_in_place(groups, rng);
      size_t next = uniform_index(rng, static_cast<size_t>(folds));
      for (auto& members : groups) {
        shuffle_in_place(members, rng);
        for (size_t i : members) fold_of[i] = static_cast<int>(next++ % static_cast<size_t>(folds));
      }
    }
    Split sp;
    sp.label = "partition " + std::to_string(partition) + " fold " + std::to_string(fold);
    for (size_t i = 0; i < n; ++i) (fold_of[i] == fold ? sp.test : sp.train).push_back(i);
    if (sp.test.empty() || sp.train.empty()) {
      throw std::invalid_argument(
          "split RAND: " + sp.label + " has an empty " + (sp.test.empty() ? "test" : "training") +
          " set (" + std::to_string(n) + " trials, " + std::to_string(folds) + " folds)");
    }
    out.push_back(std::move(sp));
  }
  return out;
}

ActionExecutor replay_executor(const AffordanceDataset& dataset) {
  // Per tool-pose, its trial rows in trial order.
  auto rows = std::make_shared<std::map<std::string, std::vector<size_t>>>();
  for (size_t i = 0; i < dataset.trials.size(); ++i) {
    (*rows)[tool_pose_key(dataset.trials[i])].push_back(i);
  }
  for (auto& [key, list] : *rows) {
    std::stable_sort(list.begin(), list.end(), [&](size_t a, size_t b) {
      return dataset.trials[a].trial < dataset.trials[b].trial;
    });
  }
  auto effects = std::make_shared<const Eigen::MatrixXd>(dataset.effects);
  return [rows, effects](const ActionRequest& request) -> double {
    auto it = rows->find(tool_pose_key(request.pose));
    if (it == rows->end() || it->second.empty() || request.action_index < 0 ||
        request.action_index >= effects->cols()) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const size_t row = it->second[static_cast<size_t>(request.execution) % it->second.size()];
    return (*effects)(static_cast<Eigen::Index>(row), request.action_index);
  };
}

namespace {

struct ExecutorRegistry {
  std::mutex mutex;
  std::map<std::string, ActionExecutorFactory> factories;
  ExecutorRegistry() {
    factories["replay"] = [](const AffordanceDataset& ds) { return replay_executor(ds); };
  }
};

ExecutorRegistry& executors() {
  static ExecutorRegistry registry;
  return registry;
}

}  // namespace

void register_action_executor(const std::string& name, ActionExecutorFactory factory) {
  ExecutorRegistry& r = executors();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

ActionExecutorFactory find_action_executor(const std::string& name) {
  ExecutorRegistry& r = executors();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.factories.find(name);
  return it == r.factories.end() ? ActionExecutorFactory() : it->second;
}

std::vector<std::string> action_executor_names() {
  ExecutorRegistry& r = executors();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

ActionSelectionScore score_action_selection(const std::vector<ActionOutcome>& outcomes,
                                            int unsuccessful_options) {
  ActionSelectionScore s;
  for (const auto& o : outcomes) {
    ++s.trials;
    if (o.effect > kGoalEffectM) ++s.goals;  // false for NaN (not executable)
    if (o.effect > o.threshold) {
      ++s.successes;
    } else {
      ++s.failures;  // below or at the baseline, or not executable (NaN)
    }
  }
  if (s.trials > 0) {
    s.s_pct = 100.0 * s.successes / s.trials;
    s.g_pct = 100.0 * (s.successes - s.failures * unsuccessful_options) / s.trials;
    s.goal_pct = 100.0 * s.goals / s.trials;
  }
  return s;
}

std::map<std::string, ActionSelectionScore> score_action_selection_by_family(
    const std::vector<ActionOutcome>& outcomes, int unsuccessful_options) {
  std::map<std::string, std::vector<ActionOutcome>> by;
  for (const auto& o : outcomes) by[o.family].push_back(o);
  std::map<std::string, ActionSelectionScore> out;
  for (const auto& [family, list] : by) {
    out[family] = score_action_selection(list, unsuccessful_options);
  }
  return out;
}

int best_action(const Eigen::VectorXd& predicted) {
  Eigen::Index j = 0;
  predicted.maxCoeff(&j);
  return static_cast<int>(j);
}

}  // namespace affordflow::learning
