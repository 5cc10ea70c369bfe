// dds_publish -> dds_subscribe in one process (node harnesses, the shared participant), bad
// input on a subscribed topic, type mismatches, and the local-only profile's sockets.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/conversions.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/testing.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "sensor_msgsPubSubTypes.h"

namespace affordflow::dds {
namespace {

std::string unique_topic(const std::string& base) {
  return "/affordflow_test/" + base + "_" + std::to_string(::getpid());
}

PointCloud cloud_of(int i) {
  PointCloud c;
  c.frame = "hand";
  for (int k = 0; k < 100; ++k) c.points.emplace_back(float(i), float(k), 0.5f);
  return c;
}

TEST(DdsPubSub, InProcessPointCloudsArriveInOrderAndIntact) {
  const std::string topic = unique_topic("clouds");
  const int64_t domain = 41;
  NodeHarness sub("dds_subscribe", {{"topic", topic},
                                    {"type", std::string("PointCloud")},
                                    {"history", std::string("keep_all")},
                                    {"domain", domain},
                                    {"count", int64_t{20}},
                                    {"idle_timeout_s", 10.0},
                                    {"frame", std::string("hand")}});
  ASSERT_TRUE(sub.open().ok());
  NodeHarness pub("dds_publish", {{"topic", topic},
                                  {"type", std::string("PointCloud")},
                                  {"history", std::string("keep_all")},
                                  {"domain", domain},
                                  {"wait_for_subscribers", int64_t{1}}});
  ASSERT_TRUE(pub.open().ok());
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE(pub.fire({{"in", make_packet<PointCloud>(cloud_of(i), 1000 + i)}}, 1000 + i).ok());
  ASSERT_TRUE(pub.finish().ok());
  ASSERT_TRUE(sub.run_source().ok());
  ASSERT_TRUE(sub.ended());
  ASSERT_TRUE(sub.finish().ok());
  const auto& out = sub.outputs("cloud");
  ASSERT_EQ(out.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(out[i].timestamp_ns, 1000 + i);
    const auto& c = out[i].get<PointCloud>();
    EXPECT_EQ(c.frame, "hand");
    ASSERT_EQ(c.size(), 100u);
    EXPECT_EQ(c.points[7], Eigen::Vector3f(float(i), 7.f, 0.5f));
  }
}

TEST(DdsPubSub, TypeFromFirstPacketAndRecords) {
  const std::string topic = unique_topic("records");
  const int64_t domain = 42;
  NodeHarness sub("dds_subscribe", {{"topic", topic},
                                    {"type", std::string("Record")},
                                    {"history", std::string("keep_all")},
                                    {"domain", domain},
                                    {"count", int64_t{3}},
                                    {"idle_timeout_s", 10.0}});
  ASSERT_TRUE(sub.open().ok());
  NodeHarness pub("dds_publish",
                  {{"topic", topic}, {"domain", domain}, {"history", std::string("keep_all")}});
  ASSERT_TRUE(pub.open().ok());
  auto cols = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"i", "s"});
  // The writer is created with the first packet: give discovery a moment before writing.
  for (int i = 0; i < 3; ++i) {
    Record r;
    r.columns = cols;
    r.values = {int64_t{i}, std::string("v") + std::to_string(i)};
    ASSERT_TRUE(pub.fire({{"in", make_packet<Record>(r, i)}}, i).ok());
    if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  ASSERT_TRUE(pub.finish().ok());
  ASSERT_TRUE(sub.run_source().ok());
  const auto& out = sub.outputs("record");
  ASSERT_GE(out.size(), 2u);  // the first may precede the match (volatile)
  const Record& last = out.back().get<Record>();
  EXPECT_EQ(std::get<std::string>(last.values[1]), "v2");
  EXPECT_EQ(out.front().get<Record>().columns.get(), last.columns.get());
}

TEST(DdsPubSub, InProcessTransientLocalLateJoiner) {
  const std::string topic = unique_topic("late");
  const int64_t domain = 43;
  NodeHarness pub("dds_publish", {{"topic", topic},
                                  {"type", std::string("PointCloud")},
                                  {"durability", std::string("transient_local")},
                                  {"depth", int64_t{10}},
                                  {"domain", domain}});
  ASSERT_TRUE(pub.open().ok());
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(pub.fire({{"in", make_packet<PointCloud>(cloud_of(i), i)}}, i).ok());
  // Subscribed only now.
  NodeHarness sub("dds_subscribe", {{"topic", topic},
                                    {"durability", std::string("transient_local")},
                                    {"domain", domain},
                                    {"count", int64_t{5}},
                                    {"idle_timeout_s", 10.0}});
  ASSERT_TRUE(sub.open().ok());
  ASSERT_TRUE(sub.run_source().ok());
  EXPECT_EQ(sub.outputs("cloud").size(), 5u);
  ASSERT_TRUE(pub.finish().ok());
}

/// Writes arbitrary bytes under a real type name: what a broken or hostile peer could send.
class RawType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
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

TEST(DdsPubSub, MalformedMessagesAreDroppedAndCounted) {
  const std::string topic = unique_topic("malformed");
  const int64_t domain = 44;
  Status s0;
  auto node_participant = Participant::shared({static_cast<int>(domain), ""}, &s0);  // the node's
  ASSERT_TRUE(node_participant) << s0.message();
  NodeHarness sub("dds_subscribe", {{"topic", topic},
                                    {"history", std::string("keep_all")},
                                    {"domain", domain},
                                    {"idle_timeout_s", 2.0},
                                    {"frame", std::string("hand")}});
  ASSERT_TRUE(sub.open().ok());
  // A raw participant of its own (not the node's) so that the bytes cross the transport.
  Status s;
  auto raw = Participant::create({static_cast<int>(domain), "local"}, &s);
  ASSERT_TRUE(raw) << s.message();
  fdds::TypeSupport raw_type(new RawType("sensor_msgs::msg::dds_::PointCloud2_"));
  ASSERT_EQ(raw_type.register_type(raw->get()), ReturnCode_t::RETCODE_OK);
  auto* t = raw->get()->create_topic(to_dds_topic(topic), raw_type.get_type_name(),
                                     fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriterQos qos = raw->publisher()->get_default_datawriter_qos();
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  auto* w = raw->publisher()->create_datawriter(t, qos);
  ASSERT_TRUE(w);
  fdds::PublicationMatchedStatus matched;
  for (int i = 0; i < 500 && matched.current_count < 1; ++i) {
    w->get_publication_matched_status(matched);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(matched.current_count, 1);

  // 1. well-formed CDR of a consistent cloud (passes), 2. a consistent cloud in another frame,
  // 3. CDR of an inconsistent cloud (data too short), 4. truncated CDR, 5. a huge sequence length.
  auto cdr = [](const sensor_msgs::msg::PointCloud2& m) {
    sensor_msgs::msg::PointCloud2PubSubType ts;
    sensor_msgs::msg::PointCloud2 copy = m;
    eprosima::fastrtps::rtps::SerializedPayload_t p(ts.getSerializedSizeProvider(&copy)());
    EXPECT_TRUE(ts.serialize(&copy, &p));
    return std::vector<uint8_t>(p.data, p.data + p.length);
  };
  sensor_msgs::msg::PointCloud2 good;
  to_msg(cloud_of(1), 5, good);
  sensor_msgs::msg::PointCloud2 other_frame = good;
  other_frame.header().frame_id("camera");
  sensor_msgs::msg::PointCloud2 short_data = good;
  short_data.data().resize(10);
  std::vector<uint8_t> truncated = cdr(good);
  truncated.resize(30);
  std::vector<uint8_t> huge = cdr(good);
  // The fields count follows the header (4 encapsulation + 8 stamp + 4 + "hand\0" -> 21, aligned
  // 24) and height/width (8): offset 32.
  huge[32] = 0xff, huge[33] = 0xff, huge[34] = 0xff, huge[35] = 0x7f;
  for (auto* bytes :
       {new std::vector<uint8_t>(cdr(good)), new std::vector<uint8_t>(cdr(other_frame)),
        new std::vector<uint8_t>(cdr(short_data)), new std::vector<uint8_t>(truncated),
        new std::vector<uint8_t>(huge), new std::vector<uint8_t>(cdr(good))}) {
    EXPECT_TRUE(w->write(bytes));
    delete bytes;
  }
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  ASSERT_TRUE(sub.run_source().ok());  // ends by the idle timeout
  ASSERT_TRUE(sub.finish().ok());
  EXPECT_EQ(sub.outputs("cloud").size(), 2u);  // the two good ones
  EXPECT_EQ(node_participant->undecodable("sensor_msgs::msg::dds_::PointCloud2_"), 2u);
  raw->publisher()->delete_datawriter(w);
}

TEST(DdsPubSub, TypeMismatchIsReportedAndNothingArrives) {
  const std::string topic = unique_topic("mismatch");
  const int64_t domain = 45;
  NodeHarness sub("dds_subscribe", {{"topic", topic},
                                    {"type", std::string("PointCloud")},
                                    {"domain", domain},
                                    {"idle_timeout_s", 1.5}});
  ASSERT_TRUE(sub.open().ok());
  Status s;
  auto other = Participant::create({static_cast<int>(domain), "local"}, &s);
  ASSERT_TRUE(other);
  auto codec = make_codec_for_port_type("Image");
  auto* t = other->topic(to_dds_topic(topic), *codec, &s);
  ASSERT_TRUE(t) << s.message();
  auto* w =
      other->publisher()->create_datawriter(t, other->publisher()->get_default_datawriter_qos());
  ASSERT_TRUE(w);
  auto shared = Participant::shared({static_cast<int>(domain), ""}, &s);
  ASSERT_TRUE(shared);
  for (int i = 0; i < 300 && shared->type_mismatches(to_dds_topic(topic)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(shared->type_mismatches(to_dds_topic(topic)), 1u);
  auto sample = codec->new_sample();
  ASSERT_TRUE(
      codec->encode(make_packet<Image>(Image(2, 2, PixelFormat::kGray8), 0), sample.get()).ok());
  w->write(sample.get());
  ASSERT_TRUE(sub.run_source().ok());
  ASSERT_TRUE(sub.finish().ok());
  EXPECT_TRUE(sub.outputs("cloud").empty());
  other->publisher()->delete_datawriter(w);
}

TEST(DdsPubSub, ParameterAndProfileErrors) {
  EXPECT_THROW(NodeHarness("dds_publish", {{"topic", std::string("no_slash")}}),
               std::invalid_argument);
  EXPECT_THROW(
      NodeHarness("dds_publish", {{"topic", std::string("/x")}, {"type", std::string("Dataset")}}),
      std::invalid_argument);
  NodeHarness bad_profile("dds_subscribe", {{"topic", std::string("/x")},
                                            {"profile", std::string("/nonexistent/profile.xml")}});
  EXPECT_FALSE(bad_profile.open().ok());
  setenv("AFFORDFLOW_DDS_DOMAIN", "abc", 1);
  int d = 0;
  EXPECT_FALSE(resolve_domain(-1, &d).ok());
  setenv("AFFORDFLOW_DDS_DOMAIN", "17", 1);
  ASSERT_TRUE(resolve_domain(-1, &d).ok());
  EXPECT_EQ(d, 17);
  EXPECT_TRUE(resolve_domain(3, &d).ok());
  EXPECT_EQ(d, 3);
  unsetenv("AFFORDFLOW_DDS_DOMAIN");
  EXPECT_FALSE(resolve_domain(300, &d).ok());
}

/// The local-only profile: every UDP socket of this process is bound to 127.0.0.1, except the
/// multicast discovery receiver (239.255.0.1 on the domain's multicast port, joined on loopback
/// only, by the interface whitelist).
TEST(DdsPubSub, LocalProfileBindsOnlyLoopback) {
  const int domain = 46;
  Status s;
  auto p = Participant::create({domain, "local"}, &s);
  ASSERT_TRUE(p) << s.message();
  auto codec = make_codec_for_port_type("Record");
  auto* t = p->topic("rt/affordflow_test/sockets", *codec, &s);
  ASSERT_TRUE(p->publisher()->create_datawriter(t, p->publisher()->get_default_datawriter_qos()));
  std::set<std::string> inodes;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(e.path(), ec).string();
    if (target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::ifstream udp("/proc/net/udp");
  std::string line;
  std::getline(udp, line);
  int ours = 0;
  const unsigned multicast_port = 7400 + 250 * domain;
  while (std::getline(udp, line)) {
    std::istringstream in(line);
    std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
    in >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    if (!inodes.count(inode)) continue;
    ++ours;
    const std::string addr = local.substr(0, 8);
    const unsigned port = std::stoul(local.substr(9), nullptr, 16);
    if (addr == "0100007F") continue;  // 127.0.0.1
    // Multicast receivers bind the group (239.255.0.1) or any address on the discovery port.
    EXPECT_TRUE(addr == "00000000" || addr == "0100FFEF") << line;
    EXPECT_EQ(port, multicast_port)
        << "a socket bound to any address, not the multicast port: " << line;
  }
  EXPECT_GT(ours, 0);
}

}  // namespace
}  // namespace affordflow::dds
