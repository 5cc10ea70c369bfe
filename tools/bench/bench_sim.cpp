// Simulator speed: one drag (simulated time / wall time), and a 640x480 depth frame.
// Run: build/bin/bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {
namespace {

void BM_Drag(benchmark::State& state) {
  const auto tools = default_library();
  double sim_s = 0;
  size_t i = 0;
  for (auto _ : state) {
    const ToolModel& t = tools[(i * 7) % tools.size()];
    ActionResult r = drag(t, {-90.0 + 90.0 * static_cast<double>(i % 3), 0}, 45.0 * (i % 8), i);
    sim_s += r.sim_time_s;
    ++i;
  }
  state.counters["sim_s_per_drag"] = benchmark::Counter(sim_s / static_cast<double>(i));
  state.counters["sim_over_wall"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Drag)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// One 640x480 depth + label + colour frame with noise, one core (Embree with threads=1).
void BM_RenderView(benchmark::State& state) {
  const ToolModel tool = make_tool("rake", 4);
  uint64_t seed = 0;
  View view;  // a camera loop reuses its frame buffers
  for (auto _ : state) {
    render_view_into(tool, {0, 0}, 1, ++seed, CameraConfig{}, view);
    benchmark::DoNotOptimize(view.depth.data.data());
  }
}
BENCHMARK(BM_RenderView)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// The depth frame alone (with noise and labels, no colour image).
void BM_RenderDepthFrame(benchmark::State& state) {
  const ToolModel tool = make_tool("rake", 4);
  CameraConfig cfg;
  cfg.color = false;
  uint64_t seed = 0;
  View view;
  for (auto _ : state) {
    render_view_into(tool, {0, 0}, 1, ++seed, cfg, view);
    benchmark::DoNotOptimize(view.depth.data.data());
  }
}
BENCHMARK(BM_RenderDepthFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_RenderViewNoNoise(benchmark::State& state) {
  const ToolModel tool = make_tool("rake", 4);
  CameraConfig cfg;
  cfg.noise = false;
  View view;
  for (auto _ : state) {
    render_view_into(tool, {0, 0}, 1, 1, cfg, view);
    benchmark::DoNotOptimize(view.depth.data.data());
  }
}
BENCHMARK(BM_RenderViewNoNoise)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace affordflow::sim

BENCHMARK_MAIN();
