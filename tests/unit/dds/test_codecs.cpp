// Codec round trips (engine value -> message -> CDR -> message -> engine value) and malformed
// input.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "../hostile_files.h"
#include "affordflow/dds/codecs.h"
#include "affordflow/dds/conversions.h"
#include "affordflow/dds/placement.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/markers.h"

namespace affordflow::dds {
namespace {

namespace pf = sensor_msgs::msg::PointField_Constants;

PointCloud sample_cloud(size_t n, bool normals, bool colours) {
  PointCloud c;
  c.frame = "hand";
  for (size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i);
    c.points.emplace_back(0.01f * t, -0.02f * t, 0.5f + 0.001f * t);
    if (normals) c.normals.push_back(Eigen::Vector3f(t, 1, 2).normalized());
    if (colours) c.rgb.push_back(static_cast<uint32_t>(i * 2654435761u) & 0xFFFFFFu);
  }
  return c;
}

/// value -> packet -> codec -> CDR bytes -> codec -> packet.
template <class T>
Packet through_cdr(const std::string& port_type, const T& value, int64_t ts) {
  auto codec = make_codec_for_port_type(port_type);
  EXPECT_TRUE(codec);
  auto counter = std::make_shared<std::atomic<uint64_t>>(0);
  auto ts_support = codec->make_type_support(counter);
  auto sample = codec->new_sample();
  Packet in = make_packet<T>(value, ts);
  EXPECT_TRUE(codec->encode(in, sample.get()).ok());
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      ts_support->getSerializedSizeProvider(sample.get())());
  EXPECT_TRUE(ts_support->serialize(sample.get(), &payload));
  auto back = codec->new_sample();
  EXPECT_TRUE(ts_support->deserialize(&payload, back.get()));
  Packet out;
  Status s = codec->decode(back.get(), &out);
  EXPECT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(counter->load(), 0u);
  return out;
}

void expect_same(const PointCloud& a, const PointCloud& b) {
  EXPECT_EQ(a.frame, b.frame);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.normals.size(), b.normals.size());
  EXPECT_EQ(a.rgb, b.rgb);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.points[i], b.points[i]);
    if (a.has_normals()) {
      EXPECT_EQ(a.normals[i], b.normals[i]);
    }
  }
}

TEST(DdsTopicNames, RosToDdsAndBack) {
  EXPECT_EQ(to_dds_topic("/affordflow/tool_cloud"), "rt/affordflow/tool_cloud");
  EXPECT_EQ(to_ros_topic("rt/affordflow/tool_cloud"), "/affordflow/tool_cloud");
  EXPECT_EQ(to_ros_topic("plain"), "plain");
  EXPECT_EQ(dds_topic_from_user("affordflow/x"), "rt/affordflow/x");
  EXPECT_EQ(dds_topic_from_user("rt/affordflow/x"), "rt/affordflow/x");
  EXPECT_EQ(check_ros_topic_name("/affordflow/tool_cloud"), "");
  EXPECT_NE(check_ros_topic_name("affordflow"), "");
  EXPECT_NE(check_ros_topic_name("/a//b"), "");
  EXPECT_NE(check_ros_topic_name("/a/"), "");
  EXPECT_NE(check_ros_topic_name("/a b"), "");
  EXPECT_NE(check_ros_topic_name("/a/1b"), "");
}

TEST(DdsCodecs, TimeSplitsNanoseconds) {
  builtin_interfaces::msg::Time t;
  for (int64_t ns : {int64_t{0}, int64_t{1}, int64_t{1'999'999'999}, int64_t{-1},
                     int64_t{-1'500'000'000}, int64_t{1'700'000'000'123'456'789}}) {
    to_time(ns, t);
    EXPECT_LT(t.nanosec(), 1'000'000'000u);
    EXPECT_EQ(from_time(t), ns);
  }
}

TEST(DdsCodecs, PointCloudRoundTrip) {
  for (bool normals : {false, true}) {
    for (bool colours : {false, true}) {
      const PointCloud c = sample_cloud(257, normals, colours);
      Packet p = through_cdr<PointCloud>("PointCloud", c, 42'000'000'007);
      EXPECT_EQ(p.timestamp_ns, 42'000'000'007);
      expect_same(c, p.get<PointCloud>());
    }
  }
  Packet empty = through_cdr<PointCloud>("PointCloud", PointCloud{}, 3);
  EXPECT_TRUE(empty.get<PointCloud>().empty());
}

TEST(DdsCodecs, PointCloudMessageLayout) {
  sensor_msgs::msg::PointCloud2 m;
  to_msg(sample_cloud(5, true, true), 7, m);
  EXPECT_EQ(m.header().frame_id(), "hand");
  EXPECT_EQ(m.height(), 1u);
  EXPECT_EQ(m.width(), 5u);
  EXPECT_EQ(m.point_step(), 28u);
  EXPECT_EQ(m.row_step(), 140u);
  EXPECT_EQ(m.data().size(), 140u);
  EXPECT_TRUE(m.is_dense());
  EXPECT_FALSE(m.is_bigendian());
  std::vector<std::string> names;
  for (const auto& f : m.fields()) {
    names.push_back(f.name());
    EXPECT_EQ(f.datatype(), pf::FLOAT32);
    EXPECT_EQ(f.count(), 1u);
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"x", "y", "z", "normal_x", "normal_y", "normal_z", "rgb"}));
}

/// A PCL-style organised cloud: float64 xyz with padding, a NaN point, big-endian.
TEST(DdsCodecs, PointCloudForeignLayout) {
  for (bool big : {false, true}) {
    sensor_msgs::msg::PointCloud2 m;
    m.header().frame_id("camera");
    m.height(2);
    m.width(2);
    m.point_step(32);
    m.row_step(2 * 32 + 8);  // row padding
    m.is_bigendian(big);
    std::vector<sensor_msgs::msg::PointField> fields(3);
    const char* names[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      fields[i].name(names[i]);
      fields[i].offset(static_cast<uint32_t>(8 * i));
      fields[i].datatype(pf::FLOAT64);
      fields[i].count(1);
    }
    m.fields(fields);
    m.data().assign(m.row_step() * 2, 0);
    auto put = [&](size_t r, size_t c, int k, double v) {
      uint8_t b[8];
      std::memcpy(b, &v, 8);
      if (big) std::reverse(b, b + 8);
      std::memcpy(m.data().data() + r * m.row_step() + c * 32 + 8 * k, b, 8);
    };
    for (size_t r = 0; r < 2; ++r)
      for (size_t c = 0; c < 2; ++c)
        for (int k = 0; k < 3; ++k)
          put(r, c, k, (r == 1 && c == 0) ? std::nan("") : 1.0 + r + 0.5 * c + k);
    PointCloud cloud;
    int64_t ts = 0;
    ASSERT_TRUE(from_msg(m, cloud, &ts).ok());
    EXPECT_EQ(cloud.frame, "camera");
    ASSERT_EQ(cloud.size(), 3u);  // the NaN point is dropped
    EXPECT_FLOAT_EQ(cloud.points[1].x(), 1.5f);
    EXPECT_FLOAT_EQ(cloud.points[2].z(), 4.5f);
  }
}

TEST(DdsCodecs, PointCloudMalformedIsAnError) {
  sensor_msgs::msg::PointCloud2 good;
  to_msg(sample_cloud(10, false, false), 0, good);
  PointCloud out;
  auto bad = good;
  bad.data().resize(50);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.point_step(0);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.row_step(5);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.fields()[2].offset(1000);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.fields()[0].datatype(pf::INT16);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.fields().pop_back();
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
  bad = good;
  bad.width(0xFFFFFFFFu);
  bad.height(0xFFFFFFFFu);
  EXPECT_FALSE(from_msg(bad, out, nullptr).ok());
}

TEST(DdsCodecs, ImageRoundTripEveryFormat) {
  for (PixelFormat f : {PixelFormat::kGray8, PixelFormat::kRgb8, PixelFormat::kDepth16Mm,
                        PixelFormat::kDepth32F, PixelFormat::kLabel16}) {
    Image img(13, 7, f);
    img.frame = "camera";
    for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<uint8_t>(i * 31 + 7);
    Packet p = through_cdr<Image>("Image", img, 99);
    const Image& back = p.get<Image>();
    EXPECT_EQ(back.format, f) << ros_encoding(f);
    EXPECT_EQ(back.width, 13);
    EXPECT_EQ(back.height, 7);
    EXPECT_EQ(back.frame, "camera");
    EXPECT_EQ(back.data, img.data);
    EXPECT_EQ(p.timestamp_ns, 99);
  }
  sensor_msgs::msg::Image m;
  to_msg(Image(2, 2, PixelFormat::kDepth32F), 0, m);
  EXPECT_EQ(m.encoding(), "32FC1");
  EXPECT_EQ(m.step(), 8u);
  to_msg(Image(2, 2, PixelFormat::kDepth16Mm), 0, m);
  EXPECT_EQ(m.encoding(), "16UC1");
}

TEST(DdsCodecs, ImageForeignAndMalformed) {
  sensor_msgs::msg::Image m;
  m.width(2);
  m.height(2);
  m.encoding("bgr8");
  m.step(8);  // 2 bytes of padding per row
  m.data({1, 2, 3, 4, 5, 6, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0});
  Image img;
  ASSERT_TRUE(from_msg(m, img, nullptr).ok());
  EXPECT_EQ(img.format, PixelFormat::kRgb8);
  EXPECT_EQ(img.data, (std::vector<uint8_t>{3, 2, 1, 6, 5, 4, 9, 8, 7, 12, 11, 10}));
  m.encoding("yuv422");
  EXPECT_FALSE(from_msg(m, img, nullptr).ok());
  m.encoding("rgb8");
  m.step(5);
  EXPECT_FALSE(from_msg(m, img, nullptr).ok());
  m.step(6);
  m.data().resize(7);
  EXPECT_FALSE(from_msg(m, img, nullptr).ok());
  m.width(1u << 30);
  EXPECT_FALSE(from_msg(m, img, nullptr).ok());
}

TEST(DdsCodecs, RecordRoundTrip) {
  Record r;
  r.columns = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"tool", "phi_deg", "trial", "effect_m"});
  r.values = {std::string("rake2"), 90.0, int64_t{-3}, std::numeric_limits<double>::infinity()};
  Packet p = through_cdr<Record>("Record", r, -5);
  const Record& back = p.get<Record>();
  EXPECT_EQ(*back.columns, *r.columns);
  EXPECT_EQ(back.values, r.values);
  EXPECT_EQ(p.timestamp_ns, -5);

  affordflow_msgs::msg::Record m;
  to_msg(r, 0, m);
  m.values()[1].kind(9);
  Record out;
  EXPECT_FALSE(from_msg(m, out, nullptr).ok());
  to_msg(r, 0, m);
  m.columns().pop_back();
  EXPECT_FALSE(from_msg(m, out, nullptr).ok());
}

TEST(DdsCodecs, RecordStreamsShareTheirColumns) {
  auto codec = make_codec_for_port_type("Record");
  Record r;
  r.columns = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"a"});
  r.values = {1.0};
  auto sample = codec->new_sample();
  ASSERT_TRUE(codec->encode(make_packet<Record>(r, 0), sample.get()).ok());
  Packet a, b;
  ASSERT_TRUE(codec->decode(sample.get(), &a).ok());
  ASSERT_TRUE(codec->decode(sample.get(), &b).ok());
  EXPECT_EQ(a.get<Record>().columns.get(), b.get<Record>().columns.get());
}

TEST(DdsCodecs, FeatureVectorRoundTrip) {
  FeatureVector fv;
  fv.descriptor = "omsegi:BALAN";
  for (int i = 0; i < 296; ++i) fv.values.push_back(0.5f * static_cast<float>(i));
  Packet p = through_cdr<FeatureVector>("FeatureVector", fv, 1);
  EXPECT_EQ(p.get<FeatureVector>().descriptor, fv.descriptor);
  EXPECT_EQ(p.get<FeatureVector>().values, fv.values);
  EXPECT_EQ(p.get<FeatureVector>().names, nullptr);
  fv.names = std::make_shared<const std::vector<std::string>>(std::vector<std::string>(296, "n"));
  Packet q = through_cdr<FeatureVector>("FeatureVector", fv, 1);
  ASSERT_TRUE(q.get<FeatureVector>().names);
  EXPECT_EQ(q.get<FeatureVector>().names->size(), 296u);
}

TEST(DdsCodecs, CameraViewRoundTripIsExact) {
  CameraView v;
  v.depth = Image(4, 3, PixelFormat::kDepth32F);
  v.depth.data[5] = 7;
  v.label = Image(4, 3, PixelFormat::kLabel16);
  v.color = Image(4, 3, PixelFormat::kRgb8);
  v.color.data[2] = 200;
  v.intrinsics.width = 4;
  v.intrinsics.height = 3;
  v.intrinsics.fx = 525.5;
  v.T_robot_camera.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  v.T_robot_camera.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  v.T_robot_hand.translation() = Eigen::Vector3d(-0.3, 0.1, 0.05);
  Packet p = through_cdr<CameraView>("CameraView", v, view_timestamp(3, 2));
  const CameraView& w = p.get<CameraView>();
  EXPECT_EQ(p.timestamp_ns, view_timestamp(3, 2));
  EXPECT_EQ(w.depth.data, v.depth.data);
  EXPECT_EQ(w.label.format, PixelFormat::kLabel16);
  EXPECT_EQ(w.color.data, v.color.data);
  EXPECT_EQ(w.intrinsics.fx, 525.5);
  EXPECT_TRUE(w.T_robot_camera.matrix() == v.T_robot_camera.matrix());  // bit exact
  EXPECT_TRUE(w.T_robot_hand.matrix() == v.T_robot_hand.matrix());
  auto codec = make_codec_for_ros_type("affordflow_msgs/msg/CameraView");
  ASSERT_TRUE(codec);
  EXPECT_EQ(codec->port_type(), "CameraView");
  EXPECT_EQ(codec->dds_type(), "affordflow_msgs::msg::dds_::CameraView_");
}

TEST(DdsCodecs, CameraInfoRoundTripIsExact) {
  CameraInfo c;
  c.frame = "camera_depth_optical_frame";
  c.width = 640;
  c.height = 480;
  c.distortion_model = "plumb_bob";
  c.D = {-0.25, 0.08, 0.001, -0.0008, 1.0 / 3.0};
  c.K = {525.5, 0, 319.5, 0, 526.25, 239.5, 0, 0, 1};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.P = {520.0, 0, 320.0, -0.05, 0, 521.0, 240.0, 0, 0, 0, 1, 0};
  c.binning_x = 2;
  c.binning_y = 2;
  c.roi_x_offset = 8;
  c.roi_y_offset = 4;
  c.roi_width = 320;
  c.roi_height = 240;
  c.roi_do_rectify = true;
  Packet p = through_cdr<CameraInfo>("CameraInfo", c, 1'700'000'000'123'456'789);
  EXPECT_EQ(p.timestamp_ns, 1'700'000'000'123'456'789);
  EXPECT_TRUE(p.get<CameraInfo>() == c);
  auto codec = make_codec_for_ros_type("sensor_msgs/msg/CameraInfo");
  ASSERT_TRUE(codec);
  EXPECT_EQ(codec->port_type(), "CameraInfo");
  EXPECT_EQ(codec->dds_type(), "sensor_msgs::msg::dds_::CameraInfo_");
}

TEST(DdsCodecs, MarkerArrayRoundTripIsExact) {
  MarkerArray a;
  a.frame = "robot";
  Marker cube;
  cube.ns = "objects";
  cube.id = 3;
  cube.position = {-0.4, 0.1, -0.13};
  cube.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  cube.scale = {0.05, 0.06, 0.07};
  cube.color = {0.1f, 0.2f, 0.3f, 0.4f};
  cube.lifetime_ns = 1'500'000'000;
  Marker arrow;
  arrow.ns = "action";
  arrow.type = Marker::kArrow;
  arrow.points = {{-0.5, 0.1, -0.1}, {-0.35, 0.1, -0.1}};
  Marker text;
  text.type = Marker::kText;
  text.action = Marker::kDelete;
  text.text = "selection, episode 0";
  a.markers = {cube, arrow, text};
  Packet p = through_cdr<MarkerArray>("MarkerArray", a, 2'000'000'000);
  const MarkerArray& b = p.get<MarkerArray>();
  EXPECT_EQ(p.timestamp_ns, 2'000'000'000);
  EXPECT_EQ(b.frame, "robot");
  ASSERT_EQ(b.markers.size(), 3u);
  EXPECT_EQ(b.markers[0].ns, "objects");
  EXPECT_EQ(b.markers[0].id, 3);
  EXPECT_EQ(b.markers[0].position, cube.position);
  EXPECT_EQ(b.markers[0].orientation.coeffs(), cube.orientation.coeffs());
  EXPECT_EQ(b.markers[0].scale, cube.scale);
  EXPECT_EQ(b.markers[0].color, cube.color);
  EXPECT_EQ(b.markers[0].lifetime_ns, 1'500'000'000);
  EXPECT_EQ(b.markers[1].type, Marker::kArrow);
  EXPECT_EQ(b.markers[1].points, arrow.points);
  EXPECT_EQ(b.markers[2].action, Marker::kDelete);
  EXPECT_EQ(b.markers[2].text, "selection, episode 0");
  auto codec = make_codec_for_ros_type("visualization_msgs/msg/MarkerArray");
  ASSERT_TRUE(codec);
  EXPECT_EQ(codec->dds_type(), "visualization_msgs::msg::dds_::MarkerArray_");
  // The bytes cut anywhere, or with a huge marker count, are an error, never an allocation.
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(codec->encode_cdr(make_packet<MarkerArray>(a, 1), bytes).ok());
  Packet out;
  for (size_t cut = 0; cut < bytes.size(); cut += 7)
    EXPECT_FALSE(codec->decode_cdr(bytes.data(), cut, &out).ok()) << cut;
  std::vector<uint8_t> huge = bytes;
  huge[4] = huge[5] = huge[6] = 0xff;
  huge[7] = 0x7f;
  EXPECT_FALSE(codec->decode_cdr(huge.data(), huge.size(), &out).ok());
}

/// The byte API (what MCAP files hold) gives the same bytes as a DDS sample serialised by the
/// type support, and decodes them back.
TEST(DdsCodecs, CdrBytesAreTheWireBytes) {
  auto codec = make_codec_for_port_type("PointCloud");
  const Packet in = make_packet<PointCloud>(sample_cloud(5, true, false), 77);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(codec->encode_cdr(in, bytes).ok());
  auto ts = codec->make_type_support(nullptr);
  auto sample = codec->new_sample();
  ASSERT_TRUE(codec->encode(in, sample.get()).ok());
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      ts->getSerializedSizeProvider(sample.get())());
  ASSERT_TRUE(ts->serialize(sample.get(), &payload));
  EXPECT_EQ(bytes, std::vector<uint8_t>(payload.data, payload.data + payload.length));
  std::vector<uint8_t> again;
  ASSERT_TRUE(codec->sample_to_cdr(sample.get(), again).ok());
  EXPECT_EQ(again, bytes);
  Packet out;
  ASSERT_TRUE(codec->decode_cdr(bytes.data(), bytes.size(), &out).ok());
  expect_same(out.get<PointCloud>(), in.get<PointCloud>());
  EXPECT_EQ(out.timestamp_ns, 77);
  for (size_t cut = 0; cut < bytes.size(); cut += 5)
    EXPECT_FALSE(codec->decode_cdr(bytes.data(), cut, &out).ok()) << cut;
}

TEST(DdsCodecs, EncodeRejectsWrongPacketsAndInconsistentValues) {
  auto codec = make_codec_for_port_type("PointCloud");
  auto sample = codec->new_sample();
  EXPECT_FALSE(codec->encode(make_packet<Record>(Record{}, 0), sample.get()).ok());
  auto icodec = make_codec_for_port_type("Image");
  auto isample = icodec->new_sample();
  Image img(4, 4, PixelFormat::kRgb8);
  img.data.resize(3);
  EXPECT_FALSE(icodec->encode(make_packet<Image>(img, 0), isample.get()).ok());
  EXPECT_EQ(make_codec_for_port_type("Dataset"), nullptr);
  EXPECT_EQ(make_codec_for_dds_type("sensor_msgs::msg::dds_::PointCloud2_")->port_type(),
            "PointCloud");
}

/// Garbage CDR (truncated, a boolean byte of 7, huge sequence lengths) never throws and is counted.
TEST(DdsCodecs, MalformedCdrIsCountedNotThrown) {
  auto codec = make_codec_for_port_type("PointCloud");
  auto counter = std::make_shared<std::atomic<uint64_t>>(0);
  auto ts = codec->make_type_support(counter);
  auto sample = codec->new_sample();
  ASSERT_TRUE(
      codec->encode(make_packet<PointCloud>(sample_cloud(3, false, false), 0), sample.get()).ok());
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      ts->getSerializedSizeProvider(sample.get())());
  ASSERT_TRUE(ts->serialize(sample.get(), &payload));
  // Truncations at every length.
  for (uint32_t len = 0; len < payload.length; len += 3) {
    eprosima::fastrtps::rtps::SerializedPayload_t cut(payload.length);
    std::memcpy(cut.data, payload.data, len);
    cut.length = len;
    auto out = codec->new_sample();
    EXPECT_NO_THROW(ts->deserialize(&cut, out.get()));
  }
  // is_bigendian is the boolean after the fields: set every byte to 7 in turn.
  const uint64_t before = counter->load();
  for (uint32_t i = 4; i < payload.length; ++i) {
    eprosima::fastrtps::rtps::SerializedPayload_t bad(payload.length);
    std::memcpy(bad.data, payload.data, payload.length);
    bad.length = payload.length;
    bad.data[i] = 7;
    auto out = codec->new_sample();
    EXPECT_NO_THROW(ts->deserialize(&bad, out.get()));
  }
  EXPECT_GT(counter->load(), before);
}

// The placement wires an edge between processes to the receiver's output named by the edge's
// type: the receiver has one output per codec port type, of that type (typed handles, declared
// in the node), and no other.
TEST(DdsEdgeNodes, TheReceiverHasAnOutputPerCodecType) {
  const NodeTypeInfo* info = NodeRegistry::instance().find(kEdgeReceiveType);
  ASSERT_NE(info, nullptr);
  std::vector<std::string> names, types;
  for (const auto& o : info->decl.outputs()) {
    names.push_back(o.name);
    types.push_back(o.type);
  }
  EXPECT_EQ(names, codec_port_types());
  EXPECT_EQ(types, codec_port_types());
}

}  // namespace
}  // namespace affordflow::dds

// Hostile samples (tests/data/hostile/cdr/TYPE.case.cdr, TYPE the port type): each decodes to an
// error, never a crash, within a second and 100 MB (a length prefix of 4 G or a count of 10^9
// elements must not be allocated).
TEST(HostileFiles, CdrSamplesAreClearErrors) {
  affordflow::testing::check_hostile_inputs(
      "cdr",
      [](const std::string& path) -> std::string {
        const std::string name = std::filesystem::path(path).filename().string();
        auto codec = affordflow::dds::make_codec_for_port_type(name.substr(0, name.find('.')));
        if (!codec) {
          ADD_FAILURE() << "no codec for the port type of " << name;
          return "no codec";
        }
        const std::string bytes = affordflow::testing::file_bytes(path);
        affordflow::Packet packet;
        const auto status = codec->decode_cdr(reinterpret_cast<const uint8_t*>(bytes.data()),
                                              bytes.size(), &packet);
        return status.ok() ? std::string() : status.message();
      },
      false);
}
