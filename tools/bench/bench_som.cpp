// Batch SOM training, the thesis's tool-pose SOM size: a 15 x 20 hexagonal lattice, 5,000 vectors
// of 296 values (the OMS-EGI BALAN length), 100 batch epochs; the production trainer (BMU-search
// threads 1 and 2) beside the plain-loop reference, in the same run.
// Run: build/bin/bench_som --benchmark_repetitions=3 --benchmark_report_aggregates_only
// (AFFORDFLOW_SIMD=portable|avx2 lowers the kernels' instruction set for comparison.)
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <string>

#include "learning/random.h"
#include "learning/simd_matmul.h"
#include "learning/som.h"

namespace affordflow::learning {
namespace {

constexpr int kSamples = 5000;
constexpr int kDim = 296;

/// Histogram-like vectors: a few clusters of non-negative values, rows summing to about 1.
const Eigen::MatrixXd& samples() {
  static const Eigen::MatrixXd x = [] {
    Rng rng(2024);
    Eigen::MatrixXd centres(12, kDim);
    for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = uniform01(rng);
    Eigen::MatrixXd m(kSamples, kDim);
    for (int i = 0; i < kSamples; ++i) {
      const auto c = static_cast<Eigen::Index>(uniform_index(rng, 12));
      for (int k = 0; k < kDim; ++k) {
        m(i, k) = std::max(0.0, centres(c, k) + 0.2 * standard_normal(rng));
      }
      m.row(i) /= m.row(i).sum();
    }
    return m;
  }();
  return x;
}

SomTrainOptions options(int threads) {
  SomTrainOptions o;
  o.epochs = 100;
  o.threads = threads;
  o.seed = 1;
  return o;
}

const SomShape kShape{15, 20, Lattice::kHexagonal};

void BM_SomBatchTrain(benchmark::State& state) {
  const Eigen::MatrixXd& x = samples();
  const SomTrainOptions o = options(static_cast<int>(state.range(0)));
  double qe = 0.0;
  for (auto _ : state) {
    const SomTrainResult r = train_som(x, kShape, o);
    qe = r.quantization_error.back();
    benchmark::DoNotOptimize(r.som.prototypes().data());
  }
  state.counters["final_qe"] = qe;
  state.SetLabel(std::string("simd=") + simd::level_name(simd::active_level()));
}
BENCHMARK(BM_SomBatchTrain)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_SomBatchTrainReference(benchmark::State& state) {
  const Eigen::MatrixXd& x = samples();
  const SomTrainOptions o = options(1);
  for (auto _ : state) {
    const Som som = train_som_batch_reference(x, kShape, o);
    benchmark::DoNotOptimize(som.prototypes().data());
  }
  state.SetLabel("plain loops, double");
}
BENCHMARK(BM_SomBatchTrainReference)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace affordflow::learning

BENCHMARK_MAIN();
