#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <system_error>

#include "learning/dataset_io.h"
#include "learning/experiment.h"

namespace affordflow::learning {
namespace {

namespace fs = std::filesystem;

const std::string kData = "tests/data/learning/";

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("affordflow_learning_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string path(const std::string& name = "") const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void expect_error(const std::string& error, const std::string& pattern) {
  EXPECT_TRUE(std::regex_search(error, std::regex(pattern)))
      << "error: " << error << "\nexpected: " << pattern;
}

TEST(Dataset, ReadsTheSmallFixture) {
  const DatasetReadResult r = read_dataset(kData + "small");
  ASSERT_EQ(r.error, "");
  const AffordanceDataset& ds = r.dataset;
  EXPECT_EQ(ds.size(), 12u);
  EXPECT_EQ(ds.actions(), 4);
  EXPECT_EQ(ds.action, "drag");
  EXPECT_EQ(ds.action_values, (std::vector<double>{0, 90, 180, 270}));
  ASSERT_EQ(ds.features.count("F"), 1u);
  EXPECT_EQ(ds.features.at("F").cols(), 3);
  EXPECT_EQ(ds.trials[4].tool, "hook0");
  EXPECT_EQ(ds.trials[4].family, "hook");
  EXPECT_DOUBLE_EQ(ds.trials[4].phi_deg, -90.0);
  EXPECT_EQ(ds.trials[5].trial, 1);
  EXPECT_DOUBLE_EQ(ds.effects(4, 3), 0.08);
  EXPECT_EQ(ds.augmented.size(), 12u);
  EXPECT_EQ(ds.augmented_features.at("F").rows(), 12);
  EXPECT_EQ(count_tool_poses(ds.trials), 6u);
  EXPECT_EQ(count_tools(ds.trials), 3u);
  // A single trials file reads too (default drag directions for 4 columns).
  const DatasetReadResult f = read_dataset(kData + "small/trials.csv");
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.dataset.action_values, (std::vector<double>{0, 90, 180, 270}));
  EXPECT_TRUE(f.dataset.augmented.empty());
}

TEST(Dataset, WriteThenReadIsLossless) {
  SyntheticDatasetOptions o;
  o.families = 2;
  o.tools_per_family = 2;
  o.presets = {"BALAN", "EGI"};
  o.feature_length = 5;
  o.augmented_per_pose = 3;
  o.canonical_presets = true;
  AffordanceDataset ds = make_synthetic_dataset(o);
  ds.trials[0].delta_cm = -2.0;
  ds.effects(1, 2) = 0.1 + 1e-17;  // not representable differently, but exercises the writer
  ds.effects(2, 3) = 1.0 / 3.0;
  ds.aims[{ds.trials[0].tool, ds.trials[0].phi_deg, ds.trials[0].delta_cm}] = {0.07, -0.25, 1e-3};
  TempDir dir;
  ASSERT_EQ(write_dataset(ds, dir.path("out")), "");
  const DatasetReadResult r = read_dataset(dir.path("out"));
  ASSERT_EQ(r.error, "");
  const AffordanceDataset& back = r.dataset;
  ASSERT_EQ(back.size(), ds.size());
  EXPECT_EQ(back.action_values, ds.action_values);
  EXPECT_EQ(back.effects, ds.effects);
  EXPECT_EQ(back.aims, ds.aims);
  ASSERT_EQ(back.features.size(), 4u);  // BALAN, BALAN_CANON, EGI, EGI_CANON
  for (const auto& [name, m] : ds.features) EXPECT_EQ(back.features.at(name), m) << name;
  for (const auto& [name, m] : ds.augmented_features) {
    EXPECT_EQ(back.augmented_features.at(name), m) << name;
  }
  for (size_t i = 0; i < ds.size(); ++i) {
    EXPECT_EQ(back.trials[i].tool, ds.trials[i].tool);
    EXPECT_EQ(back.trials[i].family, ds.trials[i].family);
    EXPECT_EQ(back.trials[i].phi_deg, ds.trials[i].phi_deg);
    EXPECT_EQ(back.trials[i].delta_cm, ds.trials[i].delta_cm);
    EXPECT_EQ(back.trials[i].trial, ds.trials[i].trial);
  }
  // Writing the read-back dataset gives the same bytes.
  ASSERT_EQ(write_dataset(back, dir.path("again")), "");
  auto slurp = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* f : {"trials.csv", "augmented.csv", "dataset.json"}) {
    EXPECT_EQ(slurp(dir.path(std::string("out/") + f)), slurp(dir.path(std::string("again/") + f)))
        << f;
  }
}

TEST(DatasetErrors, AimsThatAreNotTooltips) {
  SyntheticDatasetOptions o;
  o.families = 2;
  o.tools_per_family = 2;
  o.feature_length = 3;
  TempDir dir;
  ASSERT_EQ(write_dataset(make_synthetic_dataset(o), dir.path("d")), "");
  for (const char* aims :
       {R"("aims": 3)", R"("aims": [{"tool": "x", "phi_deg": 0, "delta_cm": 0}])",
        R"("aims": [{"tool": "x", "phi_deg": 0, "delta_cm": 0, "tooltip_m": [0, 2, 0]}])"}) {
    std::ofstream(dir.path("d/dataset.json"))
        << R"({"action": "drag", "action_values": [0, 45, 90, 135, 180, 225, 270, 315], )" << aims
        << "}";
    expect_error(read_dataset(dir.path("d")).error,
                 "dataset\\.json: 'aims' must be an array of \\{tool, phi_deg, delta_cm, "
                 "tooltip_m: \\[x, y, z\\]\\} with a finite tooltip within 1 m of the hand");
  }
}

TEST(DatasetErrors, MissingColumn) {
  expect_error(read_dataset(kData + "missing_column.csv").error,
               "missing_column\\.csv: missing column 'family' \\(required: tool, family, phi, "
               "delta, trial, eff_0 \\.\\. eff_K-1\\)");
  expect_error(read_dataset(kData + "missing_effect.csv").error,
               "missing_effect\\.csv: missing column 'eff_2' \\(columns eff_0 \\.\\. eff_3 must "
               "all be present\\)");
}

TEST(DatasetErrors, NanEffect) {
  expect_error(read_dataset(kData + "nan_effect.csv").error,
               "nan_effect\\.csv: data row 3 \\(tool rake0\\): effect eff_2 is nan; every effect "
               "must be a finite displacement in metres");
}

TEST(DatasetErrors, BadNumberAndMissingFiles) {
  expect_error(read_dataset(kData + "bad_number.csv").error,
               "bad_number\\.csv: data row 2 \\(tool rake0\\): phi must be a finite number "
               "\\(degrees\\), found 'left'");
  expect_error(read_dataset(kData + "no_such_dataset").error, "no such file or directory");
  expect_error(read_dataset(kData).error, "not a dataset directory: trials\\.csv is missing");
}

TEST(DatasetErrors, OneToolOnlyMakes1OutImpossible) {
  const DatasetReadResult r = read_dataset(kData + "one_tool.csv");
  ASSERT_EQ(r.error, "");
  ExperimentOptions o;
  o.features = {"F"};
  o.splits = {SplitKind::kLeaveOneToolOut};
  expect_error(check_experiment(r.dataset, o),
               "split 1OUT leaves one tool out for testing, but the dataset has only one tool "
               "\\('rake0'\\): 1OUT needs at least 2 tools");
  EXPECT_THROW(run_experiment(r.dataset, o), std::invalid_argument);
}

TEST(DatasetErrors, FewerSamplesThanSomUnits) {
  const DatasetReadResult r = read_dataset(kData + "small");
  ASSERT_EQ(r.error, "");
  ExperimentOptions o;
  o.features = {"F"};
  o.splits = {SplitKind::kRandom};
  o.runs = 1;
  // Default 15 x 20 maps; about 9 training trials (+ 12 augmented vectors).
  expect_error(check_experiment(r.dataset, o),
               "som-grnn: the tool-pose SOM has 300 units \\(15 x 20\\) but split RAND "
               "\\(partition 0 fold 0\\) trains it on only [0-9]+ feature vectors: fewer samples "
               "than SOM units");
  o.som_grnn.tool_pose_som = SomShape{3, 3, Lattice::kHexagonal};
  expect_error(
      check_experiment(r.dataset, o),
      "som-grnn: the affordance SOM has 300 units \\(15 x 20\\) but .* trains it on only [0-9]+ "
      "affordance vectors: fewer samples than SOM units");
  o.som_grnn.affordance_som = SomShape{2, 3, Lattice::kHexagonal};
  EXPECT_EQ(check_experiment(r.dataset, o), "");
  o.features = {"BALAN"};
  expect_error(check_experiment(r.dataset, o),
               "features 'BALAN' not in the dataset \\(its presets: F;");
}

TEST(DatasetErrors, StructuralChecks) {
  AffordanceDataset ds = make_synthetic_dataset(SyntheticDatasetOptions{});
  EXPECT_EQ(check_dataset(ds), "");
  ds.effects(3, 1) = std::nan("");
  expect_error(check_dataset(ds), "trial 4 \\(tool rake0\\): effect eff_1 is not a finite number");
  TempDir dir;
  expect_error(write_dataset(ds, dir.path("x")), "effect eff_1 is not a finite number");
  EXPECT_EQ(check_dataset(AffordanceDataset{}), "the dataset has no trials");
}

}  // namespace
}  // namespace affordflow::learning
