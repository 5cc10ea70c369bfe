// Tool incorporation benchmarks: pose estimation from one 640x480 view against a 5000-point
// model, reconstruction from 5 views, and this project's ICP against PCL's
// IterativeClosestPoint on the same clouds with the same limits (point-to-point, 30 iterations,
// 2 cm correspondence distance, target k-d tree built inside each run for both); and tool
// recognition of one view against the 50 tools of the default library.
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "perception/cloud_filters.h"
#include "perception/icp.h"
#include "perception/incorporation.h"
#include "perception/recognition.h"

namespace {

using namespace affordflow;

struct Scene {
  sim::ToolModel tool;
  sim::Grasp grasp{0, 0};
  std::vector<CameraView> views;
  PointCloud view_cloud;  // hand frame, voxelised 3 mm, moved by a known perturbation
  PointCloud target;      // the oriented model
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    size_t best = 0;
    for (const auto& t : sim::default_library())
      if (t.cloud.size() > best) {
        best = t.cloud.size();
        sc.tool = t;
      }
    for (int k = 0; k < 5; ++k) sc.views.push_back(sim::render_view(sc.tool, sc.grasp, k, 100 + k));
    ViewCloud vc = view_to_cloud(sc.views[0], {});
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.linear() =
        Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    d.translation() = Eigen::Vector3d(0.008, -0.006, 0.004);
    sc.view_cloud = transform_cloud(voxel_grid(vc.cloud, 0.003f), d, "hand");
    // The model pose estimation aligns: the same tool's surface with 5000 points.
    sim::resample_cloud(sc.tool, 5000, 7);
    sc.target = sim::oriented_cloud(sc.tool, sc.grasp);
    return sc;
  }();
  return s;
}

void BM_PoseEstimation(benchmark::State& state) {
  const Scene& s = scene();
  const PoseEstimator est(s.tool.cloud);
  const std::vector<CameraView> one{s.views[0]};
  int ok = 0;
  for (auto _ : state) {
    PoseEstimate e = est.estimate(one);
    ok += e.ok;
    benchmark::DoNotOptimize(e.P);
  }
  state.counters["model_points"] = static_cast<double>(s.tool.cloud.size());
  state.counters["ok_fraction"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_PoseEstimation)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The stages of pose estimation on their own: one view to a filtered hand-frame cloud (of it,
// the segmentation), then the alignment of that cloud to the model.
void BM_ViewToCloud(benchmark::State& state) {
  const Scene& s = scene();
  size_t n = 0;
  for (auto _ : state) {
    ViewCloud vc = view_to_cloud(s.views[0], {});
    n = vc.cloud.size();
    benchmark::DoNotOptimize(vc.cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(n);
}
BENCHMARK(BM_ViewToCloud)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_Segmentation(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    SegmentResult r = segment_closest_blob(s.views[0].depth, {});
    benchmark::DoNotOptimize(r.mask.data.data());
  }
}
BENCHMARK(BM_Segmentation)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_PoseFromCloud(benchmark::State& state) {
  const Scene& s = scene();
  const PoseEstimator est(s.tool.cloud);
  const PointCloud view = view_to_cloud(s.views[0], {}).cloud;
  for (auto _ : state) {
    PoseEstimate e = est.estimate_cloud(view, &s.views[0]);
    benchmark::DoNotOptimize(e.P);
  }
}
BENCHMARK(BM_PoseFromCloud)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_Reconstruct5Views(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    Reconstruction r = reconstruct(s.views, {});
    benchmark::DoNotOptimize(r.model.points.data());
  }
}
BENCHMARK(BM_Reconstruct5Views)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Icp_Affordflow(benchmark::State& state) {
  const Scene& s = scene();
  IcpParams p;
  p.max_iterations = 30;
  p.max_correspondence_m = 0.02;
  p.translation_epsilon_m = 0;
  p.rotation_epsilon_rad = 0;
  IcpResult r;
  for (auto _ : state) {
    const IcpTarget target(s.target);
    r = icp(s.view_cloud.points, target, Eigen::Isometry3d::Identity(), p);
    benchmark::DoNotOptimize(r.transform);
  }
  state.counters["source"] = static_cast<double>(s.view_cloud.size());
  state.counters["target"] = static_cast<double>(s.target.size());
  state.counters["rmse_mm"] = r.rmse_m * 1000;
  state.counters["iterations"] = r.iterations;
}
BENCHMARK(BM_Icp_Affordflow)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Icp_Pcl(benchmark::State& state) {
  const Scene& s = scene();
  pcl::PointCloud<pcl::PointXYZ>::Ptr src(new pcl::PointCloud<pcl::PointXYZ>),
      tgt(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : s.view_cloud.points) src->push_back({p.x(), p.y(), p.z()});
  for (const auto& p : s.target.points) tgt->push_back({p.x(), p.y(), p.z()});
  pcl::PointCloud<pcl::PointXYZ> out;
  double fitness = 0;
  for (auto _ : state) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.setMaximumIterations(30);
    icp.setMaxCorrespondenceDistance(0.02);
    icp.setTransformationEpsilon(0);
    icp.setEuclideanFitnessEpsilon(0);
    icp.align(out);
    fitness = icp.getFitnessScore(0.02);
    benchmark::DoNotOptimize(out.points.data());
  }
  state.counters["source"] = static_cast<double>(src->size());
  state.counters["target"] = static_cast<double>(tgt->size());
  state.counters["rmse_mm"] = std::sqrt(fitness) * 1000;
}
BENCHMARK(BM_Icp_Pcl)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

// Recognition of one view (segmentation and filtering included) against the 50 built-in tools,
// with a classifier of 24 training views per tool (the recognize_tool default; synthesised here
// rather than rendered, which costs the same at recognition time). The views cycle over 25
// tool-poses of random tools and grasps in exploration view 0.
void BM_Recognize50(benchmark::State& state) {
  static const auto setup = [] {
    std::vector<KnownTool> known;
    for (const auto& t : sim::default_library()) known.push_back({t.name, t.family, t.cloud});
    RecognitionParams p;
    p.training_views = 24;
    auto rec = std::make_shared<ToolRecognizer>(std::move(known), p);
    std::vector<CameraView> views;
    const auto lib = sim::default_library();
    for (int i = 0; i < 25; ++i) {
      const auto& tool = lib[static_cast<size_t>(i * 37 % 50)];
      const sim::Grasp g{-90.0 + 7.3 * i, -2.0 + 0.16 * i};
      views.push_back(sim::render_view(tool, g, 0, 500 + static_cast<uint64_t>(i)));
    }
    return std::make_pair(rec, views);
  }();
  const auto& [rec, views] = setup;
  size_t i = 0, known = 0;
  for (auto _ : state) {
    const Recognition r = rec->recognize({&views[i % views.size()]});
    known += r.known;
    ++i;
    benchmark::DoNotOptimize(r.tool);
  }
  state.counters["known_fraction"] =
      static_cast<double>(known) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Recognize50)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
