#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "affordflow/engine/registry.h"
#include "affordflow/engine/testing.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/record.h"
#include "learning/dataset_io.h"
#include "learning/grnn.h"
#include "learning/learn_config.h"
#include "learning/model.h"
#include "learning/som.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

TEST(LearningNodes, RegisteredAndConsistent) {
  for (const char* type :
       {"dataset_source", "dataset_sink", "records_to_dataset", "learn_affordances"}) {
    EXPECT_NE(NodeRegistry::instance().find(type), nullptr) << type;
  }
  EXPECT_TRUE(NodeRegistry::instance().check().empty());
}

TEST(LearningNodes, SourceToLearnerToRecords) {
  NodeEnvironment env;
  env.graph_dir = ".";
  std::random_device rd;
  const fs::path run = fs::temp_directory_path() / ("affordflow_nodes_" + std::to_string(rd()));
  env.run_dir = run.string();
  NodeHarness source("dataset_source", {{"path", std::string("tests/data/learning/small")}}, env);
  ASSERT_TRUE(source.open().ok());
  ASSERT_TRUE(source.run_source().ok());
  ASSERT_EQ(source.outputs("dataset").size(), 1u);
  const Packet dataset = source.outputs("dataset").front();
  EXPECT_EQ(dataset.get<AffordanceDataset>().size(), 12u);

  NodeHarness learn("learn_affordances",
                    {{"features", std::vector<std::string>{"F"}},
                     {"runs", int64_t{2}},
                     {"som_rows", int64_t{2}},
                     {"som_cols", int64_t{3}},
                     {"epochs", int64_t{10}},
                     {"results", std::string("out/results.json")}},
                    env);
  ASSERT_TRUE(learn.open().ok());
  const Status s = learn.fire({{"dataset", dataset}});
  ASSERT_TRUE(s.ok()) << s.message();
  const auto& metrics = learn.outputs("metrics");
  ASSERT_EQ(metrics.size(), 2u);  // RAND and 1OUT for F
  const Record& m = metrics.back().get<Record>();
  EXPECT_EQ(std::get<std::string>(m.values[m.column_index("split")]), "1OUT");
  EXPECT_EQ(std::get<int64_t>(m.values[m.column_index("runs")]), 3);  // one per tool
  const Record& first = metrics.front().get<Record>();
  EXPECT_EQ(std::get<std::string>(first.values[first.column_index("split")]), "RAND");
  EXPECT_EQ(std::get<int64_t>(first.values[first.column_index("runs")]), 2);
  const auto& as = learn.outputs("action_selection");
  ASSERT_EQ(as.size(), 4u);  // hook, rake, stick, total
  EXPECT_EQ(std::get<std::string>(as.back().get<Record>().values[0]), "total");
  EXPECT_TRUE(fs::exists(run / "out" / "results.json"));

  NodeHarness sink("dataset_sink", {{"path", std::string("copy")}}, env);
  ASSERT_TRUE(sink.open().ok());
  ASSERT_TRUE(sink.fire({{"dataset", dataset}}).ok());
  EXPECT_TRUE(fs::exists(run / "copy" / "trials.csv"));
  EXPECT_EQ(learning::read_dataset((run / "copy").string()).dataset.size(), 12u);
  std::error_code ec;
  fs::remove_all(run, ec);
}

TEST(LearningNodes, RecordsToDatasetAndItsErrors) {
  auto columns = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
      "tool", "family", "phi", "delta", "trial", "eff_0", "eff_1", "BALAN_0"});
  std::vector<Packet> rows;
  for (int i = 0; i < 4; ++i) {
    Record r;
    r.columns = columns;
    r.values = {std::string(i < 2 ? "rake0" : "hook0"),
                std::string(i < 2 ? "rake" : "hook"),
                0.0,
                0.0,
                int64_t{i % 2},
                0.01 * i,
                0.02,
                0.5 * i};
    rows.push_back(make_packet(std::move(r), i));
  }
  NodeHarness node("records_to_dataset", {{"action_values", std::vector<double>{0, 180}}});
  ASSERT_TRUE(node.open().ok());
  ASSERT_TRUE(node.fire_collected({{"trials", rows}}).ok());
  ASSERT_EQ(node.outputs("dataset").size(), 1u);
  const auto& ds = node.outputs("dataset").front().get<AffordanceDataset>();
  EXPECT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds.action_values, (std::vector<double>{0, 180}));
  EXPECT_DOUBLE_EQ(ds.features.at("BALAN")(3, 0), 1.5);

  NodeHarness bad("records_to_dataset", {{"action_values", std::vector<double>{0, 90, 180}}});
  ASSERT_TRUE(bad.open().ok());
  const Status s = bad.fire_collected({{"trials", rows}});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("2 effect columns (eff_0 .. eff_1) but 3 action_values"),
            std::string::npos)
      << s.message();
}

TEST(LearningNodes, LearnerRejectsUnknownSplitsAndExecutors) {
  EXPECT_THROW(NodeHarness("learn_affordances", {{"splits", std::vector<std::string>{"HALF"}}}),
               std::invalid_argument);
  EXPECT_THROW(NodeHarness("learn_affordances", {{"executor", std::string("nope")}}),
               std::invalid_argument);
}

// learn_affordances `models:` saves what predict_affordance loads; the node's predictions are the
// saved model's, and a vector of another layout is refused with a message naming the node.
TEST(LearningNodes, SavedModelsPredictInAGraphNode) {
  NodeEnvironment env;
  env.graph_dir = ".";
  std::random_device rd;
  const fs::path run = fs::temp_directory_path() / ("affordflow_predict_" + std::to_string(rd()));
  env.run_dir = run.string();
  learning::SyntheticDatasetOptions so;
  const AffordanceDataset ds = learning::make_synthetic_dataset(so);
  NodeHarness learn("learn_affordances",
                    {{"splits", std::vector<std::string>{"RAND"}},
                     {"runs", int64_t{2}},
                     {"som_rows", int64_t{6}},
                     {"som_cols", int64_t{8}},
                     {"epochs", int64_t{10}},
                     {"action_selection", false},
                     {"results", std::string("")},
                     {"models", std::string("models")}},
                    env);
  ASSERT_TRUE(learn.open().ok());
  Status s = learn.fire({{"dataset", make_packet<AffordanceDataset>(ds, 0)}});
  ASSERT_TRUE(s.ok()) << s.message();
  const std::string model_dir = (run / "models" / "BALAN").string();
  // The learner says where it is: per split, then the models it saves.
  const auto progress = learn.progress();
  ASSERT_GE(progress.size(), 3u);
  EXPECT_EQ(progress.front().first.rfind("RAND BALAN", 0), 0u) << progress.front().first;
  EXPECT_EQ(progress[1].second, 1.0);  // the second of two splits
  EXPECT_EQ(progress.back().first, "saving the BALAN model");
  const learning::ModelLoadResult saved = learning::load_model(model_dir);
  ASSERT_EQ(saved.error, "");

  NodeEnvironment penv = env;
  penv.name = "predict";
  NodeHarness predict("predict_affordance", {{"model", model_dir}}, penv);
  ASSERT_TRUE(predict.open().ok());
  const Eigen::MatrixXd& x = ds.features.at("BALAN");
  for (Eigen::Index r = 0; r < 5; ++r) {
    FeatureVector fv;
    fv.descriptor = "omsegi:BALAN";
    for (Eigen::Index c = 0; c < x.cols(); ++c) fv.values.push_back(static_cast<float>(x(r, c)));
    s = predict.fire({{"features", make_packet<FeatureVector>(fv, 100 + r)}});
    ASSERT_TRUE(s.ok()) << s.message();
  }
  const auto& out = predict.outputs("prediction");
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[2].timestamp_ns, 102);
  const Record& rec = out[0].get<Record>();
  EXPECT_EQ(std::get<std::string>(rec.values[0]), "omsegi:BALAN");
  EXPECT_EQ(rec.columns->size(), 3u + 8u);
  // The node reads float vectors: its prediction is the model's on the float-rounded features.
  Eigen::MatrixXd xf = x.topRows(1).cast<float>().cast<double>();
  const Eigen::MatrixXd yf = saved.model->predict(xf);
  for (Eigen::Index k = 0; k < 8; ++k)
    EXPECT_EQ(rec.number("eff_" + std::to_string(k)), yf(0, k)) << k;
  Eigen::Index best = 0;
  yf.row(0).maxCoeff(&best);
  EXPECT_EQ(rec.number("best_action"), ds.action_values[static_cast<size_t>(best)]);

  FeatureVector egi;
  egi.descriptor = "omsegi:EGI";
  egi.values.assign(static_cast<size_t>(x.cols()), 0.1f);
  s = predict.fire({{"features", make_packet<FeatureVector>(egi, 9)}});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("node 'predict', input features: the model reads BALAN"),
            std::string::npos)
      << s.message();

  // average N: one record per N vectors of one timestamp, the mean of their predictions, checked
  // against the model's own predictions of the same float-rounded vectors.
  NodeHarness averaged("predict_affordance", {{"model", model_dir}, {"average", int64_t{3}}}, penv);
  ASSERT_TRUE(averaged.open().ok());
  Eigen::MatrixXd x3 = x.topRows(3).cast<float>().cast<double>();
  for (Eigen::Index r = 0; r < 3; ++r) {
    FeatureVector fv;
    fv.descriptor = "omsegi:BALAN";
    for (Eigen::Index c = 0; c < x.cols(); ++c) fv.values.push_back(static_cast<float>(x3(r, c)));
    s = averaged.fire({{"features", make_packet<FeatureVector>(fv, 7)}});
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(averaged.outputs("prediction").size(), r == 2 ? 1u : 0u) << r;
  }
  const Eigen::MatrixXd y3 = saved.model->predict(x3);
  const Eigen::RowVectorXd mean3 = (y3.row(0) + y3.row(1) + y3.row(2)) / 3.0;
  const Record& avg = averaged.outputs("prediction").at(0).get<Record>();
  EXPECT_EQ(averaged.outputs("prediction").at(0).timestamp_ns, 7);
  for (Eigen::Index k = 0; k < 8; ++k)
    EXPECT_NEAR(avg.number("eff_" + std::to_string(k)), mean3(k), 1e-12) << k;
  Eigen::Index best3 = 0;
  mean3.maxCoeff(&best3);
  EXPECT_EQ(avg.number("best_action"), ds.action_values[static_cast<size_t>(best3)]);
  // A short group is an error naming the node, whether the timestamp changes or the stream ends.
  FeatureVector one;
  one.descriptor = "omsegi:BALAN";
  for (Eigen::Index c = 0; c < x.cols(); ++c) one.values.push_back(static_cast<float>(x3(0, c)));
  ASSERT_TRUE(averaged.fire({{"features", make_packet<FeatureVector>(one, 8)}}).ok());
  s = averaged.fire({{"features", make_packet<FeatureVector>(one, 9)}});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("node 'predict': average 3 expects that many vectors of one "
                             "timestamp; timestamp 8 had 1 at timestamp 9"),
            std::string::npos)
      << s.message();
  NodeHarness short_end("predict_affordance", {{"model", model_dir}, {"average", int64_t{2}}},
                        penv);
  ASSERT_TRUE(short_end.open().ok());
  ASSERT_TRUE(short_end.fire({{"features", make_packet<FeatureVector>(one, 4)}}).ok());
  s = short_end.finish();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("timestamp 4 had 1 when the stream ended"), std::string::npos)
      << s.message();

  NodeHarness missing("predict_affordance", {{"model", (run / "nope").string()}}, penv);
  s = missing.open();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a model directory"), std::string::npos) << s.message();
  std::error_code ec;
  fs::remove_all(run, ec);
}

std::vector<Packet> vectors_of(const Eigen::MatrixXd& m, const std::string& descriptor) {
  std::vector<Packet> out;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    FeatureVector f;
    f.descriptor = descriptor;
    for (Eigen::Index c = 0; c < m.cols(); ++c) f.values.push_back(static_cast<float>(m(r, c)));
    out.push_back(make_packet<FeatureVector>(f, 10 * r));
  }
  return out;
}

Eigen::MatrixXd matrix_of(const std::vector<Packet>& packets) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(packets.size()),
                    static_cast<Eigen::Index>(packets.front().get<FeatureVector>().values.size()));
  for (size_t r = 0; r < packets.size(); ++r)
    for (size_t c = 0; c < packets[r].get<FeatureVector>().values.size(); ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          packets[r].get<FeatureVector>().values[c];
  return m;
}

// som_map and grnn_regressor are the architecture's stages: the same SOM and GRNN as the
// algorithms give, saved and loaded without change, with errors naming the node.
TEST(LearningNodes, SomMapAndGrnnRegressorAreTheAlgorithms) {
  NodeEnvironment env;
  env.graph_dir = ".";
  env.name = "stage";
  std::random_device rd;
  const fs::path run = fs::temp_directory_path() / ("affordflow_stages_" + std::to_string(rd()));
  env.run_dir = run.string();
  learning::SyntheticDatasetOptions so;
  const AffordanceDataset ds = learning::make_synthetic_dataset(so);
  const std::vector<Packet> features = vectors_of(ds.features.at("BALAN"), "omsegi:BALAN");
  const Eigen::MatrixXd x = matrix_of(features);  // float-rounded, as the node sees them

  NodeHarness som("som_map",
                  {{"rows", int64_t{5}},
                   {"cols", int64_t{6}},
                   {"epochs", int64_t{10}},
                   {"save", std::string("som")}},
                  env);
  ASSERT_TRUE(som.open().ok());
  Status s = som.fire_collected({{"vectors", features}});
  ASSERT_TRUE(s.ok()) << s.message();
  const auto& coords = som.outputs("coordinates");
  ASSERT_EQ(coords.size(), features.size());
  EXPECT_EQ(coords[3].timestamp_ns, 30);
  EXPECT_EQ(coords[0].get<FeatureVector>().descriptor, "som:5x6");
  learning::SomTrainOptions to;
  to.epochs = 10;
  const learning::Som ref =
      learning::train_som(x, learning::SomShape{5, 6, learning::Lattice::kHexagonal}, to).som;
  const Eigen::MatrixX2d want = ref.bmu_positions(x);
  EXPECT_TRUE(matrix_of(coords).cast<float>() == want.cast<float>());

  // The saved prototypes, loaded, map the same way.
  NodeHarness loaded("som_map", {{"load", (run / "som").string()}}, env);
  ASSERT_TRUE(loaded.open().ok());
  ASSERT_TRUE(loaded.fire_collected({{"vectors", features}}).ok());
  EXPECT_TRUE(matrix_of(loaded.outputs("coordinates")) == matrix_of(coords));
  NodeHarness wrong("som_map", {{"load", (run / "som").string()}}, env);
  ASSERT_TRUE(wrong.open().ok());
  s = wrong.fire_collected(
      {{"vectors", vectors_of(ds.features.at("BALAN").leftCols(20), "omsegi:BALAN")}});
  EXPECT_NE(s.message().find("node 'stage': the loaded map's prototypes have 24 values, the "
                             "vectors 20"),
            std::string::npos)
      << s.message();
  NodeHarness missing("som_map", {{"load", (run / "nothing").string()}}, env);
  s = missing.open();
  EXPECT_NE(s.message().find("som.json: missing or not a regular file"), std::string::npos)
      << s.message();
  EXPECT_THROW(NodeHarness("som_map", {{"load", std::string("a")}, {"save", std::string("b")}}),
               std::invalid_argument);

  // A GRNN from the coordinates to the effects, sigma by cross-validation.
  const std::vector<Packet> effects = vectors_of(ds.effects, "effects");
  NodeHarness grnn("grnn_regressor", {{"save", std::string("grnn")}}, env);
  ASSERT_TRUE(grnn.open().ok());
  s = grnn.fire_collected({{"inputs", coords}, {"targets", effects}, {"queries", coords}});
  ASSERT_TRUE(s.ok()) << s.message();
  const Eigen::MatrixXd got = matrix_of(grnn.outputs("predictions"));
  learning::SigmaSearchOptions ss;
  ss.seed = 1;
  const learning::Grnn g = learning::fit_grnn(matrix_of(coords), matrix_of(effects), ss);
  EXPECT_TRUE(got.cast<float>() == g.predict(matrix_of(coords)).cast<float>());
  EXPECT_EQ(grnn.outputs("predictions").front().get<FeatureVector>().descriptor, "effects");

  NodeHarness reloaded("grnn_regressor", {{"load", (run / "grnn").string()}}, env);
  EXPECT_EQ(reloaded.decl().inputs().size(), 1u);  // queries only
  ASSERT_TRUE(reloaded.open().ok());
  ASSERT_TRUE(reloaded.fire_collected({{"queries", coords}}).ok());
  EXPECT_TRUE(matrix_of(reloaded.outputs("predictions")) == got);

  NodeHarness unpaired("grnn_regressor", {}, env);
  ASSERT_TRUE(unpaired.open().ok());
  std::vector<Packet> fewer(effects.begin(), effects.end() - 1);
  s = unpaired.fire_collected({{"inputs", coords}, {"targets", fewer}, {"queries", coords}});
  EXPECT_NE(s.message().find("240 inputs but 239 targets"), std::string::npos) << s.message();
  std::error_code ec;
  fs::remove_all(run, ec);
}

// The node's defaults are the algorithms' own: the default node and a default ExperimentOptions
// describe the same experiment, and the architecture keeps its own SOM size.
TEST(LearningNodes, DefaultsAreTheAlgorithmsDefaults) {
  using learning::ExperimentOptions;
  const ExperimentOptions want;
  const ExperimentOptions got = learning::LearnConfig{}.to_options();
  EXPECT_EQ(got.method, want.method);
  EXPECT_EQ(got.features, want.features);
  EXPECT_EQ(got.splits, want.splits);
  EXPECT_EQ(got.runs, want.runs);
  EXPECT_EQ(got.folds, want.folds);
  EXPECT_EQ(got.tool_runs, want.tool_runs);
  EXPECT_EQ(got.seed, want.seed);
  EXPECT_EQ(got.threads, want.threads);
  EXPECT_EQ(got.executions, want.executions);
  EXPECT_EQ(got.action_selection, want.action_selection);
  EXPECT_EQ(got.executor_name, want.executor_name);
  EXPECT_EQ(got.som_grnn.tool_pose_som.rows, want.som_grnn.tool_pose_som.rows);
  EXPECT_EQ(got.som_grnn.tool_pose_som.cols, want.som_grnn.tool_pose_som.cols);
  EXPECT_EQ(got.som_grnn.affordance_som.rows, want.som_grnn.affordance_som.rows);
  EXPECT_EQ(got.som_grnn.som_training.epochs, want.som_grnn.som_training.epochs);
  EXPECT_EQ(got.som_grnn.use_augmentation, want.som_grnn.use_augmentation);
  EXPECT_EQ(got.multi_model.som.rows, want.multi_model.som.rows);
  EXPECT_EQ(got.multi_model.som.cols, want.multi_model.som.cols);
  EXPECT_EQ(got.multi_model.variant, want.multi_model.variant);
  // An explicit size applies to whichever architecture runs.
  learning::LearnConfig c;
  c.som_rows = 3;
  c.som_cols = 4;
  c.lattice = "rectangular";
  const ExperimentOptions o = c.to_options();
  EXPECT_EQ(o.multi_model.som.rows, 3);
  EXPECT_EQ(o.multi_model.som.cols, 4);
  EXPECT_EQ(o.multi_model.som.lattice, learning::Lattice::kRectangular);
  EXPECT_EQ(o.som_grnn.affordance_som.cols, 4);
  // The node's parameter schema starts with LearnConfig's.
  const NodeTypeInfo* info = NodeRegistry::instance().find("learn_affordances");
  ASSERT_NE(info, nullptr);
  const std::vector<ParamInfo> config = describe_params<learning::LearnConfig>();
  ASSERT_GE(info->params.size(), config.size());
  for (size_t i = 0; i < config.size(); ++i) {
    EXPECT_EQ(info->params[i].name, config[i].name);
    EXPECT_EQ(param_value_text(info->params[i].default_value),
              param_value_text(config[i].default_value));
  }
}

}  // namespace
}  // namespace affordflow
