// Several processes on this machine: graphs run by the affordflow CLI, the topic tools and a
// plain Fast DDS ROS 2 subscriber. When the tests run as root, each scenario runs inside a
// private network namespace (`unshare -n`, then `ip link set lo up`): only loopback exists
// there, so no traffic can leave the machine whatever the profile does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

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
  EXPECT_NE(r.output.find("is neither local, network, secure nor an XML profiles file"),
            std::string::npos)
      << r.output;
  EXPECT_NE(read_file(dir + "/echo.json").find("\"frame\":\"hand\""), std::string::npos)
      << r.output;
  if (r.status == 0) fs::remove_all(dir);
}

// --- process placement (`process:`) ---------------------------------------------------------

std::string files_of(const std::string& dir) {
  std::string list;
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind("summary", 0) == 0 || rel == "graph.resolved.yaml") continue;
    names.push_back(rel);
  }
  std::sort(names.begin(), names.end());
  for (const auto& n : names) list += n + "\n";
  return list;
}

/// The example graph over 3 processes writes the same bytes as the same graph in one process.
TEST(ProcessPlacement, ThreeProcessesGiveTheOutputsOfOne) {
  const std::string dir = work_dir("split");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  ScriptResult r = run_script(dir, R"SH(
$CLI run graphs/examples/split_processes.yaml --out $D/split --dds-domain 61 > $D/split.log 2>&1; S=$?
$CLI run graphs/examples/split_processes.yaml --out $D/one --set features_at=main \
    --set augment_at=main > $D/one.log 2>&1; O=$?
echo "codes $S $O"
cat $D/split.log
)SH");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[features] "), std::string::npos) << r.output;  // child logs, prefixed
  EXPECT_NE(r.output.find("[augment] "), std::string::npos) << r.output;
  const std::string one = files_of(dir + "/one"), split = files_of(dir + "/split");
  EXPECT_EQ(one, split);
  EXPECT_GE(count_lines(one), 6u) << one;  // 3 tables + 3 clouds
  std::istringstream names(one);
  for (std::string f; std::getline(names, f);) {
    const std::string a = read_file(dir + "/one/" + f), b = read_file(dir + "/split/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between one process and three";
  }
  EXPECT_EQ(count_lines(read_file(dir + "/one/omsegi_augmented.csv")), 1u + 3u * 30u);
  auto summary = nlohmann::json::parse(read_file(dir + "/split/summary.json"));
  ASSERT_EQ(summary["processes"].size(), 3u) << summary.dump();
  for (const auto& p : summary["processes"]) EXPECT_TRUE(p["ok"].get<bool>()) << summary.dump();
  EXPECT_TRUE(fs::exists(dir + "/split/summary.features.json"));
  EXPECT_TRUE(fs::exists(dir + "/split/summary.augment.json"));
  if (r.status == 0 && !HasFailure()) fs::remove_all(dir);
}

void write_endless_graph(const std::string& dir) {
  std::ofstream(dir + "/endless.yaml") << R"(name: endless
nodes:
  tick: {type: counter, params: {count: 0, period_s: 0.01, realtime: true}}
  middle: {type: pass_through, process: middle}
  table: {type: csv_sink, params: {path: ticks.csv}, process: sink}
edges:
  - {from: tick.record, to: middle.in}
  - {from: middle.out, to: table.record}
)";
}

/// A node error in a child (a corrupt cloud file after a good one) fails the run, naming the
/// process; the others stop; nothing hangs. Same for a child failing to open.
TEST(ProcessPlacement, AFailingChildStopsTheRunAndIsNamed) {
  const std::string dir = work_dir("childfail");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  fs::create_directories(dir + "/clouds");
  fs::copy_file("graphs/examples/data/hook.pcd", dir + "/clouds/a_hook.pcd");
  std::ofstream(dir + "/clouds/b_bad.pcd") << "# .PCD v0.7\nFIELDS x y z\nthis is not a cloud\n";
  std::ofstream(dir + "/fail.yaml") << R"(name: fail
params: {clouds: clouds, sink_dir: out}
nodes:
  load: {type: cloud_file_source, params: {path: "${clouds}", frame: hand}, process: reader}
  stats: {type: cloud_stats, process: stats}
  table: {type: csv_sink, params: {path: "${sink_dir}/stats.csv"}}
edges:
  - {from: load.cloud, to: stats.in}
  - {from: stats.stats, to: table.record}
)";
  ScriptResult r = run_script(dir, R"SH(
S=$(date +%s)
timeout 60 $CLI run $D/fail.yaml --out $D/run --dds-domain 62 > $D/run.log 2>&1; A=$?
mkdir -p $D/run2; touch $D/run2/file_not_dir
timeout 60 $CLI run $D/fail.yaml --out $D/run2 --dds-domain 62 --set sink_dir=file_not_dir \
    --set clouds=$D/clouds/a_hook.pcd > $D/run2.log 2>&1; B=$?
echo "codes $A $B seconds $(( $(date +%s) - S ))"
cat $D/run.log; echo ----; cat $D/run2.log
)SH");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 1 1"), std::string::npos) << r.output;
  const std::string log = read_file(dir + "/run.log");
  EXPECT_NE(log.find("error: process 'reader' failed (exit code 1)"), std::string::npos) << log;
  EXPECT_NE(log.find("[reader] error: node 'load' (cloud_file_source) failed"), std::string::npos)
      << log;
  const std::string log2 = read_file(dir + "/run2.log");
  EXPECT_NE(log2.find("error: process 'main': node 'table' (csv_sink) failed to open"),
            std::string::npos)
      << log2;
  auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  for (const auto& p : summary["processes"]) {
    EXPECT_NE(::kill(p["pid"].get<int>(), 0), 0) << "process " << p["name"] << " still runs";
    if (p["name"] == "reader") {
      EXPECT_FALSE(p["ok"].get<bool>());
    }
  }
  if (r.status == 0 && !HasFailure()) fs::remove_all(dir);
}

/// SIGINT to `affordflow run` stops every process cleanly; a child killed mid-run (SIGKILL)
/// fails the run with its name; neither hangs.
TEST(ProcessPlacement, SigintStopsAllAndAKilledChildIsReported) {
  const std::string dir = work_dir("sigint");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  write_endless_graph(dir);
  ScriptResult r = run_script(dir, R"SH(
# Signals once records flow through all three processes (start-up takes seconds under load).
rows() { [ -f "$1" ] && wc -l < "$1" || echo 0; }
wait_rows() { for i in $(seq 1 600); do [ "$(rows $1)" -ge 20 ] && return; sleep 0.1; done; }
$CLI run $D/endless.yaml --out $D/int --dds-domain 63 > $D/int.log 2>&1 &
P=$!
wait_rows $D/int/ticks.csv
kill -INT $P
for i in $(seq 1 300); do kill -0 $P 2>/dev/null || break; sleep 0.1; done
kill -0 $P 2>/dev/null && { echo "main still runs after SIGINT"; kill -9 $P; }
wait $P; A=$?
$CLI run $D/endless.yaml --out $D/kill --dds-domain 63 > $D/kill.log 2>&1 &
P=$!
wait_rows $D/kill/ticks.csv
K=$(pgrep -P $P -f -- '--process sink')
kill -9 $K
for i in $(seq 1 300); do kill -0 $P 2>/dev/null || break; sleep 0.1; done
kill -0 $P 2>/dev/null && { echo "main still runs after the child was killed"; kill -9 $P; }
wait $P; B=$?
echo "codes $A $B"
cat $D/int.log; echo ----; cat $D/kill.log
)SH");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 0 1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("still runs"), std::string::npos) << r.output;
  EXPECT_GE(count_lines(read_file(dir + "/int/ticks.csv")), 20u) << r.output;
  auto summary = nlohmann::json::parse(read_file(dir + "/int/summary.json"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  ASSERT_EQ(summary["processes"].size(), 3u);
  for (const auto& p : summary["processes"]) {
    EXPECT_TRUE(p["ok"].get<bool>()) << summary.dump();
    EXPECT_NE(::kill(p["pid"].get<int>(), 0), 0) << "process " << p["name"] << " still runs";
  }
  EXPECT_NE(read_file(dir + "/kill.log").find("error: process 'sink' failed (killed by signal 9"),
            std::string::npos)
      << r.output;
  if (r.status == 0 && !HasFailure()) fs::remove_all(dir);
}

/// `affordflow run` SIGKILLed while its graph runs in three processes: the children end with it
/// (PR_SET_PDEATHSIG) within 5 s, and none of their shared-memory files (the Fast DDS lock files
/// they held, found through /proc/locks, and the segments beside them) is left once the next
/// participant has started. Their ports, which the killed supervisor wrote to and never let go,
/// stay (Fast DDS reuses them by number; shm_cleanup.h says why they are not removed).
TEST(ProcessPlacement, ChildrenEndWithTheirKilledSupervisorAndLeaveNoSharedMemory) {
  const std::string dir = work_dir("orphans");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  if (!fs::exists("/proc/locks") || !fs::is_directory("/dev/shm"))
    GTEST_SKIP() << "needs /proc/locks and /dev/shm";
  write_endless_graph(dir);
  ScriptResult r = run_script(dir, R"SH(
$CLI run $D/endless.yaml --out $D/o --dds-domain 65 > $D/run.log 2>&1 &
P=$!
for i in $(seq 1 600); do [ -f $D/o/ticks.csv ] && [ $(wc -l < $D/o/ticks.csv) -ge 20 ] && break; sleep 0.1; done
C=$(pgrep -P $P | tr '\n' ' ')
echo "children: $(echo $C | wc -w)"
. tests/unit/dds/shm_held_by.sh
FILES=$(shm_held_by $C)
echo "lock files held: $(echo $FILES | wc -w)"
kill -9 $P
wait $P 2>/dev/null
echo "children alive 5 s after the kill: $(wait_gone 5 $C)"
# What the killed supervisor held itself goes when the next participant starts, once 2 s old.
sleep 2.5
$CLI topics list --domain 65 --wait 0.1 > /dev/null 2>&1
left=0
ports=0
for f in $FILES; do
  for g in "$f" "${f%_?l}"; do
    [ -e "$g" ] || continue
    case "$g" in
      /dev/shm/fastrtps_port[0-9]*[0-9]) ports=$((ports + 1)); echo "port left: $g" ;;
      *) left=$((left + 1)); echo "left: $g" ;;
    esac
  done
done
echo "shared-memory files left: $left (and $ports port(s) the killed supervisor wrote to)"
)SH");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("children: 2\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("lock files held: 0\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("children alive 5 s after the kill: 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("shared-memory files left: 0"), std::string::npos) << r.output;
  if (r.status == 0 && !HasFailure()) fs::remove_all(dir);
}

/// Without a supervisor (each process started by hand with --process), a peer killed mid-run is
/// an error on both sides within the participant lease (5 s), naming the process: no hang and
/// no silent loss.
TEST(ProcessPlacement, APeerKilledWithoutSupervisorIsAnErrorOnBothSides) {
  const std::string dir = work_dir("peer");
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  write_endless_graph(dir);
  ScriptResult r = run_script(dir, R"SH(
run() { exec $CLI run $D/endless.yaml --process $1 --run-id T1 --out $D/o --dds-domain 64 --quiet; }
run sink > $D/sink.log 2>&1 &
S=$!
run middle > $D/middle.log 2>&1 &
M=$!
run main > $D/main.log 2>&1 &
P=$!
for i in $(seq 1 600); do [ -f $D/o/ticks.csv ] && [ $(wc -l < $D/o/ticks.csv) -ge 20 ] && break; sleep 0.1; done
kill -9 $M
T0=$(date +%s)
for i in $(seq 1 300); do kill -0 $S 2>/dev/null || kill -0 $P 2>/dev/null || break; sleep 0.1; done
kill -0 $S 2>/dev/null && { echo "sink still runs"; kill -9 $S; }
kill -0 $P 2>/dev/null && { echo "main still runs"; kill -9 $P; }
wait $S; SS=$?; wait $P; PS=$?
echo "codes $SS $PS within $(( $(date +%s) - T0 )) s"
cat $D/sink.log $D/main.log
)SH");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("codes 1 1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("still runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("process 'middle' (the sender of topic"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a reader in process(es) middle is gone"), std::string::npos) << r.output;
  if (r.status == 0 && !HasFailure()) fs::remove_all(dir);
}

}  // namespace
