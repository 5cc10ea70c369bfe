// Several processes on this machine: graphs run by the affordflow CLI, the topic tools and a
// plain Fast DDS ROS 2 subscriber. When the tests run as root, each scenario runs inside a
// private network namespace (`unshare -n`, then `ip link set lo up`): only loopback exists
// there, so no traffic can leave the machine whatever the profile does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct ScriptResult {
  int status = -1;
  std::string output;
};

bool isolated() {
  return ::geteuid() == 0 && fs::exists("/usr/bin/unshare") && fs::exists("/usr/sbin/ip");
}

std::string work_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("affordflow_dds_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

/// Runs a bash script (inside a private network namespace when root); stdout+stderr captured.
ScriptResult run_script(const std::string& dir, const std::string& body) {
  if (!fs::exists(AFFORDFLOW_CLI)) return {77, "affordflow CLI not built"};
  const std::string file = dir + "/scenario.sh";
  {
    std::ofstream out(file);
    out << "set -u\ncd " << fs::current_path().string() << "\nCLI=" << AFFORDFLOW_CLI
        << "\nROS2_SUB=" << ROS2_SUBSCRIBER << "\nD=" << dir << "\n"
        << "export FASTRTPS_DEFAULT_PROFILES_FILE=" << LOCAL_PROFILE_XML << "\n"
        << "unset AFFORDFLOW_DDS_PROFILE AFFORDFLOW_DDS_DOMAIN\n"
        << body;
  }
  std::string cmd =
      isolated() ? "unshare -n bash -c 'ip link set lo up && bash " + file + "'" : "bash " + file;
  cmd += " 2>&1";
  ScriptResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t count_lines(const std::string& text) {
  size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

void write_record_graphs(const std::string& dir) {
  std::ofstream(dir + "/pub.yaml") << R"(name: pub
params:
  domain: 0
  count: 50
  topic: /affordflow_test/records
  durability: volatile
  subscribers: 1
  linger_s: 0.0
nodes:
  tick: {type: counter, params: {count: "${count}", period_s: 0.01}}
  publish:
    type: dds_publish
    params: {topic: "${topic}", type: Record, history: keep_all, durability: "${durability}",
             domain: "${domain}", wait_for_subscribers: "${subscribers}", linger_s: "${linger_s}"}
edges:
  - {from: tick.record, to: publish.in}
)";
  std::ofstream(dir + "/sub.yaml") << R"(name: sub
params:
  domain: 0
  count: 50
  topic: /affordflow_test/records
  durability: volatile
  idle_timeout_s: 20.0
nodes:
  sub:
    type: dds_subscribe
    params: {topic: "${topic}", type: Record, history: keep_all, durability: "${durability}",
             domain: "${domain}", count: "${count}", idle_timeout_s: "${idle_timeout_s}"}
  table: {type: csv_sink, params: {path: records.csv}}
edges:
  - {from: sub.record, to: table.record}
)";
}

TEST(DdsProcesses, TwoProcessesOnTheirOwnDomain) {
  const std::string dir = work_dir("two");
  write_record_graphs(dir);
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"(
$CLI run $D/sub.yaml --out $D/sub --quiet --set domain=51 > $D/sub.log 2>&1 &
S=$!
$CLI run $D/sub.yaml --out $D/other --quiet --set domain=52 --set idle_timeout_s=4.0 > $D/other.log 2>&1 &
O=$!
$CLI run $D/pub.yaml --out $D/pub --quiet --set domain=51 > $D/pub.log 2>&1; P=$?
wait $S; SS=$?; wait $O; OS=$?
echo "codes $P $SS $OS"
cat $D/pub.log $D/sub.log $D/other.log
)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0 0"), std::string::npos) << r.output;
  const std::string csv = read_file(dir + "/sub/records.csv");
  EXPECT_EQ(count_lines(csv), 51u) << csv;  // header + 50 rows
  EXPECT_NE(csv.find("\n49,"), std::string::npos) << csv;
  // The subscriber on domain 52 saw nothing.
  EXPECT_LE(count_lines(read_file(dir + "/other/records.csv")), 1u);
  if (r.status == 0) fs::remove_all(dir);
}

TEST(DdsProcesses, TransientLocalLateJoinerGetsTheHistory) {
  const std::string dir = work_dir("late");
  write_record_graphs(dir);
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"(
$CLI run $D/pub.yaml --out $D/pub --quiet --set domain=55 --set count=5 --set subscribers=0 \
    --set durability=transient_local --set linger_s=6.0 > $D/pub.log 2>&1 &
P=$!
sleep 2   # the publisher has written everything and lingers
$CLI run $D/sub.yaml --out $D/sub --quiet --set domain=55 --set count=5 \
    --set durability=transient_local --set idle_timeout_s=10.0 > $D/sub.log 2>&1; SS=$?
wait $P; PS=$?
echo "codes $PS $SS"
cat $D/pub.log $D/sub.log
)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0"), std::string::npos) << r.output;
  EXPECT_EQ(count_lines(read_file(dir + "/sub/records.csv")), 6u) << r.output;
  if (r.status == 0) fs::remove_all(dir);
}

/// The acceptance test: a subscriber built only from ROS 2's PointCloud2 definition receives
/// rt/affordflow/tool_cloud from the example streaming graph.
TEST(DdsProcesses, PlainRos2SubscriberReceivesExampleGraphClouds) {
  const std::string dir = work_dir("ros2");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"(
$ROS2_SUB 53 rt/affordflow/tool_cloud 3 60 > $D/ros2.log 2>&1 &
R=$!
$CLI run graphs/examples/stream_tool_clouds.yaml --out $D/run --quiet --set domain=53 \
    --set subscribers=1 --set linger_s=0.5 > $D/pub.log 2>&1; P=$?
wait $R; RS=$?
echo "codes $P $RS"
cat $D/ros2.log $D/pub.log
)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("type sensor_msgs::msg::dds_::PointCloud2_"), std::string::npos)
      << r.output;
  size_t clouds = 0;
  std::istringstream in(read_file(dir + "/ros2.log"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("cloud ", 0) != 0) continue;
    ++clouds;
    EXPECT_NE(line.find("frame=hand"), std::string::npos) << line;
    EXPECT_NE(line.find("height=1"), std::string::npos) << line;
    EXPECT_NE(line.find("point_step=24"), std::string::npos) << line;
    EXPECT_NE(line.find("fields=x,y,z,normal_x,normal_y,normal_z "), std::string::npos) << line;
    EXPECT_EQ(line.find("width=0"), std::string::npos) << line;
    EXPECT_EQ(line.find("first=none"), std::string::npos) << line;
  }
  EXPECT_EQ(clouds, 3u) << r.output;
  if (r.status == 0) fs::remove_all(dir);
}

TEST(DdsProcesses, TopicsListEchoAndHzSeeTheExampleGraph) {
  const std::string dir = work_dir("topics");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"(
$CLI run graphs/examples/stream_tool_clouds.yaml --out $D/run --quiet --set domain=54 \
    --set linger_s=10.0 > $D/pub.log 2>&1 &
P=$!
$CLI topics echo /affordflow/tool_cloud --domain 54 --count 3 --json --timeout 30 > $D/echo.json; E=$?
$CLI topics list --domain 54 --json --wait 3 > $D/list.json; L=$?
$CLI topics echo /affordflow/tool_cloud --domain 54 --count 1 --timeout 30 > $D/echo.txt; T=$?
wait $P; PS=$?
echo "codes $PS $E $L $T"
cat $D/pub.log $D/echo.txt
)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0 0 0"), std::string::npos) << r.output;
  std::istringstream echo(read_file(dir + "/echo.json"));
  size_t n = 0;
  for (std::string line; std::getline(echo, line);) {
    if (line.empty()) continue;
    auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], "hand");
    EXPECT_EQ(j["fields"].size(), 6u);
    EXPECT_GT(j["width"].get<int>(), 100);
    EXPECT_FALSE(j["first_points"].empty());
    ++n;
  }
  EXPECT_EQ(n, 3u);
  auto list = nlohmann::json::parse(read_file(dir + "/list.json"));
  bool found = false;
  for (const auto& t : list) {
    if (t["name"] != "/affordflow/tool_cloud") continue;
    found = true;
    EXPECT_EQ(t["type"], "sensor_msgs::msg::dds_::PointCloud2_");
    EXPECT_EQ(t["dds_name"], "rt/affordflow/tool_cloud");
    EXPECT_GE(t["publishers"].get<int>(), 1);
  }
  EXPECT_TRUE(found) << read_file(dir + "/list.json");
  EXPECT_NE(read_file(dir + "/echo.txt").find("frame: hand"), std::string::npos) << r.output;
  if (r.status == 0) fs::remove_all(dir);
}

/// `affordflow run --dds-domain/--dds-profile` set the participant of every DDS node that sets
/// none: the example graph (its domain parameter left at -1) publishes on domain 57.
TEST(DdsProcesses, RunOptionsChooseDomainAndProfile) {
  const std::string dir = work_dir("runopts");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"(
$CLI run graphs/examples/stream_tool_clouds.yaml --out $D/run --quiet --dds-domain 57 \
    --dds-profile local --set linger_s=10.0 > $D/pub.log 2>&1 &
P=$!
$CLI topics echo /affordflow/tool_cloud --domain 57 --count 1 --json --timeout 30 > $D/echo.json; E=$?
wait $P; PS=$?
$CLI run graphs/examples/stream_tool_clouds.yaml --out $D/bad --quiet \
    --dds-profile $D/no_such_profile.xml > $D/bad.log 2>&1; B=$?
echo "codes $PS $E $B"
cat $D/pub.log $D/bad.log
)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is neither local, network nor an XML profiles file"), std::string::npos)
      << r.output;
  EXPECT_NE(read_file(dir + "/echo.json").find("\"frame\":\"hand\""), std::string::npos)
      << r.output;
  if (r.status == 0) fs::remove_all(dir);
}

}  // namespace
