// bench_dds: DDS streaming between two processes on this machine (local-only profile).
//
//   bench_dds [--domain D] [--points N] [--rate HZ] [--seconds S] [--burst M] [--reps R]
//             [--engine-threads T]
//
// 1. latency: a cloud of N points (with normals) at HZ for S seconds; the subscriber process
//    decodes each to a PointCloud (what dds_subscribe does) and measures send -> decoded
//    latency on CLOCK_MONOTONIC (one clock for both processes); median, p99, max, losses.
// 2. throughput, R repetitions of each, interleaved, medians reported: M clouds as fast as the
//    edge QoS (edge_qos.h: reliable, keep-all, bounded history) allows,
//    - engine: a real engine-to-engine edge: a graph in this process (a cloud source) and a graph
//      in the child (a sink) joined by the edge process placement makes (process_edge_send ->
//      DDS -> process_edge_receive), both run by the scheduler with T worker threads (default 2);
//    - codec: the codecs alone on a plain writer/reader (PointCloud -> PointCloud2 -> PointCloud);
//    - raw: a prepared PointCloud2 sample, no conversion: a plain Fast DDS publisher/subscriber
//      pair with the same QoS and payload.
//    Rates are counted at the receiver, from its first to its last cloud.
// The subscriber is this program re-executed with `--child MODE`.
//
// --soak W (seconds, with --seconds long; tools/soak.sh runs it for 10 minutes): only the
// latency stream, and both processes print a line every W seconds: the window's clouds, lost
// ones, latency median / p99 / max and their resident memory, so that drift shows.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/edge_qos.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/placement.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"
#include "affordflow/types/point_cloud.h"

extern char** environ;

namespace {

namespace ad = affordflow::dds;
namespace fdds = eprosima::fastdds::dds;
using affordflow::PointCloud;
using Clock = std::chrono::steady_clock;

/// Resident memory of this process, kB (VmRSS).
long rss_kb() {
  long kb = -1;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmRSS: %ld", &kb) == 1) break;
    std::fclose(f);
  }
  return kb;
}

/// --soak: seconds of a reporting window (0: one summary at the end). The child reads it from
/// BENCH_DDS_WINDOW.
double g_window_s = 0;

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

struct Options {
  int domain = 90;
  int points = 5000;
  double rate = 30;
  double seconds = 10;
  int burst = 2000;
  int reps = 5;
};

PointCloud make_cloud(int n) {
  PointCloud c;
  c.frame = "hand";
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(0.001f * i, 0.002f * i, 0.5f);
    c.normals.emplace_back(0, 0, 1);
  }
  return c;
}

struct Endpoint {
  std::shared_ptr<ad::Participant> participant;
  std::unique_ptr<ad::TopicCodec> codec;
  fdds::Topic* topic = nullptr;
};

Endpoint open_endpoint(int domain, const std::string& topic) {
  Endpoint e;
  affordflow::Status s;
  e.participant = ad::Participant::create({domain, "local"}, &s);
  if (!e.participant) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    std::exit(1);
  }
  e.codec = ad::make_codec_for_port_type("PointCloud");
  e.topic = e.participant->topic(topic, *e.codec, &s);
  return e;
}

/// The QoS of an engine edge between processes (what process_edge_send/receive use).
template <class Qos>
void reliable_keep_all(Qos& q) {
  ad::edge_data_qos(q);
}

// --- the engine edge: a source graph here, a sink graph in the child ----------------------

struct BenchSourceParams {
  int64_t count = 1000;
  int64_t points = 5000;
  template <class V>
  void visit(V& v) {
    v("count", count, "clouds", affordflow::at_least(1));
    v("points", points, "points per cloud", affordflow::at_least(1));
  }
};

/// Emits one shared cloud `count` times, as fast as back-pressure allows.
class BenchCloudSource : public affordflow::Node {
 public:
  static constexpr const char* kType = "bench_cloud_source";
  using Params = BenchSourceParams;
  struct Ports {
    affordflow::OutputPort<PointCloud> cloud;
  };
  static Ports declare(affordflow::NodeDecl& d, const Params&) {
    return {d.output<PointCloud>("cloud", "the same cloud, count times")};
  }
  BenchCloudSource(const Params& p, Ports ports)
      : p_(p),
        ports_(ports),
        cloud_(std::make_shared<const PointCloud>(make_cloud(static_cast<int>(p.points)))) {}
  affordflow::Status process(affordflow::ProcessContext& ctx) override {
    ctx.emit(ports_.cloud, cloud_, now_ns());
    if (++sent_ >= p_.count) ctx.end_of_stream();
    return affordflow::Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::shared_ptr<const PointCloud> cloud_;
  int64_t sent_ = 0;
};
AFFORDFLOW_REGISTER_NODE(BenchCloudSource);

struct BenchSinkParams {
  template <class V>
  void visit(V&) {}
};

/// Counts clouds and times the first and the last.
class BenchCloudSink : public affordflow::Node {
 public:
  static constexpr const char* kType = "bench_cloud_sink";
  using Params = BenchSinkParams;
  struct Ports {
    affordflow::InputPort<PointCloud> in;
  };
  static Ports declare(affordflow::NodeDecl& d, const Params&) {
    return {d.input<PointCloud>("in", "clouds")};
  }
  BenchCloudSink(const Params&, Ports ports) : ports_(ports) {}
  affordflow::Status process(affordflow::ProcessContext& ctx) override {
    if (ctx.get(ports_.in).size() == 0) return affordflow::Status::Error("empty cloud");
    if (received == 0) first_ns = now_ns();
    last_ns = now_ns();
    ++received;
    return affordflow::Status::Ok();
  }
  static inline int received = 0;
  static inline int64_t first_ns = 0, last_ns = 0;

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(BenchCloudSink);

std::string engine_graph(int count, int points) {
  return "name: bench_edge\nnodes:\n  src: {type: bench_cloud_source, params: {count: " +
         std::to_string(count) + ", points: " + std::to_string(points) +
         "}}\n  sink: {type: bench_cloud_sink, process: b}\nedges:\n  - {from: src.cloud, to: "
         "sink.in}\n";
}

/// Runs `process` of the bench graph; the run id names the edge topic.
/// Worker threads of each engine graph (--engine-threads; the child gets it on its command line).
int g_engine_threads = 2;

bool run_engine_part(const std::string& process, const std::string& run_id, int count, int points) {
  affordflow::LoadResult r = affordflow::load_graph_text(engine_graph(count, points), "bench");
  if (!r.ok()) {
    std::fprintf(stderr, "bench graph: %s\n", r.diagnostics.front().message.c_str());
    return false;
  }
  affordflow::Graph part;
  affordflow::Status s = ad::graph_for_process(*r.graph, process, run_id, &part);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return false;
  }
  affordflow::RunOptions options;
  options.threads = g_engine_threads;
  affordflow::RunSummary summary = affordflow::run_graph(part, options);
  if (!summary.ok) std::fprintf(stderr, "%s: %s\n", process.c_str(), summary.error.c_str());
  return summary.ok;
}

/// The child's result, for the parent's medians.
void write_rate(const std::string& file, double rate) {
  if (FILE* f = std::fopen(file.c_str(), "w")) {
    std::fprintf(f, "%.3f\n", rate);
    std::fclose(f);
  }
}

/// The subscriber process: mode "latency", "codec", "raw" or "engine"; expects `count` messages.
int child(const std::string& mode, int domain, int count, const std::string& result) {
  if (mode.rfind("engine:", 0) == 0) {
    ::setenv("AFFORDFLOW_DDS_DOMAIN", std::to_string(domain).c_str(), 1);
    const bool ok = run_engine_part("b", mode.substr(7), count, 5000);
    const double s = (BenchCloudSink::last_ns - BenchCloudSink::first_ns) * 1e-9;
    const double rate = s > 0 ? (BenchCloudSink::received - 1) / s : 0.0;
    std::printf("throughput engine: %d of %d clouds in %.3f s = %.0f clouds/s\n",
                BenchCloudSink::received, count, s, rate);
    std::fflush(stdout);
    write_rate(result, rate);
    return ok && BenchCloudSink::received == count ? 0 : 2;
  }
  Endpoint e = open_endpoint(domain, "rt/bench/" + mode);
  fdds::DataReaderQos qos = e.participant->subscriber()->get_default_datareader_qos();
  reliable_keep_all(qos);
  auto* reader = e.participant->subscriber()->create_datareader(e.topic, qos);
  auto sample = e.codec->new_sample();
  std::vector<double> latency_us;
  int received = 0;
  int64_t first_ns = 0, last_ns = 0;
  fdds::SampleInfo info;
  // Soak windows: latencies and counts of the current window, printed when it ends.
  std::vector<double> window_us;
  int window = 0, window_received = 0;
  int64_t window_start_ns = 0;
  auto end_window = [&](bool last) {
    std::sort(window_us.begin(), window_us.end());
    auto q = [&](double f) {
      return window_us.empty() ? 0.0 : window_us[static_cast<size_t>(f * (window_us.size() - 1))];
    };
    std::printf(
        "window %d (subscriber): %d clouds, median %.0f us, p99 %.0f us, max %.0f us, "
        "rss %ld kB%s\n",
        window, window_received, q(0.5), q(0.99), q(1.0), rss_kb(), last ? " (last)" : "");
    std::fflush(stdout);
    window_us.clear();
    window_received = 0;
    ++window;
  };
  // A soak lasts its --seconds (BENCH_DDS_SECONDS) and two more minutes at most.
  const char* soak_s = std::getenv("BENCH_DDS_SECONDS");
  const auto deadline = Clock::now() + std::chrono::seconds(120) +
                        std::chrono::seconds(g_window_s > 0 && soak_s ? std::atoi(soak_s) : 0);
  while (received < count && Clock::now() < deadline) {
    if (g_window_s > 0 && window_start_ns > 0 &&
        now_ns() - window_start_ns >= static_cast<int64_t>((window + 1) * g_window_s * 1e9))
      end_window(false);
    if (reader->take_next_sample(sample.get(), &info) != ReturnCode_t::RETCODE_OK) {
      reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 10'000'000));
      continue;
    }
    if (!info.valid_data) continue;
    if (received == 0) first_ns = window_start_ns = now_ns();
    ++received;
    if (mode != "raw") {
      affordflow::Packet p;
      if (!e.codec->decode(sample.get(), &p).ok()) return 3;
      if (mode == "latency") {
        const double us = (now_ns() - p.timestamp_ns) / 1000.0;
        if (g_window_s > 0) {
          window_us.push_back(us);
          ++window_received;
        } else {
          latency_us.push_back(us);
        }
      }
    }
    last_ns = now_ns();
  }
  if (g_window_s > 0) end_window(true);
  if (mode == "latency" && g_window_s > 0) {
    std::printf("soak: %d of %d clouds received, lost %d\n", received, count, count - received);
  } else if (mode == "latency") {
    std::sort(latency_us.begin(), latency_us.end());
    auto q = [&](double f) {
      return latency_us.empty() ? 0.0
                                : latency_us[static_cast<size_t>(f * (latency_us.size() - 1))];
    };
    std::printf("latency: %d of %d clouds, median %.0f us, p99 %.0f us, max %.0f us, lost %d\n",
                received, count, q(0.5), q(0.99), q(1.0), count - received);
  } else {
    const double s = (last_ns - first_ns) * 1e-9;
    const double rate = s > 0 ? (received - 1) / s : 0.0;
    std::printf("throughput %-6s: %d of %d clouds in %.3f s = %.0f clouds/s\n", mode.c_str(),
                received, count, s, rate);
    write_rate(result, rate);
  }
  std::fflush(stdout);
  e.participant->subscriber()->delete_datareader(reader);
  return received == count ? 0 : 2;
}

std::string result_file(const std::string& mode) {
  return "/tmp/bench_dds_" + std::to_string(::getpid()) + "_" + mode.substr(0, mode.find(':'));
}

pid_t spawn_child(const char* self, const std::string& mode, int domain, int count) {
  std::string d = std::to_string(domain), c = std::to_string(count), r = result_file(mode),
              t = std::to_string(g_engine_threads);
  std::vector<char*> argv = {const_cast<char*>(self),
                             const_cast<char*>("--child"),
                             const_cast<char*>(mode.c_str()),
                             d.data(),
                             c.data(),
                             r.data(),
                             t.data(),
                             nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, self, nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

int wait_child(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

/// The engine edge: this process runs the source graph, the child the sink graph.
int publish_engine(const char* self, const Options& o, int count, int rep) {
  const std::string run_id = std::to_string(::getpid()) + "_" + std::to_string(rep);
  pid_t pid = spawn_child(self, "engine:" + run_id, o.domain, count);
  ::setenv("AFFORDFLOW_DDS_DOMAIN", std::to_string(o.domain).c_str(), 1);
  const bool ok = run_engine_part("main", run_id, count, o.points);
  const int rc = wait_child(pid);
  return ok ? rc : 1;
}

int publish(const char* self, const std::string& mode, const Options& o, int count) {
  pid_t pid = spawn_child(self, mode, o.domain, count);
  Endpoint e = open_endpoint(o.domain, "rt/bench/" + mode);
  fdds::DataWriterQos qos = e.participant->publisher()->get_default_datawriter_qos();
  reliable_keep_all(qos);
  auto* writer = e.participant->publisher()->create_datawriter(e.topic, qos);
  fdds::PublicationMatchedStatus matched;
  for (int i = 0; i < 1000 && matched.current_count < 1; ++i) {
    writer->get_publication_matched_status(matched);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto cloud = std::make_shared<const PointCloud>(make_cloud(o.points));
  auto sample = e.codec->new_sample();
  const auto period = std::chrono::duration<double>(1.0 / o.rate);
  int failed_writes = 0, last_rc = 0;
  double failed_s = 0;
  const auto start = Clock::now();
  int window = 0;
  for (int i = 0; i < count; ++i) {
    if (mode == "latency") std::this_thread::sleep_until(start + i * period);
    if (g_window_s > 0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= (window + 1) * g_window_s) {
      std::printf("window %d (publisher): %d clouds sent so far, rss %ld kB\n", window, i,
                  rss_kb());
      std::fflush(stdout);
      ++window;
    }
    if (mode != "raw" || i == 0) {
      auto packet = affordflow::make_packet<PointCloud>(cloud, now_ns());
      if (!e.codec->encode(packet, sample.get()).ok()) return 3;
    }
    // A full history makes write() fail: retried, as the engine's edge sender does (nothing
    // may be lost), for up to 30 s.
    const auto give_up = Clock::now() + std::chrono::seconds(30);
    for (;;) {
      const auto t0 = Clock::now();
      const ReturnCode_t rc = writer->write(sample.get(), fdds::HANDLE_NIL);
      if (rc == ReturnCode_t::RETCODE_OK) break;
      ++failed_writes;
      failed_s += std::chrono::duration<double>(Clock::now() - t0).count();
      last_rc = rc();
      if (Clock::now() > give_up) {
        std::fprintf(stderr, "write %d failed for 30 s\n", i);
        break;
      }
    }
  }
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0));
  if (failed_writes > 0)
    std::printf("  (%s: %d write(s) held back by a full history, %.3f s in them, last rc %d)\n",
                mode.c_str(), failed_writes, failed_s, last_rc);
  const int rc = wait_child(pid);
  e.participant->publisher()->delete_datawriter(writer);
  return rc;
}

double read_rate(const std::string& mode) {
  double rate = 0;
  if (FILE* f = std::fopen(result_file(mode).c_str(), "r")) {
    if (std::fscanf(f, "%lf", &rate) != 1) rate = 0;
    std::fclose(f);
  }
  std::remove(result_file(mode).c_str());
  return rate;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty()      ? 0.0
         : v.size() % 2 ? v[v.size() / 2]
                        : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 7 && std::strcmp(argv[1], "--child") == 0) {
    g_engine_threads = std::atoi(argv[6]);
    if (const char* w = std::getenv("BENCH_DDS_WINDOW")) g_window_s = std::atof(w);
    return child(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), argv[5]);
  }
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "--domain") o.domain = static_cast<int>(v);
    if (k == "--points") o.points = static_cast<int>(v);
    if (k == "--rate") o.rate = v;
    if (k == "--seconds") o.seconds = v;
    if (k == "--burst") o.burst = static_cast<int>(v);
    if (k == "--reps") o.reps = std::max(1, static_cast<int>(v));
    if (k == "--engine-threads") g_engine_threads = std::max(1, static_cast<int>(v));
    if (k == "--soak") g_window_s = std::max(1.0, v);
  }
  if (g_window_s > 0) {
    ::setenv("BENCH_DDS_WINDOW", std::to_string(g_window_s).c_str(), 1);  // for the child
    ::setenv("BENCH_DDS_SECONDS", std::to_string(static_cast<int>(o.seconds)).c_str(), 1);
    std::printf("bench_dds --soak: %d-point clouds at %.0f Hz for %.0f s, a report every %.0f s\n",
                o.points, o.rate, o.seconds, g_window_s);
    return publish(argv[0], "latency", o, static_cast<int>(o.rate * o.seconds));
  }
  if (!affordflow::NodeRegistry::instance().check().empty()) {
    std::fprintf(stderr, "bench_dds: bad node declarations\n");
    return 1;
  }
  std::printf(
      "bench_dds: %d-point clouds with normals (%d bytes), local-only profile, domain %d, engine "
      "graphs on %d worker thread(s)\n",
      o.points, o.points * 24, o.domain, g_engine_threads);
  int rc = publish(argv[0], "latency", o, static_cast<int>(o.rate * o.seconds));
  std::vector<double> engine, codec, raw;
  for (int rep = 0; rep < o.reps; ++rep) {
    rc |= publish_engine(argv[0], o, o.burst, rep);
    engine.push_back(read_rate("engine"));
    rc |= publish(argv[0], "codec", o, o.burst);
    codec.push_back(read_rate("codec"));
    rc |= publish(argv[0], "raw", o, o.burst);
    raw.push_back(read_rate("raw"));
  }
  const double me = median(engine), mc = median(codec), mr = median(raw);
  std::vector<double> paired;  // engine/raw of the same repetition (neighbours in time)
  for (size_t i = 0; i < engine.size(); ++i)
    if (raw[i] > 0) paired.push_back(100 * engine[i] / raw[i]);
  std::printf(
      "medians of %d: engine edge %.0f clouds/s, codec %.0f clouds/s, raw %.0f clouds/s; "
      "engine/raw %.0f%%, codec/raw %.0f%%; median of the per-repetition engine/raw ratios "
      "%.0f%% (min %.0f%%, max %.0f%%)\n",
      o.reps, me, mc, mr, mr > 0 ? 100 * me / mr : 0.0, mr > 0 ? 100 * mc / mr : 0.0,
      median(paired), paired.empty() ? 0.0 : *std::min_element(paired.begin(), paired.end()),
      paired.empty() ? 0.0 : *std::max_element(paired.begin(), paired.end()));
  return rc;
}
