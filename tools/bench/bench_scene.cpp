// Scene map speed: fusing one 640x480 head-camera frame of a table with 5 objects into the
// OctoMap, and finding the objects in the map; rendering the frame beside them as a baseline.
// Run: build/bin/bench_scene --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <vector>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "scene/scene_map.h"

namespace affordflow {
namespace {

std::vector<sim::TriangleMesh> five_objects() {
  const double table = sim::WorldConfig{}.table_z;
  std::vector<sim::TriangleMesh> out(5);
  for (int i = 0; i < 5; ++i) {
    if (i % 2) {
      out[i].append_cylinder(Eigen::Vector3d(-0.35 - 0.05 * i, -0.25 + 0.12 * i, table), 0.03,
                             0.06);
    } else {
      sim::Box b;
      b.half = Eigen::Vector3d(0.03, 0.025, 0.03);
      b.center = Eigen::Vector3d(-0.35 - 0.05 * i, -0.25 + 0.12 * i, table + 0.03);
      out[i].append_box(b);
    }
  }
  return out;
}

const Eigen::Vector3d kGaze(-0.42, 0.0, -0.155);

void BM_RenderTableView(benchmark::State& state) {
  const auto objects = five_objects();
  uint64_t seed = 0;
  for (auto _ : state) {
    CameraView v = sim::render_table_view(objects, {}, kGaze, ++seed);
    benchmark::DoNotOptimize(v.depth.data.data());
  }
}
BENCHMARK(BM_RenderTableView)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// The third frame into a map that holds two (the steady state: most voxels known already), at
// the default resolution and stride and at 5 mm.
void BM_FuseFrame(benchmark::State& state) {
  scene::SceneMapOptions o;
  o.resolution = state.range(0) / 1000.0;
  o.pixel_stride = static_cast<int>(state.range(1));
  const auto objects = five_objects();
  std::vector<CameraView> frames;
  for (uint64_t s = 1; s <= 3; ++s) frames.push_back(sim::render_table_view(objects, {}, kGaze, s));
  for (auto _ : state) {
    state.PauseTiming();
    scene::SceneMap map(o);
    map.insert(frames[0]);
    map.insert(frames[1]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(map.insert(frames[2]));
  }
}
BENCHMARK(BM_FuseFrame)
    ->ArgNames({"res_mm", "stride"})
    ->Args({10, 5})  // the defaults
    ->Args({5, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

void BM_FindObjects(benchmark::State& state) {
  const auto objects = five_objects();
  scene::SceneMap map;
  for (uint64_t s = 1; s <= 3; ++s) map.insert(sim::render_table_view(objects, {}, kGaze, s));
  for (auto _ : state) benchmark::DoNotOptimize(map.objects());
}
BENCHMARK(BM_FindObjects)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace affordflow

BENCHMARK_MAIN();
