// The table-cleaning behaviour on small scenes with small synthetic models: it ends on every
// input with an outcome per object (empty tables, objects out of range, tools that afford
// nothing, a model that refuses the features), within its step budget, and the same seed gives
// the same episode. The policies' figures on the default scenes are checked by
// main_experiment_test.sh with the main experiment's model.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "features/omsegi.h"
#include "learning/architectures.h"
#include "learning/model.h"
#include "table_cleaning.h"

namespace affordflow::sim {
namespace {

/// A SOM-GRNN over random BALAN-length features whose every prediction is `effect` metres in
/// every drag direction; `extra_features` > 0 makes it read vectors that long (it then refuses
/// the BALAN features the robot computes).
std::shared_ptr<const learning::AffordanceModel> constant_model(double effect,
                                                                int extra_features = 0) {
  OmsEgiSpec spec;
  omsegi_preset("BALAN", &spec);
  const int dim = static_cast<int>(omsegi_length(spec)) + extra_features;
  learning::TrainingData data;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 30;
  data.features.resize(n, dim);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < dim; ++k) data.features(i, k) = u(rng);
  data.effects = Eigen::MatrixXd::Constant(n, 8, effect);
  data.action_values = {0, 45, 90, 135, 180, 225, 270, 315};
  for (int i = 0; i < n; ++i) data.info.push_back({"t", "f", 0.0, 0.0, i});
  data.augmented.resize(0, dim);
  learning::SomGrnnOptions o;
  o.tool_pose_som = {3, 3, learning::Lattice::kHexagonal};
  o.affordance_som = {3, 3, learning::Lattice::kHexagonal};
  o.som_training.epochs = 5;
  learning::ModelInfo info;
  info.architecture = "som-grnn";
  info.preset = "BALAN";
  info.feature_dim = dim;
  info.action_values = data.action_values;
  info.action_unit = "deg";
  return std::make_shared<learning::AffordanceModel>(info,
                                                     learning::SomGrnnModel::train(data, o, 1));
}

CleaningOptions fast_options() {
  CleaningOptions o;
  o.turns = 1;  // one prediction per tool-pose: the synthetic model's are all alike anyway
  return o;
}

std::unique_ptr<ToolKnowledge> knowledge(std::shared_ptr<const learning::AffordanceModel> m,
                                         const CleaningOptions& o) {
  return std::make_unique<ToolKnowledge>(std::vector<ToolModel>{make_tool("rake", 0)}, m, o, 8, 2);
}

TableObject cube(double x, double y) {
  TableObject t;
  t.shape = "cube";
  t.xy = {x, y};
  return t;
}

TEST(TableCleaning, TheCostFollowsTheZonesPriority) {
  const TableZones z;
  const double take = cleaning_cost(z, {-0.25, -0.25}, 0.15);
  const double push = cleaning_cost(z, {-0.25, 0.15}, 0.15);
  const double left = cleaning_cost(z, {-0.50, -0.20}, 0.15);
  const double right = cleaning_cost(z, {-0.50, 0.15}, 0.15);
  EXPECT_LT(take, push);
  EXPECT_LT(push, left);
  EXPECT_LT(left, right);
  EXPECT_LT(right, cleaning_cost(z, {-0.65, 0.0}, 0.15));
  EXPECT_LT(left, cleaning_cost(z, {-0.58, -0.20}, 0.15)) << "farther costs more";
  EXPECT_LT(take, cleaning_cost(z, {-0.40, -0.25}, 0.15)) << "just inside the split costs more";
  CleaningPolicy p;
  EXPECT_TRUE(parse_policy("random_action", &p));
  EXPECT_EQ(p, CleaningPolicy::kRandomAction);
  EXPECT_FALSE(parse_policy("greedy", &p));
}

TEST(TableCleaning, AnEmptyTableEndsAtOnce) {
  const CleaningOptions o = fast_options();
  const auto k = knowledge(constant_model(0.12), o);
  const EpisodeResult r = run_cleaning_episode({}, CleaningPolicy::kSelection, 0, 1, *k, o);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_EQ(r.actions, 0);
  EXPECT_FALSE(r.budget_exhausted);
}

TEST(TableCleaning, ObjectsOutOfRangeGetHelpAndNoAction) {
  const CleaningOptions o = fast_options();
  const auto k = knowledge(constant_model(0.12), o);
  for (CleaningPolicy p : {CleaningPolicy::kSelection, CleaningPolicy::kRandomAction}) {
    const EpisodeResult r =
        run_cleaning_episode({cube(-0.72, 0.0), cube(-0.30, 0.33)}, p, 0, 1, *k, o);
    EXPECT_EQ(r.actions, 0) << policy_name(p);
    EXPECT_EQ(r.help_requests, 2) << policy_name(p);
    EXPECT_EQ(r.outcome, (std::vector<std::string>{"help", "help"})) << policy_name(p);
  }
}

TEST(TableCleaning, ToolsThatAffordNothingEndInHelp) {
  // Every tool-pose is predicted to move nothing: selection asks for no tool, handover asks as
  // often as it may; both ask for help with the far object and clear the near one.
  CleaningOptions o = fast_options();
  const auto k = knowledge(constant_model(0.0), o);
  const std::vector<TableObject> scene = {cube(-0.50, -0.20), cube(-0.30, -0.25)};
  const EpisodeResult s = run_cleaning_episode(scene, CleaningPolicy::kSelection, 0, 1, *k, o);
  EXPECT_EQ(s.outcome, (std::vector<std::string>{"help", "cleared"}));
  EXPECT_EQ(s.tool_requests, 0);
  const EpisodeResult h = run_cleaning_episode(scene, CleaningPolicy::kHandover, 0, 1, *k, o);
  EXPECT_EQ(h.outcome, (std::vector<std::string>{"help", "cleared"}));
  EXPECT_EQ(h.tool_requests, o.tool_requests_per_target);
}

TEST(TableCleaning, AModelThatRefusesTheFeaturesEndsInHelpWithTheReason) {
  const CleaningOptions o = fast_options();
  const auto k = knowledge(constant_model(0.12, 5), o);
  const EpisodeResult r =
      run_cleaning_episode({cube(-0.50, -0.20)}, CleaningPolicy::kSelection, 0, 1, *k, o);
  EXPECT_EQ(r.outcome, (std::vector<std::string>{"help"}));
  ASSERT_FALSE(r.steps.empty());
  EXPECT_NE(r.steps.back().reason.find("refuses the features"), std::string::npos)
      << r.steps.back().reason;
}

TEST(TableCleaning, TheStepBudgetEndsAnEpisode) {
  CleaningOptions o = fast_options();
  o.steps_per_object = 1;  // 1 x 3 + 2 steps for three objects that need two or more each
  const auto k = knowledge(constant_model(0.12), o);
  const EpisodeResult r =
      run_cleaning_episode({cube(-0.55, 0.15), cube(-0.55, -0.05), cube(-0.55, -0.25)},
                           CleaningPolicy::kRandomAction, 0, 1, *k, o);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_LE(r.actions, 5);
  int budget = 0;
  for (const auto& out : r.outcome) budget += out == "budget";
  EXPECT_GT(budget, 0);
}

TEST(TableCleaning, TheSameSeedGivesTheSameEpisode) {
  const CleaningOptions o = fast_options();
  const auto k = knowledge(constant_model(0.12), o);
  const std::vector<TableObject> scene = {cube(-0.50, -0.20), cube(-0.30, 0.15),
                                          cube(-0.30, -0.25)};
  const EpisodeResult a = run_cleaning_episode(scene, CleaningPolicy::kHandover, 0, 4, *k, o);
  const EpisodeResult b = run_cleaning_episode(scene, CleaningPolicy::kHandover, 0, 4, *k, o);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].action, b.steps[i].action);
    EXPECT_EQ(a.steps[i].seen_xy, b.steps[i].seen_xy);
    for (size_t j = 0; j < scene.size(); ++j)
      EXPECT_TRUE(
          a.steps[i].positions[j] == b.steps[i].positions[j] ||
          (std::isnan(a.steps[i].positions[j].x()) && std::isnan(b.steps[i].positions[j].x())));
  }
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_GT(a.actions, 0);
}

}  // namespace
}  // namespace affordflow::sim
