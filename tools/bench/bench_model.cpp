// Saved affordance models: loading a model directory and one prediction from a 296-value
// feature vector (OMS-EGI BALAN's length), for the main experiment's size of model (parallel
// SOMs of 15 x 20, 600 trials of 50 tools x 3 grasps x 4 trials, 8 drag directions). The
// in-memory model that was saved is the baseline of the loaded one's prediction.
//
//   build/bin/bench_model --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "learning/dataset_io.h"
#include "learning/experiment.h"
#include "learning/model.h"

namespace {

using namespace affordflow;
using namespace affordflow::learning;

struct Fixture {
  AffordanceDataset dataset;
  std::shared_ptr<const AffordanceModel> trained;
  std::shared_ptr<const AffordanceModel> loaded;
  std::string dir;

  Fixture() {
    SyntheticDatasetOptions so;
    so.families = 5;
    so.tools_per_family = 10;
    so.feature_length = 296;
    dataset = make_synthetic_dataset(so);  // 600 trials
    ExperimentOptions o;
    o.seed = 1;
    trained = std::make_shared<const AffordanceModel>(train_affordance_model(dataset, o, "BALAN"));
    dir = (std::filesystem::temp_directory_path() / "affordflow_bench_model").string();
    std::filesystem::remove_all(dir);
    if (std::string e = save_model(*trained, dir); !e.empty()) throw std::runtime_error(e);
    ModelLoadResult r = load_model(dir);
    if (!r.error.empty()) throw std::runtime_error(r.error);
    loaded = r.model;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_LoadModel(benchmark::State& state) {
  const std::string& dir = fixture().dir;
  for (auto _ : state) {
    ModelLoadResult r = load_model(dir);
    if (!r.error.empty()) state.SkipWithError(r.error.c_str());
    benchmark::DoNotOptimize(r.model);
  }
}
BENCHMARK(BM_LoadModel)->Unit(benchmark::kMillisecond)->UseRealTime();

void predict_one(benchmark::State& state, const AffordanceModel& m) {
  const Eigen::MatrixXd& x = fixture().dataset.features.at("BALAN");
  Eigen::Index row = 0;
  for (auto _ : state) {
    Eigen::MatrixXd y = m.predict(x.middleRows(row, 1));
    benchmark::DoNotOptimize(y.data());
    row = (row + 1) % x.rows();
  }
}

void BM_PredictOneLoaded(benchmark::State& state) {
  predict_one(state, *fixture().loaded);
}
BENCHMARK(BM_PredictOneLoaded)->Unit(benchmark::kMicrosecond);

void BM_PredictOneInMemory(benchmark::State& state) {
  predict_one(state, *fixture().trained);
}
BENCHMARK(BM_PredictOneInMemory)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
