// The simulator service (affordflow sim serve) and its client: answers identical to the
// in-process simulator, errors, malformed and foreign samples, no server; and with several
// processes: one of two servers killed mid-gather, the gather's records still byte-identical to
// the in-process gather.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <optional>

#include <sys/wait.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <thread>

#include "affordflow/dds/participant.h"
#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "affordflow/sim_service/client.h"
#include "affordflow/sim_service/server.h"
#include "affordflow/sim_service/topics.h"
#include "affordflow_msgsPubSubTypes.h"
#ifdef AFFORDFLOW_HAVE_LEARNING
#include "learning/evaluation.h"
#endif

namespace affordflow::dds {
namespace {

using namespace affordflow::sim_service;

namespace fs = std::filesystem;
namespace msg = affordflow_msgs::msg;
using Clock = std::chrono::steady_clock;

std::unique_ptr<SimServer> start_server(int domain, const std::string& name) {
  Status s;
  auto server = SimServer::start({domain, "local", name, 0.1}, &s);
  EXPECT_TRUE(server) << s.message();
  return server;
}

std::unique_ptr<SimClient> start_client(int domain, double wait_servers_s = 30.0) {
  sim::RemoteOptions o;
  o.domain = domain;
  o.profile = "local";
  o.wait_servers_s = wait_servers_s;
  Status s;
  auto client = SimClient::create(o, &s);
  EXPECT_TRUE(client) << s.message();
  return client;
}

void expect_same(const sim::ActionResult& a, const sim::ActionResult& b) {
  EXPECT_EQ(a.feasible, b.feasible);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.effect_m, b.effect_m);  // bit for bit: the simulator is deterministic
  EXPECT_EQ(a.dx_m, b.dx_m);
  EXPECT_EQ(a.dy_m, b.dy_m);
  EXPECT_EQ(a.direction_deg, b.direction_deg);
  EXPECT_EQ(a.rotation_deg, b.rotation_deg);
  EXPECT_EQ(a.touched, b.touched);
  EXPECT_EQ(a.object_start, b.object_start);
}

TEST(SimService, AnswersAreTheInProcessSimulatorsBitForBit) {
  const int domain = 61;
  auto server = start_server(domain, "test-a");
  auto client = start_client(domain);
  ASSERT_TRUE(server && client);
  std::vector<sim::RemoteAction> actions;
  for (int k = 0; k < 8; ++k)
    actions.push_back(
        {"rake2", {0, 0}, "drag", 45.0 * k, 100u + static_cast<uint64_t>(k), std::nullopt});
  actions.push_back({"hook3", {90, 1}, "pull", 2.0, 7, std::nullopt});
  actions.push_back({"stick0", {-90, 0}, "pull", -3.0, 8, std::nullopt});
  actions.push_back(
      {"hoe1", {0, 0}, "drag", 90.0, 9, std::nullopt});  // reach/feasibility as in-process
  std::vector<uint64_t> tickets;
  for (const auto& a : actions) tickets.push_back(client->submit(a));
  for (size_t i = 0; i < actions.size(); ++i) {
    const auto& a = actions[i];
    const sim::ActionResult got = client->wait(tickets[i]);
    const auto tool = sim::find_tool(a.tool);
    const sim::ActionResult want = a.action == "drag" ? sim::drag(*tool, a.grasp, a.value, a.seed)
                                                      : sim::pull(*tool, a.grasp, a.value, a.seed);
    SCOPED_TRACE(a.tool + " " + a.action);
    expect_same(got, want);
  }
  const SimClientStats st = client->stats();
  EXPECT_EQ(st.results, actions.size());
  EXPECT_EQ(st.sent, actions.size());
  EXPECT_EQ(st.resent, 0u);
  EXPECT_EQ(st.duplicates, 0u);
  EXPECT_EQ(server->stats().served, actions.size());
  EXPECT_EQ(server->stats().errors, 0u);
}

/// Table drags (several objects, the hand as a pusher, an object knocked over before) come back
/// as drag_on_table gives them in this process, every object bit for bit.
TEST(SimService, TableDragsAreTheInProcessSimulatorsBitForBit) {
  const int domain = 66;
  auto server = start_server(domain, "test-table");
  auto client = start_client(domain);
  ASSERT_TRUE(server && client);
  auto object = [](const char* shape, double x, double y, double h) {
    sim::TableObject o;
    o.shape = shape;
    o.xy = {x, y};
    o.yaw_deg = 20;
    o.size = {0.05, 0.05, h};
    return o;
  };
  std::vector<sim::TableObject> scene = {object("cube", -0.50, 0.10, 0.05),
                                         object("cylinder", -0.43, 0.10, 0.06),
                                         object("box", -0.30, 0.15, 0.07)};
  scene[2].tilt = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  scene[2].centre_z = -0.155 + 0.025;
  std::vector<sim::RemoteAction> actions;
  sim::RemoteAction drag = sim::remote_action("hoe0", {0, 0}, "table_drag", 270, 3, std::nullopt);
  drag.scene = scene;
  drag.target = 0;
  drag.tip_start = {-0.545, 0.10};
  actions.push_back(drag);
  sim::RemoteAction push =
      sim::remote_action("hand", {}, "table_drag", 180, 4, Eigen::Vector3d(0, -0.08, 0.01));
  push.scene = scene;
  push.target = 2;
  push.tip_start = {-0.30, 0.20};
  push.length_m = 0.18;
  actions.push_back(push);
  std::vector<uint64_t> tickets;
  for (const auto& a : actions) tickets.push_back(client->submit(a));
  for (size_t i = 0; i < actions.size(); ++i) {
    const sim::RemoteAction& a = actions[i];
    const sim::TableActionResult got = client->wait_table(tickets[i]);
    sim::WorldConfig cfg;
    cfg.aim_tooltip_hand = a.aim_tooltip_hand;
    const sim::ToolModel& tool = a.tool == "hand" ? sim::hand_pusher() : *sim::find_tool(a.tool);
    const sim::TableActionResult want = sim::drag_on_table(
        tool, a.grasp, a.scene, a.target, a.tip_start, a.value, a.length_m, a.seed, cfg);
    SCOPED_TRACE(a.tool);
    EXPECT_TRUE(want.target.feasible) << want.target.reason;
    expect_same(got.target, want.target);
    EXPECT_EQ(got.target.object_end, want.target.object_end);
    ASSERT_EQ(got.after.size(), want.after.size());
    for (size_t k = 0; k < want.after.size(); ++k) {
      EXPECT_EQ(got.after[k].xy, want.after[k].xy);
      EXPECT_EQ(got.after[k].yaw_deg, want.after[k].yaw_deg);
      EXPECT_EQ(got.after[k].tilt, want.after[k].tilt);
      EXPECT_EQ(got.after[k].centre_z, want.after[k].centre_z);
      EXPECT_EQ(got.after[k].shape, want.after[k].shape);
    }
  }
  // A scene that does not rebuild is the request's error, not the server's end.
  sim::RemoteAction bad = drag;
  bad.scene[1].size.x() = -1;
  EXPECT_THROW(client->wait_table(client->submit(bad)), std::runtime_error);
  bad = drag;
  bad.target = 7;
  EXPECT_THROW(client->wait_table(client->submit(bad)), std::runtime_error);
  EXPECT_THROW(client->wait(client->submit(bad)), std::runtime_error);
  EXPECT_EQ(server->stats().errors, 3u);
}

TEST(SimService, BadRequestsGiveErrorsAndTheServerGoesOn) {
  const int domain = 62;
  auto server = start_server(domain, "test-b");
  auto client = start_client(domain);
  ASSERT_TRUE(server && client);
  const uint64_t unknown = client->submit({"no_such_tool", {0, 0}, "drag", 0, 1, std::nullopt});
  const uint64_t push = client->submit({"rake0", {0, 0}, "push", 0, 1, std::nullopt});
  const uint64_t nan = client->submit({"rake0", {0, 0}, "drag", std::nan(""), 1, std::nullopt});
  const uint64_t good = client->submit({"rake0", {0, 0}, "drag", 270, 1, std::nullopt});
  try {
    client->wait(unknown);
    ADD_FAILURE() << "an unknown tool gave a result";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("test-b"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_tool"), std::string::npos) << e.what();
  }
  EXPECT_THROW(client->wait(push), std::runtime_error);
  EXPECT_THROW(client->wait(nan), std::runtime_error);
  expect_same(client->wait(good), sim::drag(*sim::find_tool("rake0"), {0, 0}, 270, 1));
  EXPECT_EQ(server->stats().errors, 3u);
}

TEST(SimService, NoServerFailsAfterTheWait) {
  auto client = start_client(63, 1.0);
  ASSERT_TRUE(client);
  const auto t0 = Clock::now();
  const uint64_t t = client->submit({"rake0", {0, 0}, "drag", 0, 1, std::nullopt});
  try {
    client->wait(t);
    ADD_FAILURE() << "a result without any server";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no simulator server"), std::string::npos) << e.what();
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(s, 1.0);
  EXPECT_LT(s, 10.0);
}

TEST(SimService, TwoClientsDropEachOthersAnswers) {
  const int domain = 64;
  auto server = start_server(domain, "test-c");
  auto a = start_client(domain);
  auto b = start_client(domain);
  ASSERT_TRUE(server && a && b);
  std::vector<uint64_t> ta, tb;
  for (int k = 0; k < 6; ++k) {
    ta.push_back(a->submit({"hoe2", {0, 0}, "drag", 45.0 * k, 1, std::nullopt}));
    tb.push_back(b->submit({"hoe2", {0, 0}, "drag", 45.0 * k, 2, std::nullopt}));
  }
  for (int k = 0; k < 6; ++k) {
    const auto tool = sim::find_tool("hoe2");
    expect_same(a->wait(ta[static_cast<size_t>(k)]), sim::drag(*tool, {0, 0}, 45.0 * k, 1));
    expect_same(b->wait(tb[static_cast<size_t>(k)]), sim::drag(*tool, {0, 0}, 45.0 * k, 2));
  }
  // Each saw the other's six answers on the shared result topic (transient-local history
  // included), and dropped them.
  for (int i = 0; i < 100 && (a->stats().foreign < 6 || b->stats().foreign < 6); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GE(a->stats().foreign, 6u);
  EXPECT_GE(b->stats().foreign, 6u);
  EXPECT_EQ(a->stats().results, 6u);
  EXPECT_EQ(b->stats().duplicates, 0u);
}

/// Arbitrary bytes under the request type's name: what a broken or hostile peer could send.
class RawRequestType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawRequestType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 1 << 16;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<std::vector<uint8_t>*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<uint32_t>(bytes.size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<uint32_t>(static_cast<std::vector<uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

TEST(SimService, MalformedRequestsAreDroppedAndCounted) {
  const int domain = 65;
  auto server = start_server(domain, "test-d");
  ASSERT_TRUE(server);
  Status s;
  auto raw = Participant::create({domain, "local"}, &s);
  ASSERT_TRUE(raw) << s.message();
  fdds::TypeSupport raw_type(new RawRequestType("affordflow_msgs::msg::dds_::ActionRequest_"));
  ASSERT_EQ(raw_type.register_type(raw->get()), ReturnCode_t::RETCODE_OK);
  auto* t =
      raw->get()->create_topic(kSimRequestTopic, raw_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  ASSERT_TRUE(t);
  fdds::DataWriterQos qos = raw->publisher()->get_default_datawriter_qos();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  auto* w = raw->publisher()->create_datawriter(t, qos);
  ASSERT_TRUE(w);
  fdds::PublicationMatchedStatus matched;
  for (int i = 0; i < 500 && matched.current_count < 1; ++i) {
    w->get_publication_matched_status(matched);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(matched.current_count, 1);
  // A valid request's CDR cut after its first string, and one whose first string claims 2 GB.
  msg::ActionRequest req;
  req.correlation_id("x/1");
  req.server("test-d");
  req.tool("rake0");
  req.action("drag");
  msg::ActionRequestPubSubType ts;
  eprosima::fastrtps::rtps::SerializedPayload_t p(ts.getSerializedSizeProvider(&req)());
  ASSERT_TRUE(ts.serialize(&req, &p));
  std::vector<uint8_t> good(p.data, p.data + p.length);
  std::vector<uint8_t> truncated(good.begin(), good.begin() + 12);
  std::vector<uint8_t> huge = good;
  huge[4] = 0xff, huge[5] = 0xff, huge[6] = 0xff, huge[7] = 0x7f;  // correlation_id's length
  for (auto* bytes : {&truncated, &huge}) EXPECT_TRUE(w->write(bytes));
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  for (int i = 0; i < 200 && server->stats().malformed < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(server->stats().malformed, 2u);
  EXPECT_EQ(server->stats().served, 0u);
  // ... and the server still answers.
  auto client = start_client(domain);
  ASSERT_TRUE(client);
  expect_same(client->wait(client->submit({"rake0", {0, 0}, "drag", 180, 3, std::nullopt})),
              sim::drag(*sim::find_tool("rake0"), {0, 0}, 180, 3));
  raw->publisher()->delete_datawriter(w);
}

#ifdef AFFORDFLOW_HAVE_LEARNING
/// Action selection's executor "sim_dds": the simulator executor "sim" through the servers.
TEST(SimService, LearningExecutorSimDdsMatchesSim) {
  const int domain = 68;
  auto server = start_server(domain, "test-e");
  ASSERT_TRUE(server);
  ::setenv("AFFORDFLOW_DDS_DOMAIN", "68", 1);
  ::setenv("AFFORDFLOW_DDS_PROFILE", "local", 1);
  AffordanceDataset ds;
  ds.action = "drag";
  auto factory = learning::find_action_executor("sim_dds");
  ASSERT_TRUE(factory);
  auto sim_factory = learning::find_action_executor("sim");
  ASSERT_TRUE(sim_factory);
  learning::ActionExecutor remote = factory(ds);
  learning::ActionExecutor local = sim_factory(ds);
  ::unsetenv("AFFORDFLOW_DDS_DOMAIN");
  ::unsetenv("AFFORDFLOW_DDS_PROFILE");
  for (int k = 0; k < 4; ++k) {
    learning::ActionRequest req;
    req.pose.tool = "hook2";
    req.pose.phi_deg = k % 2 ? 90 : -90;
    req.action_value = 45.0 * k;
    req.seed = 10u + static_cast<uint64_t>(k);
    EXPECT_EQ(remote(req), local(req)) << k;
  }
  EXPECT_EQ(server->stats().served, 4u);
  ds.action = "push";
  EXPECT_THROW(factory(ds), std::invalid_argument);
}
#endif

// --- several processes ------------------------------------------------------------------------

bool isolated() {
  return ::geteuid() == 0 && fs::exists("/usr/bin/unshare") && fs::exists("/usr/sbin/ip");
}

/// Runs a bash script (inside a private network namespace when root); stdout+stderr captured.
std::pair<int, std::string> run_script(const std::string& dir, const std::string& body) {
  const std::string file = dir + "/scenario.sh";
  {
    std::ofstream out(file);
    out << "set -u\ncd " << fs::current_path().string() << "\nCLI=" << AFFORDFLOW_CLI
        << "\nD=" << dir << "\n"
        << "unset AFFORDFLOW_DDS_PROFILE AFFORDFLOW_DDS_DOMAIN\n"
        << body;
  }
  std::string cmd =
      isolated() ? "unshare -n bash -c 'ip link set lo up && bash " + file + "'" : "bash " + file;
  cmd += " 2>&1";
  std::string output;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) output.append(buf, n);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, output};
}

/// An empty scratch directory for one test (removed by the test when it passes).
std::string fresh_dir(const std::string& tag) {
  const fs::path dir =
      fs::temp_directory_path() / ("affordflow_simsvc_" + tag + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

/// The acceptance test: two server processes share a gather; one is SIGKILLed mid-gather; the
/// gather completes and its CSV is byte-identical to the in-process gather's.
TEST(SimServiceProcesses, KillingOneOfTwoServersMidGatherKeepsTheRecords) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  const std::string d = fresh_dir("");
  const fs::path dir = d;
  auto [code, out] = run_script(d, R"(
DOM=66
G=graphs/experiments/gather_drag.yaml
$CLI sim serve --domain $DOM --name s1 > $D/s1.log 2>&1 &
S1=$!
$CLI sim serve --domain $DOM --name s2 > $D/s2.log 2>&1 &
S2=$!
$CLI run $G --out $D/local --quiet --set trials=1 > $D/local.log 2>&1; L=$?
$CLI run $G --out $D/dds --set trials=1 --set executor=dds --dds-domain $DOM > $D/dds.log 2>&1 &
R=$!
# Kill s1 once the gather is under way (>= 150 rows written) and while it still runs.
for i in $(seq 1 1200); do
  SZ=$(stat -c %s $D/dds/drag_trials.csv 2>/dev/null || echo 0)
  [ "$SZ" -ge 24000 ] && break
  sleep 0.05
done
kill -0 $R && RUNNING=1 || RUNNING=0
ROWS_AT_KILL=$(wc -l < $D/dds/drag_trials.csv)
kill -9 $S1
wait $R; RS=$?
kill -TERM $S2; wait $S2; S2S=$?
wait $S1; S1S=$?
echo "codes local=$L dds=$RS s2=$S2S s1=$S1S running_at_kill=$RUNNING rows_at_kill=$ROWS_AT_KILL"
cmp $D/local/drag_trials.csv $D/dds/drag_trials.csv && echo "records identical"
wc -l $D/local/drag_trials.csv $D/dds/drag_trials.csv
cat $D/dds.log $D/s1.log $D/s2.log
)");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("codes local=0 dds=0 s2=0 s1=137 running_at_kill=1"), std::string::npos)
      << out;
  EXPECT_NE(out.find("records identical"), std::string::npos) << out;
  // 50 tools x 3 grasps x 1 trial x 8 directions + the header.
  EXPECT_NE(out.find("1201 " + d + "/dds/drag_trials.csv"), std::string::npos) << out;
  // The client noticed the dead server and re-sent what it held.
  EXPECT_NE(out.find("server s1 went silent"), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m, std::regex(R"((\d+) request\(s\) sent \((\d+) re-sent\), (\d+) result\(s\))")))
      << out;
  EXPECT_GT(std::stoi(m[2]), 0) << out;
  EXPECT_EQ(std::stoi(m[3]), 1200) << out;
  // The kill came mid-gather: rows were written before it, and many after.
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(rows_at_kill=(\d+))"))) << out;
  EXPECT_GT(std::stoi(m[1]), 100) << out;
  EXPECT_LT(std::stoi(m[1]), 1000) << out;
  EXPECT_NE(out.find("server s2 stops: "), std::string::npos) << out;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    if (line.find("codes ") == 0 || line.find("records identical") == 0 ||
        line.find("executor dds: ") != std::string::npos ||
        line.find("went silent") != std::string::npos)
      std::cout << line << "\n";
  if (code == 0 && !HasFailure()) fs::remove_all(dir);
}

/// `sim serve --workers 2`: two server processes under one supervisor, both working for one
/// client; SIGTERM to the supervisor stops both cleanly.
TEST(SimServiceProcesses, WorkersAreProcessesThatShareTheWork) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  const std::string d = fresh_dir("workers_");
  const fs::path dir = d;
  std::ofstream(d + "/g.yaml") << R"(name: small_gather
params:
  executor: {default: local}
nodes:
  poses: {type: sim_tool_poses, params: {tools: [rake0, hook1, stick2], phis: [0, 90]}}
  drag: {type: sim_action_trials, params: {action: drag, trials: 2, executor: "${executor}", observe: true}}
  table: {type: csv_sink, params: {path: t.csv}}
edges:
  - {from: poses.pose, to: drag.pose}
  - {from: drag.trials, to: table.record}
)";
  // The effect seen by the head camera is computed beside the simulator's, so it is the same
  // with either executor, and close to the true one.
  auto [code, out] = run_script(d, R"(
$CLI sim serve --domain 67 --workers 2 --name w > $D/serve.log 2>&1 &
S=$!
$CLI run $D/g.yaml --out $D/local --quiet > $D/local.log 2>&1; L=$?
$CLI run $D/g.yaml --out $D/dds --set executor=dds --dds-domain 67 > $D/dds.log 2>&1; R=$?
sleep 0.5
kill -TERM $S; wait $S; SS=$?
echo "codes local=$L dds=$R serve=$SS"
cmp $D/local/t.csv $D/dds/t.csv && echo "records identical"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
  { n++; if ($c["object_seen"] == 1) seen++; e = $c["effect_error_mm"] + 0; if (e > worst) worst = e }
  END { printf "seen %d of %d, worst effect error %s mm\n", seen, n, (worst < 5 ? "below 5" : worst) }' $D/local/t.csv
cat $D/dds.log $D/serve.log
)");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("codes local=0 dds=0 serve=0"), std::string::npos) << out;
  EXPECT_NE(out.find("records identical"), std::string::npos) << out;
  EXPECT_NE(out.find("seen 96 of 96, worst effect error below 5 mm"), std::string::npos) << out;
  // 3 tools x 2 grasps x 2 trials x 8 directions, shared by both workers.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(server w/0 stops: (\d+) served)"))) << out;
  const int w0 = std::stoi(m[1]);
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(server w/1 stops: (\d+) served)"))) << out;
  const int w1 = std::stoi(m[1]);
  EXPECT_EQ(w0 + w1, 96) << out;
  EXPECT_GT(w0, 0) << out;
  EXPECT_GT(w1, 0) << out;
  if (code == 0 && !HasFailure()) fs::remove_all(dir);
}

/// `sim serve --workers 2` SIGKILLed: its workers end with it (they are told by the kernel,
/// PR_SET_PDEATHSIG), stop cleanly and leave none of their shared-memory files in /dev/shm.
/// Their files are the Fast DDS lock files they hold (/proc/locks: pid and inode) and the
/// segments and ports beside them.
TEST(SimServiceProcesses, WorkersEndWithTheirKilledSupervisorAndLeaveNoSharedMemory) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  if (!fs::exists("/proc/locks") || !fs::is_directory("/dev/shm"))
    GTEST_SKIP() << "needs /proc/locks and /dev/shm";
  const std::string d = fresh_dir("pdeath_");
  auto [code, out] = run_script(d, R"SH(
$CLI sim serve --domain 69 --workers 2 --name k > $D/serve.log 2>&1 &
S=$!
for i in $(seq 1 200); do [ "$(grep -c 'on DDS domain' $D/serve.log)" -ge 2 ] && break; sleep 0.05; done
sleep 0.5
W=$(pgrep -P $S | tr '\n' ' ')
echo "workers: $(echo $W | wc -w)"
. tests/unit/dds/shm_held_by.sh
FILES=$(shm_held_by $W)
echo "lock files held: $(echo $FILES | wc -w)"
kill -9 $S
wait $S 2>/dev/null
echo "workers alive 5 s after the kill: $(wait_gone 5 $W)"
left=0
for f in $FILES; do
  for g in "$f" "${f%_?l}"; do [ -e "$g" ] && { left=$((left + 1)); echo "left: $g"; }; done
done
echo "shared-memory files left: $left"
cat $D/serve.log
)SH");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("workers: 2\n"), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(lock files held: (\d+))"))) << out;
  EXPECT_GE(std::stoi(m[1]), 2) << "each worker holds at least its segment's lock\n" << out;
  EXPECT_NE(out.find("workers alive 5 s after the kill: 0"), std::string::npos) << out;
  EXPECT_NE(out.find("shared-memory files left: 0"), std::string::npos) << out;
  if (code == 0 && !HasFailure()) fs::remove_all(d);
}

/// A tool loaded from a file under a built-in tool's name: a server that knows only the built-in
/// one refuses the requests (instead of simulating another tool), and `--tools` fixes it.
TEST(SimServiceProcesses, ServersCheckTheClientsToolAndLoadToolFiles) {
  if (!fs::exists(AFFORDFLOW_CLI)) GTEST_SKIP() << "the affordflow CLI is not built";
  const std::string d = fresh_dir("tools_");
  const fs::path dir = d;
  fs::create_directories(dir / "tools");
  std::ofstream(d + "/g.yaml") << R"(name: file_tool_gather
params:
  executor: {default: local}
nodes:
  poses: {type: sim_tool_poses, params: {tool_files: [tools], phis: [0]}}
  drag: {type: sim_action_trials, params: {action: drag, trials: 1, executor: "${executor}"}}
  table: {type: csv_sink, params: {path: t.csv}}
edges:
  - {from: poses.pose, to: drag.pose}
  - {from: drag.trials, to: table.record}
)";
  auto [code, out] = run_script(d, R"(
$CLI sim export --tool rake1 --out $D/tools/hoe0.pcd > /dev/null || echo "export failed"
$CLI run $D/g.yaml --out $D/local --quiet > $D/local.log 2>&1; L=$?
$CLI sim serve --domain 68 --name plain > $D/plain.log 2>&1 &
S=$!
$CLI run $D/g.yaml --out $D/wrong --quiet --set executor=dds --dds-domain 68 > $D/wrong.log 2>&1; W=$?
kill -TERM $S; wait $S
$CLI sim serve --domain 68 --name loaded --tools $D/tools > $D/loaded.log 2>&1 &
S=$!
$CLI run $D/g.yaml --out $D/right --quiet --set executor=dds --dds-domain 68 > $D/right.log 2>&1; R=$?
kill -TERM $S; wait $S
$CLI sim serve --domain 68 --tools $D/missing > $D/missing.log 2>&1; M=$?
echo "codes local=$L wrong=$W right=$R missing=$M"
cmp $D/local/t.csv $D/right/t.csv && echo "records identical"
cat $D/wrong.log $D/missing.log
)");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("codes local=0 wrong=1 right=0 missing=2"), std::string::npos) << out;
  EXPECT_NE(out.find("records identical"), std::string::npos) << out;
  EXPECT_NE(out.find("is not the client's"), std::string::npos) << out;
  EXPECT_NE(out.find("missing"), std::string::npos) << out;
  if (code == 0 && !HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace affordflow::dds
