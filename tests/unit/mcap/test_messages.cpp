// Every message type of schemas/*.idl through an MCAP file (CDR from the fastddsgen types), the
// ros2msg schema texts against the IDL, the port codecs, and the mcap_record / mcap_source nodes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "affordflow/dds/codecs.h"
#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/testing.h"
#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "affordflow_msgsPubSubTypes.h"
#include "geometry_msgsPubSubTypes.h"
#include "sensor_msgsPubSubTypes.h"
#include "visualization_msgsPubSubTypes.h"

namespace fs = std::filesystem;
using namespace affordflow;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("affordflow_mcap_msg_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Removes the test files when the tests end.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_dir(), ec);
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);

template <class PubSub, class Msg>
std::string cdr(const Msg& m) {
  PubSub ps;
  SerializedPayload_t payload(ps.getSerializedSizeProvider(const_cast<Msg*>(&m))());
  EXPECT_TRUE(ps.serialize(const_cast<Msg*>(&m), &payload));
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

template <class PubSub, class Msg>
Msg from_cdr(const std::string& bytes) {
  PubSub ps;
  SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  Msg m;
  EXPECT_TRUE(ps.deserialize(&payload, &m));
  return m;
}

void stamp(std_msgs::msg::Header& h, int32_t sec) {
  h.stamp().sec(sec);
  h.stamp().nanosec(123456789);
  h.frame_id("hand");
}

sensor_msgs::msg::Image sample_image() {
  sensor_msgs::msg::Image m;
  stamp(m.header(), 7);
  m.width(3);
  m.height(2);
  m.encoding("mono16");
  m.step(6);
  m.data({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  return m;
}

/// One sample of every type, serialised, keyed by ROS type name.
std::map<std::string, std::string> samples() {
  std::map<std::string, std::string> out;
  {
    sensor_msgs::msg::PointCloud2 m;
    stamp(m.header(), 1);
    sensor_msgs::msg::PointField f;
    f.name("x");
    f.offset(0);
    f.datatype(7);
    f.count(1);
    m.fields({f});
    m.height(1);
    m.width(2);
    m.point_step(4);
    m.row_step(8);
    m.data({0, 0, 128, 63, 0, 0, 0, 64});
    m.is_dense(true);
    out["sensor_msgs/msg/PointCloud2"] = cdr<sensor_msgs::msg::PointCloud2PubSubType>(m);
  }
  out["sensor_msgs/msg/Image"] = cdr<sensor_msgs::msg::ImagePubSubType>(sample_image());
  {
    geometry_msgs::msg::TransformStamped m;
    stamp(m.header(), 2);
    m.child_frame_id("tool");
    m.transform().translation().x(0.25);
    m.transform().rotation().w(1.0);
    out["geometry_msgs/msg/TransformStamped"] =
        cdr<geometry_msgs::msg::TransformStampedPubSubType>(m);
  }
  {
    affordflow_msgs::msg::Record m;
    stamp(m.header(), 3);
    m.columns({"a", "b"});
    affordflow_msgs::msg::RecordValue v1, v2;
    v1.kind(0);
    v1.real(2.5);
    v2.kind(2);
    v2.text("rake2");
    m.values({v1, v2});
    out["affordflow_msgs/msg/Record"] = cdr<affordflow_msgs::msg::RecordPubSubType>(m);
  }
  {
    affordflow_msgs::msg::FeatureVector m;
    stamp(m.header(), 4);
    m.descriptor("omsegi:BALAN");
    m.values({1.f, 2.f, 3.f});
    m.names({"a", "b", "c"});
    out["affordflow_msgs/msg/FeatureVector"] =
        cdr<affordflow_msgs::msg::FeatureVectorPubSubType>(m);
  }
  {
    affordflow_msgs::msg::AffordanceVector m;
    stamp(m.header(), 5);
    m.tool("hook3");
    m.phi_deg(90);
    m.action("drag");
    m.params({0, 45});
    m.effects_m({0.01, 0.02});
    out["affordflow_msgs/msg/AffordanceVector"] =
        cdr<affordflow_msgs::msg::AffordanceVectorPubSubType>(m);
  }
  {
    affordflow_msgs::msg::ToolPose m;
    stamp(m.header(), 6);
    m.tool("rake2");
    m.family("rake");
    m.phi_deg(-90);
    m.index(4);
    m.tooltip().x(0.1);
    out["affordflow_msgs/msg/ToolPose"] = cdr<affordflow_msgs::msg::ToolPosePubSubType>(m);
  }
  {
    affordflow_msgs::msg::RunStatus m;
    stamp(m.header(), 8);
    m.graph("g");
    m.state(2);
    m.firings(99);
    out["affordflow_msgs/msg/RunStatus"] = cdr<affordflow_msgs::msg::RunStatusPubSubType>(m);
  }
  {
    affordflow_msgs::msg::ActionRequest m;
    m.correlation_id("c1");
    m.server("s1");
    m.tool("hoe1");
    m.seed(42);
    out["affordflow_msgs/msg/ActionRequest"] =
        cdr<affordflow_msgs::msg::ActionRequestPubSubType>(m);
  }
  {
    affordflow_msgs::msg::ActionResult m;
    m.correlation_id("c1");
    m.feasible(false);
    m.reason("out of reach");
    m.effect_m(0.05);
    m.object_z_m(-0.13);
    out["affordflow_msgs/msg/ActionResult"] = cdr<affordflow_msgs::msg::ActionResultPubSubType>(m);
  }
  {
    affordflow_msgs::msg::SimServerStatus m;
    m.server("s1");
    m.workers(2);
    m.served(7);
    stamp(m.header(), 10);
    out["affordflow_msgs/msg/SimServerStatus"] =
        cdr<affordflow_msgs::msg::SimServerStatusPubSubType>(m);
  }
  {
    affordflow_msgs::msg::CameraView m;
    stamp(m.header(), 9);
    m.depth(sample_image());
    m.width(3);
    m.height(2);
    m.fx(525);
    m.robot_camera_matrix()[0] = 1.0;
    out["affordflow_msgs/msg/CameraView"] = cdr<affordflow_msgs::msg::CameraViewPubSubType>(m);
  }
  {
    visualization_msgs::msg::MarkerArray m;
    visualization_msgs::msg::Marker k;
    stamp(k.header(), 11);
    k.ns("objects");
    k.id(2);
    k.type(3);
    k.scale().x(0.05);
    k.points().resize(2);
    k.text("a");
    m.markers({k, k});
    out["visualization_msgs/msg/MarkerArray"] =
        cdr<visualization_msgs::msg::MarkerArrayPubSubType>(m);
  }
  return out;
}

/// Member names of an IDL struct, in order.
std::vector<std::string> idl_members(const std::string& idl, const std::string& name) {
  const std::regex start("struct " + name + " \\{");
  std::smatch m;
  if (!std::regex_search(idl, m, start)) return {};
  const size_t from = static_cast<size_t>(m.position(0) + m.length(0));
  const std::string body = idl.substr(from, idl.find("};", from) - from);
  std::vector<std::string> names;
  const std::regex member("([A-Za-z_][A-Za-z0-9_]*)(\\[[0-9]+\\])?;");
  std::istringstream lines(body);
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find("//"));
    std::smatch mm;
    if (std::regex_search(line, mm, member)) names.push_back(mm[1]);
  }
  return names;
}

/// Field names of the first (own) section of a ros2msg text, constants skipped.
std::vector<std::string> msg_fields(const std::string& text) {
  std::vector<std::string> names;
  std::istringstream lines(text.substr(0, text.find("\n====")));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.find('=') != std::string::npos) continue;
    std::istringstream words(line);
    std::string type, field;
    words >> type >> field;
    names.push_back(field);
  }
  return names;
}

}  // namespace

TEST(McapMessages, EveryTypeRoundTripsThroughAFile) {
  const auto msgs = samples();
  ASSERT_EQ(msgs.size(), 13u);  // every message type of schemas/*.idl a topic carries
  const fs::path path = temp_dir() / "types.mcap";
  std::map<std::string, uint16_t> channel;
  {
    mcap::Writer w;
    ASSERT_TRUE(w.open(path.string()).ok());
    for (const auto& [type, bytes] : msgs) {
      const std::string schema = mcap::ros2::schema_text(type);
      ASSERT_FALSE(schema.empty()) << type;
      const uint16_t s = w.add_schema(type, "ros2msg", schema);
      channel[type] = w.add_channel(s, "/t/" + type, "cdr");
      ASSERT_TRUE(w.write(channel[type], 0, 1, 1, bytes.data(), bytes.size()).ok());
    }
    ASSERT_TRUE(w.close().ok());
  }
  mcap::Reader r;
  ASSERT_TRUE(r.open(path.string()).ok());
  mcap::RecordCursor c(r);
  mcap::MessageView m;
  std::map<std::string, std::string> got;
  while (c.next_message(&m)) {
    const auto& ch = c.channels().at(m.channel_id);
    const auto& schema = r.summary().schemas.at(ch.schema_id);
    got[schema.name] = std::string(reinterpret_cast<const char*>(m.data), m.size);
  }
  ASSERT_TRUE(c.error().ok()) << c.error().message();
  EXPECT_EQ(got, msgs);
  // Decoded values equal the originals (the generated types' operator==).
  EXPECT_EQ((from_cdr<sensor_msgs::msg::ImagePubSubType, sensor_msgs::msg::Image>(
                got["sensor_msgs/msg/Image"])),
            sample_image());
  auto view =
      from_cdr<affordflow_msgs::msg::CameraViewPubSubType, affordflow_msgs::msg::CameraView>(
          got["affordflow_msgs/msg/CameraView"]);
  EXPECT_EQ(view.depth(), sample_image());
  EXPECT_EQ(view.fx(), 525.0);
  auto result =
      from_cdr<affordflow_msgs::msg::ActionResultPubSubType, affordflow_msgs::msg::ActionResult>(
          got["affordflow_msgs/msg/ActionResult"]);
  EXPECT_EQ(result.reason(), "out of reach");
  EXPECT_EQ(result.object_z_m(), -0.13);
}

// The ros2msg texts name the IDL's members in the IDL's order (the CDR layout depends on it).
TEST(McapMessages, SchemaTextsMatchTheIdl) {
  std::string idl;
  for (const char* f : {"builtin_interfaces", "std_msgs", "geometry_msgs", "sensor_msgs",
                        "visualization_msgs", "affordflow_msgs"}) {
    std::ifstream in(std::string("schemas/") + f + ".idl");
    ASSERT_TRUE(in) << f;
    idl += std::string(std::istreambuf_iterator<char>(in), {});
  }
  for (const std::string& type : mcap::ros2::known_types()) {
    const std::string name = type.substr(type.rfind('/') + 1);
    const auto members = idl_members(idl, name);
    ASSERT_FALSE(members.empty()) << type << " is not in schemas/*.idl";
    EXPECT_EQ(msg_fields(mcap::ros2::schema_text(type)), members) << type;
  }
}

TEST(McapMessageCodecs, RoundTripsAsCdrBytes) {
  const auto make_port_codec = [](const std::string& t) {
    return dds::make_codec_for_port_type(t);
  };
  std::vector<uint8_t> bytes;
  Packet out;
  {
    PointCloud cloud;
    cloud.frame = "hand";
    cloud.points = {{0.1f, 0.2f, 0.3f}, {-1.f, 2.f, 3.5f}};
    auto c = make_port_codec("PointCloud");
    ASSERT_TRUE(c);
    EXPECT_EQ(c->ros_type(), "sensor_msgs/msg/PointCloud2");
    ASSERT_TRUE(c->encode_cdr(make_packet<PointCloud>(cloud, 1234567890123), bytes).ok());
    ASSERT_TRUE(c->decode_cdr(bytes.data(), bytes.size(), &out).ok());
    EXPECT_EQ(out.timestamp_ns, 1234567890123);
    EXPECT_EQ(out.get<PointCloud>().points, cloud.points);
    EXPECT_EQ(out.get<PointCloud>().frame, "hand");
    // Packed float32 with normals (the decoder's fast path): a non-finite point is dropped
    // with its normal.
    PointCloud holes = cloud;
    holes.points.insert(holes.points.begin() + 1, Eigen::Vector3f(NAN, 0.f, 0.f));
    holes.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    ASSERT_TRUE(c->encode_cdr(make_packet<PointCloud>(holes, 5), bytes).ok());
    ASSERT_TRUE(c->decode_cdr(bytes.data(), bytes.size(), &out).ok());
    EXPECT_EQ(out.get<PointCloud>().points, cloud.points);
    ASSERT_EQ(out.get<PointCloud>().normals.size(), 2u);
    EXPECT_EQ(out.get<PointCloud>().normals[1], Eigen::Vector3f(0, 0, 1));
    ASSERT_TRUE(c->encode_cdr(make_packet<PointCloud>(cloud, 1234567890123), bytes).ok());
    // Damaged CDR: an error, never a crash.
    for (size_t cut = 0; cut < bytes.size(); cut += 7)
      EXPECT_FALSE(c->decode_cdr(bytes.data(), cut, &out).ok()) << cut;
  }
  {
    CameraView v;
    v.depth = Image(4, 3, PixelFormat::kDepth32F);
    v.depth.data[5] = 7;
    v.label = Image(4, 3, PixelFormat::kLabel16);
    v.color = Image(4, 3, PixelFormat::kRgb8);
    v.intrinsics.width = 4;
    v.intrinsics.height = 3;
    v.T_robot_camera.linear() =
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    v.T_robot_camera.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
    auto c = make_port_codec("CameraView");
    ASSERT_TRUE(c);
    ASSERT_TRUE(c->encode_cdr(make_packet<CameraView>(v, view_timestamp(3, 2)), bytes).ok());
    ASSERT_TRUE(c->decode_cdr(bytes.data(), bytes.size(), &out).ok());
    const auto& w = out.get<CameraView>();
    EXPECT_EQ(out.timestamp_ns, 50);
    EXPECT_EQ(w.depth.data, v.depth.data);
    EXPECT_EQ(w.depth.format, PixelFormat::kDepth32F);
    EXPECT_EQ(w.label.format, PixelFormat::kLabel16);
    EXPECT_EQ(w.color.data, v.color.data);
    EXPECT_TRUE(w.T_robot_camera.matrix() == v.T_robot_camera.matrix());  // exact
    EXPECT_EQ(w.intrinsics.fx, v.intrinsics.fx);
  }
  {
    Record rec;
    rec.columns = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"a"});
    rec.values = {RecordValue(int64_t{5})};
    auto c = make_port_codec("Record");
    ASSERT_TRUE(c->encode_cdr(make_packet<Record>(rec, 3), bytes).ok());
    ASSERT_TRUE(c->decode_cdr(bytes.data(), bytes.size(), &out).ok());
    EXPECT_EQ(out.get<Record>().values, rec.values);
  }
  EXPECT_EQ(make_port_codec("ToolPose"), nullptr);
}

TEST(McapNodes, RecordThenPlay) {
  const fs::path dir = temp_dir() / "nodes";
  fs::create_directories(dir);
  NodeEnvironment env;
  env.name = "rec";
  env.run_dir = dir.string();
  env.graph_dir = dir.string();
  {
    std::ofstream(dir / "graph.resolved.yaml") << "name: test_graph\nparams: {seed: 3}\n";
    NodeHarness h("mcap_record",
                  {{"path", std::string("r.mcap")},
                   {"topics", std::vector<std::string>{"/a/cloud", "/a/record"}}},
                  env);
    ASSERT_TRUE(h.open().ok());
    for (int i = 0; i < 5; ++i) {
      PointCloud cloud;
      cloud.frame = "hand";
      cloud.points.assign(static_cast<size_t>(i + 1), Eigen::Vector3f(float(i), 0, 1));
      ASSERT_TRUE(h.fire({{"in0", make_packet<PointCloud>(cloud, i * 10)}}, i * 10).ok());
      Record rec;
      rec.columns = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"i"});
      rec.values = {RecordValue(int64_t{i})};
      ASSERT_TRUE(h.fire({{"in1", make_packet<Record>(rec, i * 10 + 1)}}, i * 10 + 1).ok());
    }
    ASSERT_TRUE(h.finish().ok());
  }
  mcap::Reader r;
  ASSERT_TRUE(r.open((dir / "r.mcap").string()).ok());
  const auto& s = r.summary();
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.statistics.message_count, 10u);
  ASSERT_EQ(s.attachments.size(), 1u);
  EXPECT_EQ(s.attachments[0].name, "graph.resolved.yaml");
  ASSERT_EQ(s.metadata.size(), 1u);
  mcap::Metadata md;
  ASSERT_TRUE(r.read_metadata(s.metadata[0], &md).ok());
  EXPECT_EQ(md.values.at("graph"), "test_graph");
  EXPECT_EQ(md.values.at("parameters"), "seed=3");
  EXPECT_EQ(md.values.at("software").rfind("affordflow ", 0), 0u);
  EXPECT_FALSE(md.values.at("command_line").empty());

  NodeHarness play("mcap_source",
                   {{"path", (dir / "r.mcap").string()},
                    {"clouds", std::vector<std::string>{"/a/cloud"}},
                    {"records", std::vector<std::string>{"/a/record"}}},
                   env);
  ASSERT_TRUE(play.open().ok());
  ASSERT_TRUE(play.run_source(100).ok());
  EXPECT_TRUE(play.ended());
  const auto& clouds = play.outputs("cloud0");
  const auto& records = play.outputs("record0");
  ASSERT_EQ(clouds.size(), 5u);
  ASSERT_EQ(records.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(clouds[i].timestamp_ns, i * 10);
    EXPECT_EQ(clouds[i].get<PointCloud>().size(), static_cast<size_t>(i + 1));
    EXPECT_EQ(records[i].timestamp_ns, i * 10 + 1);
  }
  // A channel the file does not have: open() fails, naming the file and its channels.
  NodeHarness bad(
      "mcap_source",
      {{"path", (dir / "r.mcap").string()}, {"images", std::vector<std::string>{"/nope"}}}, env);
  Status st = bad.open();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("has no channel '/nope'"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("/a/cloud"), std::string::npos) << st.message();
  // A channel of another type.
  NodeHarness wrong(
      "mcap_source",
      {{"path", (dir / "r.mcap").string()}, {"images", std::vector<std::string>{"/a/cloud"}}}, env);
  st = wrong.open();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("holds sensor_msgs/msg/PointCloud2"), std::string::npos)
      << st.message();
}

// mcap_record has one input per topic and mcap_source one output per channel of each list: the
// declaration follows the parameters (no fixed banks), up to 256 per list.
TEST(McapNodes, PortsFollowTheParameters) {
  auto names = [](const std::string& prefix, size_t n) {
    std::vector<std::string> v;
    for (size_t i = 0; i < n; ++i) v.push_back(prefix + std::to_string(i));
    return v;
  };
  NodeHarness rec("mcap_record", {{"topics", names("/t/", 12)}});
  const auto& ins = rec.decl().inputs();
  ASSERT_EQ(ins.size(), 12u);
  for (size_t i = 0; i < ins.size(); ++i) {
    EXPECT_EQ(ins[i].name, "in" + std::to_string(i));
    EXPECT_EQ(ins[i].type, "any");
    EXPECT_TRUE(ins[i].optional);
    EXPECT_EQ(ins[i].doc, "recorded as channel topics[" + std::to_string(i) + "]");
  }
  EXPECT_TRUE(rec.decl().outputs().empty());
  // The listed declaration (default parameters: no topics) has no inputs.
  EXPECT_TRUE(NodeRegistry::instance().find("mcap_record")->decl.inputs().empty());

  NodeHarness play("mcap_source", {{"path", std::string("x.mcap")},
                                   {"clouds", names("/c/", 6)},
                                   {"records", names("/r/", 1)},
                                   {"views", names("/v/", 2)}});
  std::vector<std::string> outs, types;
  for (const auto& o : play.decl().outputs()) {
    outs.push_back(o.name);
    types.push_back(o.type);
  }
  EXPECT_EQ(outs, (std::vector<std::string>{"cloud0", "cloud1", "cloud2", "cloud3", "cloud4",
                                            "cloud5", "record0", "view0", "view1"}));
  EXPECT_EQ(types, (std::vector<std::string>{"PointCloud", "PointCloud", "PointCloud", "PointCloud",
                                             "PointCloud", "PointCloud", "Record", "CameraView",
                                             "CameraView"}));
  EXPECT_EQ(play.decl().outputs()[7].doc, "views[0]");
  EXPECT_TRUE(NodeRegistry::instance().find("mcap_source")->decl.outputs().empty());

  // A bound against hostile values, reported as the parameter's range problem.
  NodeHarness most("mcap_record", {{"topics", names("/t/", 256)}});
  EXPECT_EQ(most.decl().inputs().size(), 256u);
  try {
    NodeHarness h("mcap_record", {{"topics", names("/t/", 257)}});
    ADD_FAILURE() << "257 topics accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must have at most 256"), std::string::npos) << e.what();
  }
  try {
    NodeHarness h("mcap_source", {{"path", std::string("x.mcap")}, {"images", names("/i/", 300)}});
    ADD_FAILURE() << "300 images accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must have at most 256"), std::string::npos) << e.what();
  }
}

// An edge to a port the parameters do not name fails validation as an unknown port.
TEST(McapNodes, AnEdgeToAPortTheParametersDoNotNameIsUnknown) {
  const std::string record =
      "name: t\nnodes:\n  src: {type: counter, params: {count: 2}}\n"
      "  record: {type: mcap_record, params: {topics: [/a, /b]}}\nedges:\n"
      "  - {from: src.record, to: record.in0}\n"
      "  - {from: src.record, to: record.in2}\n";
  LoadResult r = load_graph_text(record, "record.yaml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u) << format_diagnostics(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, "unknown-port");
  EXPECT_EQ(r.diagnostics[0].message, "node 'record' (mcap_record) has no input 'in2'");
  EXPECT_EQ(r.diagnostics[0].hint, "did you mean 'in0'?");
  // With the third topic, the same edge is fine.
  LoadResult ok = load_graph_text(
      std::regex_replace(record, std::regex("\\[/a, /b\\]"), "[/a, /b, /c]"), "record.yaml");
  EXPECT_TRUE(ok.ok()) << format_diagnostics(ok.diagnostics);

  const std::string source =
      "name: t\nnodes:\n  play: {type: mcap_source, params: {path: x.mcap, clouds: [/c]}}\n"
      "  rec: {type: mcap_record, params: {topics: [/a, /b]}}\nedges:\n"
      "  - {from: play.cloud0, to: rec.in0}\n"
      "  - {from: play.view0, to: rec.in1}\n";
  r = load_graph_text(source, "source.yaml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u) << format_diagnostics(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, "unknown-port");
  EXPECT_EQ(r.diagnostics[0].message, "node 'play' (mcap_source) has no output 'view0'");
  EXPECT_NE(r.diagnostics[0].hint.find("cloud0"), std::string::npos) << r.diagnostics[0].hint;
}
