// `affordflow record` from DDS: 150 clouds of 5000 points (x y z + normals) published at 30 Hz
// by a replaying graph (mcap_source at rate 1 -> dds_publish, reliable) are all recorded, in
// order, with zstd chunks. Runs inside a private network namespace when root (only loopback),
// on its own domain id.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "affordflow/dds/codecs.h"
#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"
#include "affordflow/types/point_cloud.h"

namespace fs = std::filesystem;
using namespace affordflow;

namespace {

constexpr int kClouds = 150;
constexpr int kPoints = 5000;
constexpr int64_t kPeriodNs = 33'333'333;

bool isolated() {
  return ::geteuid() == 0 && fs::exists("/usr/bin/unshare") && fs::exists("/usr/sbin/ip");
}

/// The clouds to publish, as a recording with 30 Hz log times.
void make_source(const std::string& path) {
  mcap::Writer w;
  ASSERT_TRUE(w.open(path).ok());
  auto codec = dds::make_codec_for_port_type("PointCloud");
  const uint16_t s =
      w.add_schema(codec->ros_type(), "ros2msg", mcap::ros2::schema_text(codec->ros_type()));
  const uint16_t c = w.add_channel(s, "/bench/cloud", "cdr");
  std::vector<uint8_t> bytes;
  for (int i = 0; i < kClouds; ++i) {
    PointCloud cloud;
    cloud.frame = "hand";
    cloud.points.resize(kPoints);
    cloud.normals.resize(kPoints);
    for (int k = 0; k < kPoints; ++k) {
      cloud.points[k] = Eigen::Vector3f(0.001f * k, 0.01f * i, 0.1f);
      cloud.normals[k] = Eigen::Vector3f(0, 0, 1);
    }
    const int64_t t = i * kPeriodNs;
    ASSERT_TRUE(codec->encode_cdr(make_packet<PointCloud>(cloud, t), bytes).ok());
    ASSERT_TRUE(w.write(c, static_cast<uint32_t>(i), static_cast<uint64_t>(t),
                        static_cast<uint64_t>(t), bytes.data(), bytes.size())
                    .ok());
  }
  ASSERT_TRUE(w.close().ok());
}

}  // namespace

TEST(McapDdsRecord, ThirtyHertzCloudsLoseNothing) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "affordflow CLI not built";
  const fs::path dir =
      fs::temp_directory_path() / ("affordflow_mcap_dds_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  make_source((dir / "source.mcap").string());
  const int domain = 120 + ::getpid() % 100;
  {
    std::ofstream g(dir / "publish.yaml");
    g << "name: publish_clouds\nnodes:\n"
         "  source: {type: mcap_source, params: {path: source.mcap, clouds: [/bench/cloud], "
         "rate: 1.0}}\n"
         "  publish:\n    type: dds_publish\n    params: {topic: /bench/cloud, type: PointCloud, "
         "reliability: reliable, history: keep_all, domain: "
      << domain
      << ", wait_for_subscribers: 1, wait_timeout_s: 30, linger_s: 1}\n"
         "edges:\n  - {from: source.cloud0, to: publish.in}\n";
  }
  const std::string script = (dir / "scenario.sh").string();
  {
    std::ofstream s(script);
    s << "set -u\ncd " << dir.string() << "\n"
      << "export FASTRTPS_DEFAULT_PROFILES_FILE=" << LOCAL_PROFILE_XML << "\n"
      << "unset AFFORDFLOW_DDS_PROFILE AFFORDFLOW_DDS_DOMAIN\n"
      << AFFORDFLOW_CLI << " run publish.yaml --out pub --quiet > pub.log 2>&1 &\n"
      << "PUB=$!\n"
      << AFFORDFLOW_CLI << " record -o rec.mcap /bench/cloud --domain " << domain << " --count "
      << kClouds << " --duration 60 --wait 30 > rec.log 2>&1\n"
      << "REC=$?\nwait $PUB\nPUBRC=$?\ncat rec.log pub.log\n"
      << "echo \"recorder=$REC publisher=$PUBRC\"\n[ $REC = 0 ] && [ $PUBRC = 0 ]\n";
  }
  std::string cmd = isolated() ? "unshare -n bash -c 'ip link set lo up && bash " + script + "'"
                               : "bash " + script;
  cmd += " 2>&1";
  std::string output;
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_TRUE(p);
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) output.append(buf, n);
  const int st = ::pclose(p);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << output;

  mcap::Reader r;
  ASSERT_TRUE(r.open((dir / "rec.mcap").string()).ok());
  const auto& s = r.summary();
  EXPECT_EQ(s.profile, "ros2");
  ASSERT_EQ(s.channels.size(), 1u);
  const auto& ch = s.channels.begin()->second;
  EXPECT_EQ(ch.topic, "/bench/cloud");
  EXPECT_EQ(ch.message_encoding, "cdr");
  EXPECT_NE(ch.metadata.at("offered_qos_profiles").find("reliability: 1"), std::string::npos);
  EXPECT_EQ(s.schemas.at(ch.schema_id).name, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(s.statistics.message_count, static_cast<uint64_t>(kClouds)) << output;
  for (const auto& c : s.chunks) EXPECT_EQ(c.compression, "zstd");
  ASSERT_FALSE(s.metadata.empty());
  // Every cloud, in order, intact.
  auto codec = dds::make_codec_for_port_type("PointCloud");
  mcap::RecordCursor cursor(r);
  mcap::MessageView m;
  int i = 0;
  uint64_t first_log = 0, last_log = 0;
  while (cursor.next_message(&m)) {
    Packet pk;
    ASSERT_TRUE(codec->decode_cdr(m.data, m.size, &pk).ok());
    EXPECT_EQ(pk.timestamp_ns, i * kPeriodNs) << i;
    EXPECT_EQ(pk.get<PointCloud>().size(), static_cast<size_t>(kPoints));
    EXPECT_EQ(pk.get<PointCloud>().points[7].y(), 0.01f * i);
    EXPECT_EQ(m.sequence, static_cast<uint32_t>(i));
    if (i == 0) first_log = m.log_time;
    last_log = m.log_time;
    ++i;
  }
  EXPECT_TRUE(cursor.error().ok()) << cursor.error().message();
  EXPECT_EQ(i, kClouds);
  // Received at the published pace: 149 periods ~ 4.97 s (generous bounds: a loaded machine).
  const double span_s = static_cast<double>(last_log - first_log) * 1e-9;
  EXPECT_GT(span_s, 4.0) << span_s;
  EXPECT_LT(span_s, 12.0) << span_s;
  fs::remove_all(dir);
  std::printf("recorded %d clouds of %d points over %.2f s (%.1f Hz)\n", i, kPoints, span_s,
              (i - 1) / span_s);
}
