// bench_dds: DDS streaming between two processes on this machine (local-only profile).
//
//   bench_dds [--domain D] [--points N] [--rate HZ] [--seconds S] [--burst M]
//
// 1. latency: a cloud of N points (with normals) at HZ for S seconds; the subscriber process
//    decodes each to a PointCloud (what dds_subscribe does) and measures send -> decoded
//    latency on CLOCK_MONOTONIC (one clock for both processes); median, p99, max, losses.
// 2. throughput: M clouds as fast as reliable keep-all allows, through the codecs (engine edge:
//    PointCloud -> PointCloud2 -> PointCloud) and raw (a prepared PointCloud2 sample, no
//    conversion: a plain Fast DDS publisher/subscriber pair with the same QoS and payload).
// The subscriber is this program re-executed with `--child MODE`.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/participant.h"

extern char** environ;

namespace {

namespace ad = affordflow::dds;
namespace fdds = eprosima::fastdds::dds;
using affordflow::PointCloud;
using Clock = std::chrono::steady_clock;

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

template <class Qos>
void reliable_keep_all(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(10, 0);
}

/// The subscriber process: mode "latency", "codec" or "raw"; expects `count` messages.
int child(const std::string& mode, int domain, int count) {
  Endpoint e = open_endpoint(domain, "rt/bench/" + mode);
  fdds::DataReaderQos qos = e.participant->subscriber()->get_default_datareader_qos();
  reliable_keep_all(qos);
  auto* reader = e.participant->subscriber()->create_datareader(e.topic, qos);
  auto sample = e.codec->new_sample();
  std::vector<double> latency_us;
  int received = 0;
  int64_t first_ns = 0, last_ns = 0;
  fdds::SampleInfo info;
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (received < count && Clock::now() < deadline) {
    if (reader->take_next_sample(sample.get(), &info) != ReturnCode_t::RETCODE_OK) {
      reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 10'000'000));
      continue;
    }
    if (!info.valid_data) continue;
    if (received == 0) first_ns = now_ns();
    ++received;
    if (mode != "raw") {
      affordflow::Packet p;
      if (!e.codec->decode(sample.get(), &p).ok()) return 3;
      if (mode == "latency") latency_us.push_back((now_ns() - p.timestamp_ns) / 1000.0);
    }
    last_ns = now_ns();
  }
  if (mode == "latency") {
    std::sort(latency_us.begin(), latency_us.end());
    auto q = [&](double f) {
      return latency_us.empty() ? 0.0
                                : latency_us[static_cast<size_t>(f * (latency_us.size() - 1))];
    };
    std::printf("latency: %d of %d clouds, median %.0f us, p99 %.0f us, max %.0f us, lost %d\n",
                received, count, q(0.5), q(0.99), q(1.0), count - received);
  } else {
    const double s = (last_ns - first_ns) * 1e-9;
    std::printf("throughput %-5s: %d of %d clouds in %.3f s = %.0f clouds/s\n", mode.c_str(),
                received, count, s, s > 0 ? (received - 1) / s : 0.0);
  }
  std::fflush(stdout);
  e.participant->subscriber()->delete_datareader(reader);
  return received == count ? 0 : 2;
}

pid_t spawn_child(const char* self, const std::string& mode, int domain, int count) {
  std::string d = std::to_string(domain), c = std::to_string(count);
  std::vector<char*> argv = {const_cast<char*>(self),
                             const_cast<char*>("--child"),
                             const_cast<char*>(mode.c_str()),
                             d.data(),
                             c.data(),
                             nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, self, nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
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
  const auto start = Clock::now();
  for (int i = 0; i < count; ++i) {
    if (mode == "latency") std::this_thread::sleep_until(start + i * period);
    if (mode != "raw" || i == 0) {
      auto packet = affordflow::make_packet<PointCloud>(cloud, now_ns());
      if (!e.codec->encode(packet, sample.get()).ok()) return 3;
    }
    if (!writer->write(sample.get())) std::fprintf(stderr, "write %d failed\n", i);
  }
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0));
  int status = 0;
  waitpid(pid, &status, 0);
  e.participant->publisher()->delete_datawriter(writer);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::strcmp(argv[1], "--child") == 0)
    return child(argv[2], std::atoi(argv[3]), std::atoi(argv[4]));
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "--domain") o.domain = static_cast<int>(v);
    if (k == "--points") o.points = static_cast<int>(v);
    if (k == "--rate") o.rate = v;
    if (k == "--seconds") o.seconds = v;
    if (k == "--burst") o.burst = static_cast<int>(v);
  }
  std::printf("bench_dds: %d-point clouds with normals (%d bytes), local-only profile, domain %d\n",
              o.points, o.points * 24, o.domain);
  int rc = publish(argv[0], "latency", o, static_cast<int>(o.rate * o.seconds));
  rc |= publish(argv[0], "codec", o, o.burst);
  rc |= publish(argv[0], "raw", o, o.burst);
  return rc;
}
