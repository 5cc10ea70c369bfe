// Depth image + CameraInfo -> cloud at 640 x 480 on one core: the two CDR messages as they come off
// the wire or out of a bag decoded and turned into the camera-frame cloud (rays made once per
// calibration, as the depth_to_cloud node keeps them), beside the existing back-projection of the
// simulator's views (seg2cloud, no mask) on the same image and the ray computation itself.
// The image: a seeded scene of depths 0.4 - 3 m with 10 % holes, 16UC1 (mm).
// Run: bench_depth --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <optional>
#include <random>
#include <vector>

#include "affordflow/dds/codecs.h"
#include "affordflow/engine/packet.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/image.h"
#include "perception/depth_cloud.h"
#include "perception/segmentation.h"

namespace affordflow {
namespace {

constexpr int kW = 640, kH = 480;

Image depth_mm() {
  Image img(kW, kH, PixelFormat::kDepth16Mm);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> z(400, 3000);
  std::uniform_real_distribution<float> hole(0.0f, 1.0f);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const bool missing = hole(rng) < 0.1f;
      const int depth = z(rng);
      img.row<uint16_t>(v)[u] = missing ? 0 : static_cast<uint16_t>(depth);
    }
  }
  img.frame = "camera";
  return img;
}

CameraInfo calibration(bool distorted) {
  CameraInfo c;
  c.frame = "camera_depth_optical_frame";
  c.width = kW;
  c.height = kH;
  c.distortion_model = "plumb_bob";
  c.D = distorted ? std::vector<double>{-0.25, 0.08, 0.001, -0.0008, -0.01}
                  : std::vector<double>{0, 0, 0, 0, 0};
  c.K = {525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.P = {525.0, 0, 319.5, 0, 0, 525.0, 239.5, 0, 0, 0, 1, 0};
  return c;
}

std::vector<uint8_t> cdr_of(const char* type, Packet p) {
  std::vector<uint8_t> out;
  auto codec = dds::make_codec_for_port_type(type);
  if (!codec || !codec->encode_cdr(p, out).ok()) std::abort();
  return out;
}

void BM_DepthToCloud640x480_FromCdr(benchmark::State& state) {
  const bool distorted = state.range(0) != 0;
  const std::vector<uint8_t> image_cdr = cdr_of("Image", make_packet<Image>(depth_mm(), 1));
  const std::vector<uint8_t> info_cdr =
      cdr_of("CameraInfo", make_packet<CameraInfo>(calibration(distorted), 1));
  auto image_codec = dds::make_codec_for_port_type("Image");
  auto info_codec = dds::make_codec_for_port_type("CameraInfo");
  std::optional<DepthRays> rays;
  size_t points = 0;
  for (auto _ : state) {
    Packet image, info;
    if (!image_codec->decode_cdr(image_cdr.data(), image_cdr.size(), &image).ok() ||
        !info_codec->decode_cdr(info_cdr.data(), info_cdr.size(), &info).ok())
      state.SkipWithError("decode failed");
    const CameraInfo& c = info.get<CameraInfo>();
    if (!rays || !(rays->info == c)) rays = make_depth_rays(c, false);
    DepthCloudResult r = depth_to_cloud(image.get<Image>(), *rays);
    points = r.cloud.size();
    benchmark::DoNotOptimize(r.cloud.points.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_DepthToCloud640x480_FromCdr)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Seg2cloud640x480_Baseline(benchmark::State& state) {
  const Image depth = depth_mm();
  CameraIntrinsics in;
  for (auto _ : state) {
    PointCloud c = seg2cloud(depth, Image(), in, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(c.points.data());
  }
}
BENCHMARK(BM_Seg2cloud640x480_Baseline)->Unit(benchmark::kMicrosecond);

void BM_DepthRays640x480(benchmark::State& state) {
  const CameraInfo c = calibration(state.range(0) != 0);
  for (auto _ : state) {
    DepthRays r = make_depth_rays(c, false);
    benchmark::DoNotOptimize(r.xy.data());
  }
}
BENCHMARK(BM_DepthRays640x480)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace affordflow

BENCHMARK_MAIN();
