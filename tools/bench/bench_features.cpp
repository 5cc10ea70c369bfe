// Speed of the functional features on one core: OMS-EGI with normals given, normal estimation
// (k = 20) with the grid and the k-d tree backends, and PCL's NormalEstimation on the same
// cloud in the same run; plus the thesis's 5 cm radius setting and the 2D shape features.
// The cloud: 5000 points spread by area over a tool-like surface (a 20 cm handle, a 10 x 2 x
// 4 cm head), seeded. With ../shared/data/thesis-tools present, hoe0.pcd (4733 points) too.
// Run: bench_features --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "features/normals.h"
#include "features/omsegi.h"
#include "features/shape2d.h"
#include "io/cloud_io.h"
#include "tool_cloud.h"

// PCL's headers trip -Wshadow and friends; they are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#pragma GCC diagnostic pop

namespace affordflow {
namespace {

const PointCloud& cloud_5k() {
  static const PointCloud c = tool_cloud(5000);
  return c;
}

const PointCloud* thesis_hoe() {
  static const PointCloud* c = [] {
    const char* path = "../shared/data/thesis-tools/clouds/hoe0.pcd";
    if (!std::filesystem::exists(path)) return static_cast<PointCloud*>(nullptr);
    CloudReadResult r = read_cloud_file(path, true);
    if (!r.error.empty()) return static_cast<PointCloud*>(nullptr);
    return new PointCloud(std::move(r.cloud));
  }();
  return c;
}

void BM_OmsEgi_NormalsGiven_5k(benchmark::State& state, OmsEgiSpec spec) {
  const PointCloud& c = cloud_5k();
  for (auto _ : state) {
    OmsEgiResult r = compute_omsegi(c, spec, "hand", NormalOptions{});
    benchmark::DoNotOptimize(r.values.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}
BENCHMARK_CAPTURE(BM_OmsEgi_NormalsGiven_5k, BALAN, OmsEgiSpec{2, 2})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OmsEgi_NormalsGiven_5k, OCCUP, OmsEgiSpec{3, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OmsEgi_NormalsGiven_5k, EGI, OmsEgiSpec{0, 6})->Unit(benchmark::kMicrosecond);

void run_normals(benchmark::State& state, const PointCloud& c, NormalOptions o) {
  std::vector<Eigen::Vector3f> normals;
  for (auto _ : state) {
    estimate_normals(c.points, o, normals);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}

void BM_Normals_Knn20_Grid_5k(benchmark::State& state) {
  run_normals(state, cloud_5k(), {});
}
BENCHMARK(BM_Normals_Knn20_Grid_5k)->Unit(benchmark::kMillisecond);

void BM_Normals_Knn20_KdTree_5k(benchmark::State& state) {
  NormalOptions o;
  o.backend = NeighbourBackend::kKdTree;
  run_normals(state, cloud_5k(), o);
}
BENCHMARK(BM_Normals_Knn20_KdTree_5k)->Unit(benchmark::kMillisecond);

void run_pcl(benchmark::State& state, const PointCloud& c, int k, double radius) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& p : c.points) in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::Normal> out;
  for (auto _ : state) {
    // A new tree per run, as ours builds its grid per run.
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(in);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    if (radius > 0) {
      ne.setRadiusSearch(radius);
    } else {
      ne.setKSearch(k);
    }
    ne.setViewPoint(0.0f, 0.0f, 0.0f);
    ne.compute(out);
    benchmark::DoNotOptimize(out.points.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}

void BM_Normals_Knn20_PCL_5k(benchmark::State& state) {
  run_pcl(state, cloud_5k(), 20, 0.0);
}
BENCHMARK(BM_Normals_Knn20_PCL_5k)->Unit(benchmark::kMillisecond);

void BM_Normals_Radius5cm_Grid_5k(benchmark::State& state) {
  NormalOptions o;
  o.neighbours.kind = NeighbourQuery::Kind::kRadius;
  o.neighbours.radius = 0.05f;
  run_normals(state, cloud_5k(), o);
}
BENCHMARK(BM_Normals_Radius5cm_Grid_5k)->Unit(benchmark::kMillisecond);

void BM_Normals_Radius5cm_PCL_5k(benchmark::State& state) {
  run_pcl(state, cloud_5k(), 0, 0.05);
}
BENCHMARK(BM_Normals_Radius5cm_PCL_5k)->Unit(benchmark::kMillisecond);

void BM_Normals_Knn20_Grid_ThesisHoe0(benchmark::State& state) {
  const PointCloud* c = thesis_hoe();
  if (!c) {
    state.SkipWithError("../shared/data/thesis-tools/clouds/hoe0.pcd not found");
    return;
  }
  run_normals(state, *c, {});
}
BENCHMARK(BM_Normals_Knn20_Grid_ThesisHoe0)->Unit(benchmark::kMillisecond);

void BM_Normals_Knn20_PCL_ThesisHoe0(benchmark::State& state) {
  const PointCloud* c = thesis_hoe();
  if (!c) {
    state.SkipWithError("../shared/data/thesis-tools/clouds/hoe0.pcd not found");
    return;
  }
  run_pcl(state, *c, 20, 0.0);
}
BENCHMARK(BM_Normals_Knn20_PCL_ThesisHoe0)->Unit(benchmark::kMillisecond);

void BM_Shape2d_256(benchmark::State& state) {
  Image m(256, 256, PixelFormat::kGray8);
  cv::Mat view(256, 256, CV_8UC1, m.data.data());
  cv::rectangle(view, cv::Point(110, 20), cv::Point(140, 235), cv::Scalar(255), cv::FILLED);
  cv::rectangle(view, cv::Point(60, 20), cv::Point(200, 50), cv::Scalar(255), cv::FILLED);
  for (auto _ : state) {
    Shape2dResult r = compute_shape2d(m, {});
    benchmark::DoNotOptimize(r.values.data());
  }
}
BENCHMARK(BM_Shape2d_256)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace affordflow

BENCHMARK_MAIN();
