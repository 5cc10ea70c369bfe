// The cost of the Python way in, beside the C++ it calls, in one process: an embedded interpreter
// imports the build tree's affordflow package.
// - Graph round trip: a 5000-point cloud from numpy through a one-node graph (interface input ->
//   pass_through -> interface output) and back as a numpy view, with Graph.run; the baseline is
//   the same run from the same call path with the cloud made in C++ and the output not converted
//   (Graph._round_trip_native): the difference is what Python adds beyond the graph's own time.
// - OMS-EGI BALAN of the 5000-point tool cloud of bench_features: compute_omsegi called from C++,
//   and affordflow.algorithms.omsegi called from Python on the same cloud, once as an (N, 3)
//   numpy array (normals estimated inside, as from C++ without normals) and once as an
//   affordflow.PointCloud carrying its normals.
// Run: bench_python --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "features/normals.h"
#include "features/omsegi.h"
#include "tool_cloud.h"

namespace py = pybind11;

namespace affordflow {
namespace {

const PointCloud& cloud_5k() {
  static const PointCloud c = tool_cloud(5000);
  return c;
}

py::array_t<float> as_array(const std::vector<Eigen::Vector3f>& v) {
  py::array_t<float> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(Eigen::Vector3f));
  return a;
}

/// The interpreter, the package and the Python side of the benchmarks, made once.
struct Python {
  py::scoped_interpreter interpreter;
  py::object ns;
  Python() {
    py::module_::import("sys").attr("path").attr("insert")(0, AFFORDFLOW_PYTHON_DIR);
    ns = py::dict();
    const PointCloud& c = cloud_5k();
    ns["points"] = as_array(c.points);
    ns["normals"] = as_array(c.normals);
    ns["out"] = (std::filesystem::temp_directory_path() / "affordflow_bench_python").string();
    py::exec(R"(
import numpy as np
import affordflow as af
graph = af.Graph.from_text("""
name: round_trip
inputs:
  cloud: {type: PointCloud, to: pass.in}
outputs:
  cloud: {type: PointCloud, from: pass.out}
nodes:
  pass: {type: pass_through}
""", file="round_trip.yaml")
assert graph.ok, graph.validate()
rng = np.random.default_rng(1)
cloud_array = rng.uniform(-0.1, 0.1, (5000, 3)).astype(np.float32)
cloud_with_normals = af.PointCloud(points, normals=normals, frame="hand")

def round_trip():
    r = graph.run(threads=1, out=out, inputs={"cloud": [af.PointCloud(cloud_array, frame="hand")]},
                  outputs=["cloud"])
    return r.outputs["cloud"][0].points

def round_trip_native():
    return graph._round_trip_native(out, "cloud", "cloud", 5000)

def omsegi_numpy():
    return af.algorithms.omsegi(points, preset="BALAN", frame="hand").values

def omsegi_with_normals():
    return af.algorithms.omsegi(cloud_with_normals, preset="BALAN").values
)",
             ns);
  }
};

Python& python() {
  static Python* p = new Python();  // never torn down: benchmark's exit runs after main
  return *p;
}

void BM_GraphRoundTrip5k_Python(benchmark::State& state) {
  py::object f = python().ns["round_trip"];
  for (auto _ : state) {
    py::object a = f();
    benchmark::DoNotOptimize(a.ptr());
  }
}
BENCHMARK(BM_GraphRoundTrip5k_Python)->Unit(benchmark::kMicrosecond);

void BM_GraphRoundTrip5k_NativeBaseline(benchmark::State& state) {
  py::object f = python().ns["round_trip_native"];
  for (auto _ : state) {
    py::object n = f();
    benchmark::DoNotOptimize(n.ptr());
  }
}
BENCHMARK(BM_GraphRoundTrip5k_NativeBaseline)->Unit(benchmark::kMicrosecond);

void BM_OmsEgiBalan5k_EstimatedNormals_Cpp(benchmark::State& state) {
  PointCloud c = cloud_5k();
  c.normals.clear();
  for (auto _ : state) {
    OmsEgiResult r = compute_omsegi(c, OmsEgiSpec{2, 2}, "hand", NormalOptions{});
    benchmark::DoNotOptimize(r.values.data());
  }
}
BENCHMARK(BM_OmsEgiBalan5k_EstimatedNormals_Cpp)->Unit(benchmark::kMicrosecond);

void BM_OmsEgiBalan5k_EstimatedNormals_PythonNumpy(benchmark::State& state) {
  py::object f = python().ns["omsegi_numpy"];
  for (auto _ : state) {
    py::object v = f();
    benchmark::DoNotOptimize(v.ptr());
  }
}
BENCHMARK(BM_OmsEgiBalan5k_EstimatedNormals_PythonNumpy)->Unit(benchmark::kMicrosecond);

void BM_OmsEgiBalan5k_NormalsGiven_Cpp(benchmark::State& state) {
  const PointCloud& c = cloud_5k();
  for (auto _ : state) {
    OmsEgiResult r = compute_omsegi(c, OmsEgiSpec{2, 2}, "hand", NormalOptions{});
    benchmark::DoNotOptimize(r.values.data());
  }
}
BENCHMARK(BM_OmsEgiBalan5k_NormalsGiven_Cpp)->Unit(benchmark::kMicrosecond);

void BM_OmsEgiBalan5k_NormalsGiven_Python(benchmark::State& state) {
  py::object f = python().ns["omsegi_with_normals"];
  for (auto _ : state) {
    py::object v = f();
    benchmark::DoNotOptimize(v.ptr());
  }
}
BENCHMARK(BM_OmsEgiBalan5k_NormalsGiven_Python)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace affordflow

BENCHMARK_MAIN();
