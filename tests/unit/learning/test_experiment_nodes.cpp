// The pieces of the main experiment that join the simulator and learning: dataset assembly from
// the gathering streams, the simulator's action executor, and the report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "affordflow/engine/testing.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/record.h"
#include "learning/dataset_io.h"
#include "learning/evaluation.h"
#include "learning/experiment.h"
#include "learning/report.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

Packet pose_packet(const std::string& tool, double phi, int64_t ts) {
  auto p = std::make_shared<sim::ToolPose>();
  p->tool = std::make_shared<const sim::ToolModel>(sim::tool_by_name(tool));
  p->grasp = sim::Grasp{phi, 0.0};
  p->index = static_cast<int>(ts);
  return make_packet<sim::ToolPose>(std::shared_ptr<const sim::ToolPose>(std::move(p)), ts);
}

/// A trial record with the columns of sim_action_trials that the assembly reads.
Packet trial_packet(const std::string& tool, const std::string& family, double phi, int64_t trial,
                    double value, double effect, int64_t ts) {
  static const auto columns =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
          "tool", "family", "phi_deg", "delta_cm", "trial", "action", "param", "effect_m"});
  Record r;
  r.columns = columns;
  r.values = {tool, family, phi, 0.0, trial, std::string("drag"), value, effect};
  return make_packet(std::move(r), ts);
}

Packet feature_packet(const std::string& descriptor, std::vector<float> values, int64_t ts) {
  FeatureVector f;
  f.descriptor = descriptor;
  f.values = std::move(values);
  return make_packet(std::move(f), ts);
}

struct Streams {
  std::vector<Packet> poses, trials, features, augmented;
};

/// Two tool-poses (rake0 at phi 0 = ts 0, hook0 at phi 90 = ts 1), 2 trials x 2 drag values
/// (arriving in a scrambled order), BALAN one vector per tool-pose, EGI one per trial, 2
/// augmented vectors of each preset per tool-pose.
Streams example_streams() {
  Streams s;
  s.poses = {pose_packet("rake0", 0.0, 0), pose_packet("hook0", 90.0, 1)};
  int64_t ts = 0;
  for (int64_t trial : {1, 0}) {
    for (double value : {180.0, 0.0}) {
      s.trials.push_back(
          trial_packet("hook0", "hook", 90.0, trial, value, 0.1 * trial + value / 1000.0, ts++));
      s.trials.push_back(
          trial_packet("rake0", "rake", 0.0, trial, value, 0.2 * trial + value / 2000.0, ts++));
    }
  }
  for (int64_t pose : {0, 1}) {
    s.features.push_back(feature_packet("omsegi:BALAN", {float(pose), 1.0f}, pose));
    for (int trial = 0; trial < 2; ++trial) {
      s.features.push_back(
          feature_packet("omsegi:EGI", {float(10 * pose + trial), 2.0f, 3.0f}, pose));
    }
    for (int a = 0; a < 2; ++a) {
      s.augmented.push_back(feature_packet("omsegi:BALAN", {float(pose) + 0.5f * a, 1.0f}, pose));
      s.augmented.push_back(feature_packet("omsegi:EGI", {float(a), 0.0f, 0.0f}, pose));
    }
  }
  return s;
}

Status assemble(const Streams& s, AffordanceDataset* out) {
  NodeHarness node("assemble_dataset");
  if (Status st = node.open(); !st.ok()) return st;
  std::map<std::string, std::vector<Packet>> streams = {
      {"pose", s.poses}, {"trials", s.trials}, {"features", s.features}};
  if (!s.augmented.empty()) streams["augmented"] = s.augmented;
  Status st = node.fire_collected(streams);
  if (st.ok() && out) *out = node.outputs("dataset").at(0).get<AffordanceDataset>();
  return st;
}

TEST(AssembleDataset, JoinsTrialsFeaturesAndAugmentation) {
  AffordanceDataset ds;
  const Status s = assemble(example_streams(), &ds);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(ds.size(), 4u);  // 2 tool-poses x 2 trials, in tool-pose then trial order
  EXPECT_EQ(ds.action, "drag");
  EXPECT_EQ(ds.action_values, (std::vector<double>{0.0, 180.0}));
  EXPECT_EQ(ds.trials[0].tool, "rake0");
  EXPECT_EQ(ds.trials[0].family, "rake");
  EXPECT_EQ(ds.trials[1].trial, 1);
  EXPECT_EQ(ds.trials[2].tool, "hook0");
  EXPECT_DOUBLE_EQ(ds.trials[2].phi_deg, 90.0);
  // Effects by increasing action value: rake0 trial 1 = {0.2, 0.2 + 0.09}.
  EXPECT_DOUBLE_EQ(ds.effects(1, 0), 0.2);
  EXPECT_DOUBLE_EQ(ds.effects(1, 1), 0.2 + 0.09);
  EXPECT_DOUBLE_EQ(ds.effects(3, 1), 0.1 + 0.18);
  // BALAN: one vector per tool-pose on each of its trials; EGI: vector k for trial k.
  EXPECT_DOUBLE_EQ(ds.features.at("BALAN")(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(ds.features.at("BALAN")(3, 0), 1.0);
  EXPECT_DOUBLE_EQ(ds.features.at("EGI")(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(ds.features.at("EGI")(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(ds.features.at("EGI")(3, 0), 11.0);
  ASSERT_EQ(ds.augmented.size(), 4u);
  EXPECT_EQ(ds.augmented[3].tool, "hook0");
  EXPECT_EQ(ds.augmented[3].trial, 1);  // sample index
  EXPECT_DOUBLE_EQ(ds.augmented_features.at("BALAN")(3, 0), 1.5);
  EXPECT_EQ(ds.augmented_features.at("EGI").cols(), 3);
}

TEST(AssembleDataset, KeepsTheAimsAndTheExecutorAimsThemAsTheGatheringDid) {
  // rake0 held at phi 0 with a tilt of 45 deg, its actions aimed 1 cm off the true tooltip.
  Streams s = example_streams();
  auto tilted = std::make_shared<sim::ToolPose>();
  tilted->tool = std::make_shared<const sim::ToolModel>(sim::tool_by_name("rake0"));
  tilted->grasp = sim::Grasp{0.0, 0.0, 45.0};
  s.poses[0] = make_packet<sim::ToolPose>(std::shared_ptr<const sim::ToolPose>(tilted), 0);
  const Eigen::Vector3d aim =
      sim::tooltip_in_hand(*tilted->tool, tilted->grasp) + Eigen::Vector3d(0.01, 0, 0);
  Record a;
  a.columns = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"ok", "tooltip_x", "tooltip_y", "tooltip_z"});
  a.values = {int64_t{1}, aim.x(), aim.y(), aim.z()};
  NodeHarness node("assemble_dataset");
  ASSERT_TRUE(node.open().ok());
  ASSERT_TRUE(node.fire_collected({{"pose", s.poses},
                                   {"trials", s.trials},
                                   {"features", s.features},
                                   {"aim", {make_packet(std::move(a), 0)}}})
                  .ok());
  const AffordanceDataset ds = node.outputs("dataset").at(0).get<AffordanceDataset>();
  ASSERT_EQ(ds.aims.size(), 1u);  // hook0 has no aim: its actions aim the true tooltip
  const Eigen::Vector3d kept = ds.aims.at({"rake0", 0.0, 0.0});
  // The dataset keeps the aim as the action sees it, the tilt turned back by the wrist.
  const Eigen::Vector3d untilted =
      Eigen::AngleAxisd(-45.0 * 3.14159265358979323846 / 180.0, Eigen::Vector3d::UnitZ()) * aim;
  EXPECT_LT((kept - untilted).norm(), 1e-12);
  // The executor of action selection drags as sim_action_trials did with that aim, to the bit.
  const learning::ActionExecutorFactory factory = learning::find_action_executor("sim");
  const learning::ActionExecutor exec = factory(ds);
  learning::ActionRequest req;
  req.pose = TrialInfo{"rake0", "rake", 0.0, 0.0, 0};
  req.action_value = 270.0;
  req.seed = 99;
  sim::WorldConfig cfg;
  cfg.aim_tooltip_hand = aim;
  const sim::ActionResult gathered = sim::drag(*tilted->tool, tilted->grasp, 270.0, 99, cfg);
  const double expected = gathered.feasible ? gathered.effect_m : 0.0;
  const double effect = exec(req);
  EXPECT_EQ(std::memcmp(&effect, &expected, sizeof(double)), 0) << effect << " vs " << expected;
  const sim::ActionResult true_aim = sim::drag(*tilted->tool, sim::Grasp{0.0, 0.0}, 270.0, 99);
  EXPECT_NE(effect, true_aim.feasible ? true_aim.effect_m : 0.0);  // the aim made a difference
}

TEST(AssembleDataset, PresetNamesFromDescriptors) {
  Streams s = example_streams();
  s.augmented.clear();
  for (Packet& p : s.features) {
    FeatureVector f = p.get<FeatureVector>();
    if (f.descriptor == "omsegi:EGI") f.descriptor = "omsegi:EGI:canonical";
    p = make_packet(std::move(f), p.timestamp_ns);
  }
  s.features.push_back(feature_packet("omsegi:D1N3", {1, 2}, 0));
  s.features.push_back(feature_packet("omsegi:D1N3", {3, 4}, 1));
  AffordanceDataset ds;
  ASSERT_TRUE(assemble(s, &ds).ok());
  EXPECT_TRUE(ds.features.count("EGI_CANON"));
  EXPECT_TRUE(ds.features.count("D1N3"));
  EXPECT_TRUE(ds.augmented.empty());
}

TEST(AssembleDataset, ClearErrors) {
  {
    Streams s = example_streams();
    s.trials.push_back(trial_packet("stick3", "stick", 0.0, 0, 0.0, 0.1, 99));
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("tool stick3): its tool-pose is not among the 'pose' inputs"),
              std::string::npos)
        << st.message();
  }
  {
    Streams s = example_streams();
    s.trials[3] = trial_packet("rake0", "rake", 0.0, 1, 0.0, std::nan(""), 3);
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("effect 'effect_m' is not finite"), std::string::npos)
        << st.message();
  }
  {
    Streams s = example_streams();
    s.features.erase(s.features.begin());  // rake0's BALAN vector
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("no 'BALAN' vector for tool-pose rake0"), std::string::npos)
        << st.message();
  }
  {
    Streams s = example_streams();
    s.features.push_back(feature_packet("omsegi:BALAN", {1.0f, 2.0f, 3.0f}, 1));
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("'BALAN' vectors of 3 and 2 values"), std::string::npos)
        << st.message();
  }
  {
    Streams s = example_streams();
    s.trials.pop_back();  // hook0 trial 0 loses its value 0
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("has 1 action values, others have 2"), std::string::npos)
        << st.message();
  }
  {
    Streams s = example_streams();
    s.trials.clear();
    const Status st = assemble(s, nullptr);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("no trial records arrived"), std::string::npos) << st.message();
  }
}

TEST(SimulatorExecutor, ExecutesTheRequestedDragInTheSimulator) {
  const learning::ActionExecutorFactory factory = learning::find_action_executor("sim");
  ASSERT_TRUE(factory) << "the simulator registers its executor as 'sim'";
  AffordanceDataset ds;
  ds.action = "drag";
  const learning::ActionExecutor exec = factory(ds);
  learning::ActionRequest req;
  req.pose = TrialInfo{"rake2", "rake", 90.0, 0.0, 0};
  req.action_value = 180.0;
  req.seed = 12345;
  const double effect = exec(req);
  const sim::ActionResult direct =
      sim::drag(sim::tool_by_name("rake2"), sim::Grasp{90.0, 0.0}, 180.0, 12345);
  const double expected = direct.feasible ? direct.effect_m : 0.0;
  EXPECT_EQ(std::memcmp(&effect, &expected, sizeof(double)), 0) << effect << " vs " << expected;
  EXPECT_GT(effect, 0.05);  // a rake held left drags the cube towards the robot

  req.pose.tool = "nosuchtool7";
  EXPECT_THROW(exec(req), std::invalid_argument);
  ds.action = "throw";
  EXPECT_THROW(factory(ds), std::invalid_argument);
}

TEST(ExperimentReport, WritesTablesAndPictures) {
  learning::SyntheticDatasetOptions so;
  so.families = 3;
  so.tools_per_family = 2;
  so.presets = {"BALAN"};
  const AffordanceDataset ds = learning::make_synthetic_dataset(so);
  learning::ExperimentOptions o;
  o.features = {"BALAN"};
  o.runs = 2;
  o.som_grnn.tool_pose_som = {3, 4, learning::Lattice::kHexagonal};
  o.som_grnn.affordance_som = {3, 4, learning::Lattice::kHexagonal};
  o.som_grnn.som_training.epochs = 5;
  const learning::ExperimentResults r = learning::run_experiment(ds, o);
  const learning::SomGrnnModel model = learning::train_on_all(ds, o, "BALAN");

  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("affordflow_report_" + std::to_string(rd()));
  learning::ReportContext ctx;
  ctx.title = "test report";
  ctx.model = &model;
  ctx.model_features = "BALAN";
  const std::vector<std::string> files = learning::write_report(r, ds, ctx, dir.string());
  EXPECT_EQ(files,
            (std::vector<std::string>{"report.md", "affordance_vectors.png", "som_tool_pose.png",
                                      "som_affordance.png", "umatrix.png"}));
  std::ifstream in(dir / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("# test report"), std::string::npos);
  EXPECT_NE(md.find("| RAND | BALAN |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 44.6 |"), std::string::npos) << "the thesis's RAND BALAN PI beside ours";
  EXPECT_NE(md.find("| **total** |"), std::string::npos);
  EXPECT_NE(md.find("| 80.7 | 56.7 |"), std::string::npos) << "the thesis's S and G";
  for (size_t i = 1; i < files.size(); ++i) {
    std::ifstream png(dir / files[i], std::ios::binary);
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8), 0) << files[i];
    EXPECT_GT(fs::file_size(dir / files[i]), 5000u) << files[i];
  }
  // An unwritable directory is a clear error.
  EXPECT_THROW(learning::write_report(r, ds, ctx, "/proc/affordflow_no/report"),
               std::runtime_error);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace affordflow
