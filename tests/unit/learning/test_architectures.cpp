#include <gtest/gtest.h>

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "learning/architectures.h"
#include "learning/dataset_io.h"
#include "learning/experiment.h"

namespace affordflow::learning {
namespace {

AffordanceDataset synthetic(bool shuffled, uint64_t seed = 1) {
  SyntheticDatasetOptions o;
  o.augmented_per_pose = 10;
  o.shuffle_effects = shuffled;
  o.canonical_presets = true;
  o.seed = seed;
  return make_synthetic_dataset(o);  // 5 families x 4 tools x 3 grasps x 4 trials = 240
}

/// Small maps and few epochs: the tests check behaviour, not the thesis's figures.
ExperimentOptions small_experiment(Method method) {
  ExperimentOptions o;
  o.method = method;
  o.features = {"BALAN"};
  o.runs = 4;
  o.tool_runs = 6;
  o.seed = 3;
  o.som_grnn.tool_pose_som = SomShape{8, 10, Lattice::kHexagonal};
  o.som_grnn.affordance_som = SomShape{8, 10, Lattice::kHexagonal};
  o.som_grnn.som_training.epochs = 30;
  o.multi_model.som = SomShape{6, 8, Lattice::kHexagonal};
  o.multi_model.som_training.epochs = 30;
  o.effect_categories.svm.log2_c = {1, 5, 9};
  o.effect_categories.svm.log2_gamma = {-7, -4, -1};
  o.effect_categories.svm.refinements = 0;
  return o;
}

TrainingData all_rows(const AffordanceDataset& ds, const std::string& preset) {
  TrainingData d;
  d.features = ds.features.at(preset);
  d.effects = ds.effects;
  d.info = ds.trials;
  const auto aug = ds.augmented_features.find(preset);
  d.augmented =
      aug != ds.augmented_features.end() ? aug->second : Eigen::MatrixXd(0, d.features.cols());
  d.action_values = ds.action_values;
  return d;
}

TEST(SomGrnn, PredictionIsThePrototypeNearestToTheGrnnOutput) {
  const AffordanceDataset ds = synthetic(false);
  SomGrnnOptions o;
  o.tool_pose_som = SomShape{6, 8, Lattice::kHexagonal};
  o.affordance_som = SomShape{5, 6, Lattice::kHexagonal};
  o.som_training.epochs = 20;
  const SomGrnnModel m = SomGrnnModel::train(all_rows(ds, "BALAN"), o, 7);
  EXPECT_EQ(m.x_som().rows(), static_cast<Eigen::Index>(ds.size()));
  EXPECT_GT(m.sigma_search().sigma, 0.0);
  const Eigen::MatrixXd q = ds.features.at("BALAN").topRows(10);
  const Eigen::MatrixXd pred = m.predict(q);
  const Eigen::MatrixX2d coords = m.grnn().predict(m.tool_pose_som().bmu_positions(q));
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    Eigen::Index unit = 0;
    (m.affordance_som().positions().rowwise() - coords.row(i))
        .rowwise()
        .squaredNorm()
        .minCoeff(&unit);
    EXPECT_EQ(pred.row(i), m.affordance_som().prototypes().row(unit));
  }
  // The baseline shares the SOMs and breaks the pairing.
  const SomGrnnModel bl = m.with_shuffled_pairing(8);
  EXPECT_EQ(&bl.tool_pose_som(), &m.tool_pose_som());
  EXPECT_EQ(bl.x_som(), m.x_som());
  EXPECT_NE(bl.y_som(), m.y_som());
  // Too small a dataset for the maps is a clear error.
  o.affordance_som = SomShape{20, 20, Lattice::kHexagonal};
  try {
    SomGrnnModel::train(all_rows(ds, "BALAN"), o, 7);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fewer samples than SOM units"), std::string::npos);
  }
}

TEST(SomGrnnExperiment, LearnsWhenFeaturesDetermineEffects) {
  const ExperimentResults r = run_experiment(synthetic(false), small_experiment(Method::kSomGrnn));
  const SplitMetrics& rand = r.splits.at("RAND").at("BALAN");
  const SplitMetrics& out = r.splits.at("1OUT").at("BALAN");
  EXPECT_EQ(rand.runs, 4);
  EXPECT_EQ(out.runs, 6);
  EXPECT_GT(rand.pi_pct, 30.0) << results_text(r);
  EXPECT_GT(out.pi_pct, 20.0) << results_text(r);
  EXPECT_LT(rand.mae_cm, rand.mae_bl_cm);
  ASSERT_TRUE(r.action_selection);
  EXPECT_GT(r.action_selection->total.s_pct, r.action_selection->baseline.s_pct);
  EXPECT_EQ(r.action_selection->total.trials, 6 * 3 * 2);  // tools x grasps x executions
  EXPECT_EQ(rand.predictions.size(), 4u * 60u);
}

TEST(SomGrnnExperiment, NothingToLearnFromShuffledPairs) {
  const ExperimentResults r = run_experiment(synthetic(true), small_experiment(Method::kSomGrnn));
  EXPECT_LT(std::abs(r.splits.at("RAND").at("BALAN").pi_pct), 10.0) << results_text(r);
  EXPECT_LT(std::abs(r.splits.at("1OUT").at("BALAN").pi_pct), 10.0) << results_text(r);
}

TEST(SomGrnnExperiment, SameSeedSameBytesAnyThreadCount) {
  const AffordanceDataset ds = synthetic(false);
  ExperimentOptions o = small_experiment(Method::kSomGrnn);
  o.runs = 2;
  o.tool_runs = 2;
  o.threads = 1;
  const std::string a = results_json(run_experiment(ds, o), false);
  o.threads = 2;
  const std::string b = results_json(run_experiment(ds, o), false);
  EXPECT_EQ(a, b);
  o.seed = 4;
  EXPECT_NE(a, results_json(run_experiment(ds, o), false));
  EXPECT_NE(a.find("\"mae_cm\""), std::string::npos);
  EXPECT_EQ(a.find("timing_s"), std::string::npos);
}

// A cancel request (a stop of the run) skips the splits not yet begun and throws; the splits
// asked about are each asked once at most, and a run that is never cancelled finishes.
TEST(SomGrnnExperiment, ACancelledExperimentStopsBetweenSplits) {
  const AffordanceDataset ds = synthetic(false);
  ExperimentOptions o = small_experiment(Method::kSomGrnn);
  o.runs = 4;
  o.tool_runs = 2;
  o.threads = 2;
  std::atomic<int> asked{0}, evaluated{0};
  o.progress = [&](const std::string&, size_t, size_t) { ++evaluated; };
  o.cancelled = [&] { return ++asked > 3; };
  EXPECT_THROW(run_experiment(ds, o), ExperimentCancelled);
  EXPECT_LE(evaluated.load(), 3);  // no split began after the first "yes"
  o.cancelled = [] { return false; };
  EXPECT_NO_THROW(run_experiment(ds, o));
}

TEST(MultiModelExperiment, OrientedAndCanonicalBeatTheirBaselines) {
  const AffordanceDataset ds = synthetic(false);
  for (MultiModelVariant variant : {MultiModelVariant::kOriented, MultiModelVariant::kCanonical}) {
    ExperimentOptions o = small_experiment(Method::kMultiModel);
    o.multi_model.variant = variant;
    o.splits = {SplitKind::kRandom};
    const ExperimentResults r = run_experiment(ds, o);
    const SplitMetrics& m = r.splits.at("RAND").at("BALAN");
    EXPECT_GT(m.pi_pct, 10.0) << results_text(r);
    EXPECT_GE(m.extra.at("categories"), 2.0);
  }
}

TEST(MultiModel, CategoriesAndShuffledBaseline) {
  const AffordanceDataset ds = synthetic(false);
  MultiModelOptions o;
  o.som = SomShape{6, 8, Lattice::kHexagonal};
  o.som_training.epochs = 20;
  o.variant = MultiModelVariant::kCanonical;
  const TrainingData d = all_rows(ds, "BALAN_CANON");
  const MultiModel m = MultiModel::train(d, o, 5);
  EXPECT_GE(m.categories(), 2);
  EXPECT_EQ(m.unit_category().size(), 48u);
  const Eigen::MatrixXd p = m.predict(d.features.topRows(12),
                                      std::vector<TrialInfo>(d.info.begin(), d.info.begin() + 12));
  EXPECT_EQ(p.rows(), 12);
  EXPECT_EQ(p.cols(), 8);
  EXPECT_TRUE(p.allFinite());
  const MultiModel bl = m.with_shuffled_categories(6);
  EXPECT_EQ(bl.unit_category(), m.unit_category());
}

TEST(EffectCategoriesExperiment, ClassifiesBetterThanItsBaseline) {
  ExperimentOptions o = small_experiment(Method::kEffectCategories);
  o.splits = {SplitKind::kRandom};
  o.runs = 2;
  const ExperimentResults r = run_experiment(synthetic(false), o);
  const SplitMetrics& m = r.splits.at("RAND").at("BALAN");
  EXPECT_GT(m.extra.at("accuracy_pct"), m.extra.at("accuracy_bl_pct") + 20.0) << results_text(r);
  EXPECT_GT(m.pi_pct, 10.0) << results_text(r);
  EXPECT_GE(m.extra.at("categories"), 2.0);
}

TEST(EffectCategories, CentroidsArePrototypes) {
  const AffordanceDataset ds = synthetic(false);
  EffectCategoriesOptions o;
  o.svm.log2_c = {3};
  o.svm.log2_gamma = {-4};
  o.svm.refinements = 0;
  const EffectCategoriesModel m = EffectCategoriesModel::train(all_rows(ds, "BALAN"), o, 2);
  EXPECT_GE(m.categories(), 2);
  EXPECT_LE(m.categories(), 12);
  const Eigen::MatrixXd p = m.predict(ds.features.at("BALAN").topRows(5));
  const std::vector<int> c = m.predict_category(ds.features.at("BALAN").topRows(5));
  for (int i = 0; i < 5; ++i) EXPECT_EQ(p.row(i), m.centroids().row(c[i]));
}

/// Stands in for the simulator: records every request, and answers 10 cm for the action with
/// the largest recorded mean effect of the tool-pose, 1 cm otherwise.
struct FakeSimulator {
  const AffordanceDataset* ds;
  std::vector<ActionRequest> requests;
  double operator()(const ActionRequest& r) {
    requests.push_back(r);
    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(ds->actions());
    int n = 0;
    for (size_t i = 0; i < ds->size(); ++i) {
      if (tool_pose_key(ds->trials[i]) == tool_pose_key(r.pose)) {
        mean += ds->effects.row(static_cast<Eigen::Index>(i));
        ++n;
      }
    }
    Eigen::Index best = 0;
    mean.maxCoeff(&best);
    return n > 0 && best == r.action_index ? 0.10 : 0.01;
  }
};

TEST(ActionSelectionExperiment, ExecutesThroughTheCallback) {
  const AffordanceDataset ds = synthetic(false);
  ExperimentOptions o = small_experiment(Method::kSomGrnn);
  o.splits = {SplitKind::kLeaveOneToolOut};
  o.tool_runs = 3;
  o.executions = 3;
  auto fake = std::make_shared<FakeSimulator>(FakeSimulator{&ds, {}});
  o.executor = [fake](const ActionRequest& r) { return (*fake)(r); };
  o.executor_name = "fake";
  const ExperimentResults r = run_experiment(ds, o);
  ASSERT_TRUE(r.action_selection);
  const ActionSelectionResults& a = *r.action_selection;
  EXPECT_EQ(a.executor, "fake");
  // 3 tools x 3 grasps x 3 executions, for the model and for its baseline.
  ASSERT_EQ(fake->requests.size(), 54u);
  EXPECT_EQ(a.log.size(), 54u);
  std::set<std::string> poses;
  for (const ActionRequest& q : fake->requests) {
    poses.insert(tool_pose_key(q.pose));
    EXPECT_GE(q.execution, 0);
    EXPECT_LT(q.execution, 3);
    EXPECT_EQ(q.pose.trial, q.execution);
    EXPECT_DOUBLE_EQ(q.action_value, ds.action_values[q.action_index]);
  }
  EXPECT_EQ(poses.size(), 9u);
  // S and G follow from the fake's answers and the tool-poses' medians.
  int successes = 0;
  int trials = 0;
  for (const ActionExecution& e : a.log) {
    if (e.baseline_model) continue;
    ++trials;
    successes += e.effect > e.threshold ? 1 : 0;
    EXPECT_EQ(e.success, e.effect > e.threshold);
  }
  EXPECT_EQ(a.total.trials, trials);
  EXPECT_DOUBLE_EQ(a.total.s_pct, 100.0 * successes / trials);
  EXPECT_DOUBLE_EQ(a.total.g_pct, 100.0 * (successes - (trials - successes)) / trials);
  EXPECT_GT(a.total.s_pct, a.baseline.s_pct);
}

}  // namespace
}  // namespace affordflow::learning
