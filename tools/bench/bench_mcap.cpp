// MCAP recording and replay throughput, 5000-point clouds (x y z + normals, 120 KB of
// CDR each, from a simulated tool's surface cloud):
//   BM_DiskRawWrite        the disk itself: 4 MiB writes of the same volume, then fdatasync
//   BM_McapWrite/<codec>   the MCAP writer (4 MiB chunks), then fdatasync
//   BM_McapWriteEncode     the same with PointCloud -> CDR encoding per message
//   BM_McapRead            reading the file back (decompression, chunk and data CRCs)
//   BM_ReplayPassThrough   `replay --fast`: mcap_source -> pass_through through the scheduler
//                          (decompression, CRCs, CDR decoding to PointCloud packets)
// Bytes/s count message bytes. Files go to $AFFORDFLOW_BENCH_DIR (default: the current dir).
// Run: bench_mcap --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "affordflow/dds/codecs.h"
#include "affordflow/engine/graph.h"
#include "affordflow/engine/scheduler.h"
#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"
#include "affordflow/sim/tool_model.h"

namespace fs = std::filesystem;
using namespace affordflow;

namespace {

constexpr int kPoints = 5000;
constexpr int kMessages = 1500;  // ~180 MB of messages per iteration

std::string bench_path(const std::string& name) {
  const char* dir = std::getenv("AFFORDFLOW_BENCH_DIR");
  return (fs::path(dir ? dir : ".") / name).string();
}

/// A rake's surface cloud resampled to 5000 points with millimetre jitter per message.
PointCloud make_cloud(int message) {
  static const sim::ToolModel tool = sim::make_tool("rake", 2);
  PointCloud c;
  c.frame = "hand";
  c.points.resize(kPoints);
  c.normals.resize(kPoints);
  std::mt19937 rng(static_cast<uint32_t>(message));
  std::normal_distribution<float> jitter(0.f, 0.001f);
  for (int k = 0; k < kPoints; ++k) {
    const size_t src = static_cast<size_t>(k) % tool.cloud.size();
    const float jz = jitter(rng);  // one draw per statement: argument order is unspecified
    const float jy = jitter(rng);
    const float jx = jitter(rng);
    c.points[k] = tool.cloud.points[src] + Eigen::Vector3f(jx, jy, jz);
    c.normals[k] = tool.cloud.normals[src];
  }
  return c;
}

const std::vector<std::vector<uint8_t>>& messages() {
  static const std::vector<std::vector<uint8_t>> all = [] {
    std::vector<std::vector<uint8_t>> v;
    auto codec = dds::make_codec_for_port_type("PointCloud");
    for (int i = 0; i < 64; ++i) {  // 64 distinct clouds, cycled
      std::vector<uint8_t> bytes;
      codec->encode_cdr(make_packet<PointCloud>(make_cloud(i), i * 33'333'333), bytes);
      v.push_back(std::move(bytes));
    }
    return v;
  }();
  return all;
}

uint64_t message_bytes() {
  uint64_t n = 0;
  for (int i = 0; i < kMessages; ++i) n += messages()[i % messages().size()].size();
  return n;
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fdatasync(fd);
    ::close(fd);
  }
}

void write_recording(const std::string& path, const std::string& compression,
                     benchmark::State* state) {
  mcap::Writer w;
  mcap::WriterOptions o;
  o.compression = compression;
  if (!w.open(path, o).ok()) {
    if (state) state->SkipWithError("cannot open the output file");
    return;
  }
  const uint16_t s = w.add_schema("sensor_msgs/msg/PointCloud2", "ros2msg",
                                  mcap::ros2::schema_text("sensor_msgs/msg/PointCloud2"));
  const uint16_t c = w.add_channel(s, "/bench/cloud", "cdr",
                                   {{"offered_qos_profiles", mcap::ros2::offered_qos_yaml({})}});
  for (int i = 0; i < kMessages; ++i) {
    const auto& m = messages()[i % messages().size()];
    const uint64_t t = static_cast<uint64_t>(i) * 33'333'333;
    if (!w.write(c, static_cast<uint32_t>(i), t, t, m.data(), m.size()).ok()) {
      if (state) state->SkipWithError("write failed");
      return;
    }
  }
  w.close();
}

void BM_DiskRawWrite(benchmark::State& state) {
  const std::string path = bench_path("bench_mcap_raw.tmp");
  const uint64_t total = message_bytes();
  std::vector<uint8_t> block(4 << 20);
  std::mt19937 rng(1);
  for (auto& b : block) b = static_cast<uint8_t>(rng());
  for (auto _ : state) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    for (uint64_t done = 0; done < total;) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(block.size(), total - done));
      if (::write(fd, block.data(), n) != static_cast<ssize_t>(n)) state.SkipWithError("write");
      done += n;
    }
    ::fdatasync(fd);
    ::close(fd);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * total));
  fs::remove(path);
}
BENCHMARK(BM_DiskRawWrite)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_McapWrite(benchmark::State& state) {
  const std::string compression = state.range(0) == 0 ? "zstd" : state.range(0) == 1 ? "lz4" : "";
  const std::string path = bench_path("bench_mcap_write.mcap");
  messages();
  for (auto _ : state) {
    write_recording(path, compression, &state);
    sync_file(path);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * message_bytes()));
  state.counters["file_MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  state.SetLabel(compression.empty() ? "none" : compression);
  fs::remove(path);
}
BENCHMARK(BM_McapWrite)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_McapWriteEncode(benchmark::State& state) {
  const std::string path = bench_path("bench_mcap_encode.mcap");
  std::vector<PointCloud> clouds;
  for (int i = 0; i < 64; ++i) clouds.push_back(make_cloud(i));
  auto codec = dds::make_codec_for_port_type("PointCloud");
  std::vector<uint8_t> bytes;
  for (auto _ : state) {
    mcap::Writer w;
    w.open(path);
    const uint16_t s = w.add_schema("sensor_msgs/msg/PointCloud2", "ros2msg",
                                    mcap::ros2::schema_text("sensor_msgs/msg/PointCloud2"));
    const uint16_t c = w.add_channel(s, "/bench/cloud", "cdr");
    for (int i = 0; i < kMessages; ++i) {
      const int64_t t = static_cast<int64_t>(i) * 33'333'333;
      auto cloud =
          std::make_shared<const PointCloud>(clouds[static_cast<size_t>(i) % clouds.size()]);
      codec->encode_cdr(make_packet<PointCloud>(cloud, t), bytes);
      w.write(c, static_cast<uint32_t>(i), static_cast<uint64_t>(t), static_cast<uint64_t>(t),
              bytes.data(), bytes.size());
    }
    w.close();
    sync_file(path);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * message_bytes()));
  fs::remove(path);
}
BENCHMARK(BM_McapWriteEncode)->Unit(benchmark::kMillisecond)->UseRealTime();

const std::string& recording() {
  static const std::string path = [] {
    const std::string p = bench_path("bench_mcap_read.mcap");
    write_recording(p, "zstd", nullptr);
    static const std::string to_remove = p;
    std::atexit([] {  // the benchmark leaves nothing behind in the directory it measures
      std::error_code ec;
      fs::remove(to_remove, ec);
    });
    return p;
  }();
  return path;
}

void BM_McapRead(benchmark::State& state) {
  uint64_t bytes = 0;
  recording();  // written before the timing starts
  for (auto _ : state) {
    mcap::Reader r;
    if (!r.open(recording()).ok()) state.SkipWithError("open");
    mcap::RecordCursor cursor(r);
    mcap::MessageView m;
    while (cursor.next_message(&m)) bytes += m.size;
    if (!cursor.error().ok()) state.SkipWithError(cursor.error().message().c_str());
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
}
BENCHMARK(BM_McapRead)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReplayPassThrough(benchmark::State& state) {
  recording();
  const std::string yaml =
      "name: replay_bench\nnodes:\n  source: {type: mcap_source, params: {path: \"" +
      fs::absolute(recording()).string() +
      "\", clouds: [/bench/cloud]}}\n  pass: {type: pass_through}\n"
      "edges:\n  - {from: source.cloud0, to: pass.in}\n";
  LoadResult g = load_graph_text(yaml, "replay_bench.yaml");
  if (!g.ok()) {
    state.SkipWithError("graph does not load");
    return;
  }
  RunOptions options;
  options.threads = 2;
  options.run_dir = fs::temp_directory_path().string();
  uint64_t packets = 0;
  for (auto _ : state) {
    RunSummary s = run_graph(*g.graph, options);
    if (!s.ok) state.SkipWithError(s.error.c_str());
    for (const auto& n : s.nodes)
      if (n.name == "pass") packets += n.fired;
  }
  if (packets != static_cast<uint64_t>(state.iterations()) * kMessages)
    state.SkipWithError("the pass-through did not see every message");
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * message_bytes()));
  state.counters["packets"] =
      static_cast<double>(packets) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ReplayPassThrough)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
