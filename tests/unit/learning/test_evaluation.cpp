#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "learning/dataset_io.h"
#include "learning/evaluation.h"

namespace affordflow::learning {
namespace {

TEST(Metrics, MaeRmseAndPi) {
  Eigen::MatrixXd truth(2, 2);
  truth << 1, 2, 3, 4;
  Eigen::MatrixXd pred(2, 2);
  pred << 1.5, 2, 2, 4;
  EXPECT_DOUBLE_EQ(mean_absolute_error(truth, pred), 0.375);
  EXPECT_DOUBLE_EQ(root_mean_square_error(truth, pred), std::sqrt(1.25 / 4.0));
  // The thesis's Table 6.4.1, RAND BALAN: MAE 2.77, MAE_BL 5.00 -> PI 44.6%.
  EXPECT_NEAR(percentage_improvement(2.77, 5.00), 44.6, 1e-9);
  EXPECT_DOUBLE_EQ(percentage_improvement(3.0, 3.0), 0.0);
  EXPECT_DOUBLE_EQ(percentage_improvement(1.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(percentage_improvement(0.0, 2.0), 100.0);
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
}

TEST(ActionSelection, SuccessRateAndGamblingScoreByHand) {
  // rake: 3 of 4 above the baseline; hook: 1 of 2, one at exactly the baseline (a failure);
  // stick: one action could not be executed (NaN: a failure).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ActionOutcome> outcomes = {
      {"rake", 0.12, 0.05}, {"rake", 0.09, 0.05}, {"rake", 0.06, 0.05}, {"rake", 0.01, 0.05},
      {"hook", 0.07, 0.04}, {"hook", 0.04, 0.04}, {"stick", nan, 0.02}, {"stick", 0.03, 0.02}};
  const ActionSelectionScore total = score_action_selection(outcomes);
  EXPECT_EQ(total.trials, 8);
  EXPECT_EQ(total.successes, 5);
  EXPECT_EQ(total.failures, 3);
  EXPECT_DOUBLE_EQ(total.s_pct, 62.5);                 // 5 / 8
  EXPECT_DOUBLE_EQ(total.g_pct, 100.0 * (5 - 3) / 8);  // (ST - UT * 1) / T = 25%
  const auto by = score_action_selection_by_family(outcomes);
  ASSERT_EQ(by.size(), 3u);
  EXPECT_DOUBLE_EQ(by.at("rake").s_pct, 75.0);
  EXPECT_DOUBLE_EQ(by.at("rake").g_pct, 50.0);
  EXPECT_DOUBLE_EQ(by.at("hook").s_pct, 50.0);
  EXPECT_DOUBLE_EQ(by.at("hook").g_pct, 0.0);
  EXPECT_DOUBLE_EQ(by.at("stick").g_pct, 0.0);
  // A perfect selector: G = 100; always wrong: G = -100; two unsuccessful options weigh double.
  EXPECT_DOUBLE_EQ(score_action_selection({{"a", 1, 0}, {"a", 1, 0}}).g_pct, 100.0);
  EXPECT_DOUBLE_EQ(score_action_selection({{"a", 0, 1}}).g_pct, -100.0);
  EXPECT_DOUBLE_EQ(score_action_selection({{"a", 1, 0}, {"a", 0, 1}, {"a", 1, 0}}, 2).g_pct, 0.0);
  EXPECT_EQ(score_action_selection({}).trials, 0);
  // The goal accuracy counts moves of more than 5 cm, whatever the baseline: rake 0.12, 0.09,
  // 0.06 and hook 0.07 of the 8 (NaN is no move).
  EXPECT_EQ(total.goals, 4);
  EXPECT_DOUBLE_EQ(total.goal_pct, 50.0);
  EXPECT_DOUBLE_EQ(by.at("stick").goal_pct, 0.0);
  EXPECT_DOUBLE_EQ(score_action_selection({{"a", 0.05, 0}}).goal_pct, 0.0);  // not more than
  Eigen::VectorXd p(4);
  p << 0.1, 0.3, 0.3, 0.2;
  EXPECT_EQ(best_action(p), 1);
}

std::vector<TrialInfo> grid_trials(int tools, int poses, int trials) {
  std::vector<TrialInfo> out;
  for (int t = 0; t < tools; ++t)
    for (int p = 0; p < poses; ++p)
      for (int r = 0; r < trials; ++r) {
        TrialInfo i;
        i.tool = "tool" + std::to_string(t);
        i.family = t % 2 ? "hook" : "rake";
        i.phi_deg = -90.0 + 90.0 * p;
        i.trial = r;
        out.push_back(i);
      }
  return out;
}

TEST(Splits, RandIsStratifiedKFold) {
  const auto trials = grid_trials(5, 3, 4);
  const std::vector<Split> splits = make_splits(trials, SplitKind::kRandom, 8, 4, 3);
  ASSERT_EQ(splits.size(), 8u);
  for (int partition = 0; partition < 2; ++partition) {
    std::multiset<size_t> tested;
    for (int f = 0; f < 4; ++f) {
      const Split& s = splits[partition * 4 + f];
      EXPECT_EQ(s.train.size() + s.test.size(), trials.size());
      EXPECT_EQ(s.test.size(), 15u);  // one trial of each of the 15 tool-poses
      std::set<std::string> poses;
      for (size_t i : s.test) poses.insert(tool_pose_key(trials[i]));
      EXPECT_EQ(poses.size(), 15u);
      tested.insert(s.test.begin(), s.test.end());
    }
    EXPECT_EQ(tested.size(), trials.size());
    EXPECT_EQ(std::set<size_t>(tested.begin(), tested.end()).size(), trials.size());
  }
  EXPECT_NE(splits[0].test, splits[4].test);  // a fresh partition
  const auto again = make_splits(trials, SplitKind::kRandom, 8, 4, 3);
  for (size_t s = 0; s < splits.size(); ++s) EXPECT_EQ(splits[s].test, again[s].test);
}

TEST(Splits, LeaveOneToolOutHoldsOutEveryGraspOfATool) {
  const auto trials = grid_trials(4, 3, 2);
  const std::vector<Split> splits = make_splits(trials, SplitKind::kLeaveOneToolOut, 0, 4, 1);
  ASSERT_EQ(splits.size(), 4u);
  for (const Split& s : splits) {
    EXPECT_EQ(s.test.size(), 6u);
    for (size_t i : s.test) EXPECT_EQ(trials[i].tool, s.label);
    for (size_t i : s.train) EXPECT_NE(trials[i].tool, s.label);
  }
  EXPECT_EQ(make_splits(trials, SplitKind::kLeaveOneToolOut, 2, 4, 1).size(), 2u);
  try {
    make_splits(grid_trials(1, 3, 4), SplitKind::kLeaveOneToolOut, 0, 4, 1);
    FAIL() << "one tool must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only one tool ('tool0')"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_splits(grid_trials(1, 1, 3), SplitKind::kRandom, 1, 4, 1),
               std::invalid_argument);
}

TEST(Splits, LeaveOneFamilyOutHoldsOutEveryToolOfAFamily) {
  const auto trials = grid_trials(5, 3, 2);  // tools 0, 2, 4 are rakes; 1, 3 hooks
  const std::vector<Split> splits = make_splits(trials, SplitKind::kLeaveOneFamilyOut, 0, 4, 1);
  ASSERT_EQ(splits.size(), 2u);
  EXPECT_EQ(splits[0].label, "hook");
  EXPECT_EQ(splits[1].label, "rake");
  EXPECT_EQ(splits[0].test.size(), 2u * 3 * 2);
  EXPECT_EQ(splits[1].test.size(), 3u * 3 * 2);
  for (const Split& s : splits) {
    EXPECT_EQ(s.train.size() + s.test.size(), trials.size());
    for (size_t i : s.test) EXPECT_EQ(trials[i].family, s.label);
    for (size_t i : s.train) EXPECT_NE(trials[i].family, s.label);
  }
  // `runs` does not thin the families out: every family is held out.
  EXPECT_EQ(make_splits(trials, SplitKind::kLeaveOneFamilyOut, 1, 4, 1).size(), 2u);
  SplitKind k;
  ASSERT_TRUE(parse_split("LOFO", k));
  EXPECT_EQ(k, SplitKind::kLeaveOneFamilyOut);
  EXPECT_STREQ(split_name(k), "LOFO");
  try {
    make_splits(grid_trials(1, 3, 4), SplitKind::kLeaveOneFamilyOut, 0, 4, 1);
    FAIL() << "one family must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only one family ('rake')"), std::string::npos)
        << e.what();
  }
}

TEST(Splits, LeaveOnePoseOutHoldsOutEveryTrialOfAToolPose) {
  const auto trials = grid_trials(3, 2, 4);  // 3 tools x 2 grasps x 4 trials
  const std::vector<Split> splits = make_splits(trials, SplitKind::kLeaveOnePoseOut, 0, 4, 1);
  ASSERT_EQ(splits.size(), 6u);
  for (const Split& s : splits) {
    EXPECT_EQ(s.test.size(), 4u);
    EXPECT_EQ(s.train.size(), trials.size() - 4);
    for (size_t i : s.test) EXPECT_EQ(tool_pose_key(trials[i]), s.label);
    for (size_t i : s.train) EXPECT_NE(tool_pose_key(trials[i]), s.label);
  }
  SplitKind k;
  ASSERT_TRUE(parse_split("LOPO", k));
  EXPECT_EQ(k, SplitKind::kLeaveOnePoseOut);
  EXPECT_STREQ(split_name(k), "LOPO");
  EXPECT_THROW(make_splits(grid_trials(1, 1, 4), SplitKind::kLeaveOnePoseOut, 0, 4, 1),
               std::invalid_argument);
}

TEST(ActionSelection, ReplayExecutorAnswersWithRecordedEffects) {
  SyntheticDatasetOptions o;
  o.families = 2;
  o.tools_per_family = 1;
  o.trials = 3;
  const AffordanceDataset ds = make_synthetic_dataset(o);
  const ActionExecutor replay = replay_executor(ds);
  ActionRequest req;
  req.pose = ds.trials[4];  // second pose, trial 1
  req.action_index = 5;
  for (int e = 0; e < 5; ++e) {
    req.execution = e;
    EXPECT_DOUBLE_EQ(replay(req), ds.effects(3 + e % 3, 5));
  }
  req.pose.tool = "unknown";
  EXPECT_TRUE(std::isnan(replay(req)));
  EXPECT_TRUE(find_action_executor("replay"));
  EXPECT_FALSE(find_action_executor("no-such-executor"));
  register_action_executor("test-constant", [](const AffordanceDataset&) {
    return [](const ActionRequest&) { return 0.5; };
  });
  EXPECT_DOUBLE_EQ(find_action_executor("test-constant")(ds)(req), 0.5);
}

}  // namespace
}  // namespace affordflow::learning
