#include "affordflow/dds/codecs.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

#include "affordflow/dds/conversions.h"
#include "affordflow/dds/type_support.h"
#include "affordflow/types/camera_view.h"
#include "affordflow_msgsPubSubTypes.h"
#include "sensor_msgsPubSubTypes.h"
#include "visualization_msgsPubSubTypes.h"

namespace affordflow::dds {

namespace rv = affordflow_msgs::msg::RecordValue_Constants;

// --- type-erased codecs -------------------------------------------------------------------

namespace {

/// A bounds pre-check of CDR payloads. fastcdr resizes a sequence of structs or strings to the
/// length the payload claims before it reads the elements, so a corrupt length of 0x7fffffff
/// would allocate and construct billions of elements. Every element takes at least one byte, so a
/// sequence longer than the bytes left is malformed: the scan rejects it before fastcdr runs.
class CdrScan {
 public:
  CdrScan(const uint8_t* data, uint32_t length) {
    if (length < 4 || data[0] != 0 || data[1] > 1) return;  // CDR_BE / CDR_LE encapsulation only
    little_ = data[1] == 1;
    base_ = data + 4;
    size_ = length - 4;
    ok_ = true;
  }
  bool ok() const { return ok_; }
  bool skip(uint64_t bytes, size_t alignment) {
    if (!ok_) return false;
    pos_ = (pos_ + alignment - 1) / alignment * alignment;
    if (pos_ > size_ || bytes > size_ - pos_) return ok_ = false;
    pos_ += bytes;
    return true;
  }
  bool u32(uint32_t* v) {
    if (!skip(4, 4)) return false;
    uint8_t b[4];
    std::memcpy(b, base_ + pos_ - 4, 4);
    if (!little_) std::reverse(b, b + 4);
    std::memcpy(v, b, 4);
    return true;
  }
  bool string() {
    uint32_t n = 0;
    return u32(&n) && skip(n, 1);
  }
  /// A sequence length no larger than the bytes left.
  bool count(uint32_t* n) {
    if (!u32(n)) return false;
    if (*n > size_ - pos_) return ok_ = false;
    return true;
  }

 private:
  const uint8_t* base_ = nullptr;
  uint64_t size_ = 0, pos_ = 0;
  bool little_ = true, ok_ = false;
};

bool scan_header(CdrScan& s) {
  return s.skip(4, 4) && s.skip(4, 4) && s.string();
}

bool scan_point_cloud2(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.skip(8, 4) || !s.count(&n)) return false;
  for (uint32_t i = 0; i < n; ++i)
    if (!s.string() || !s.skip(4, 4) || !s.skip(1, 1) || !s.skip(4, 4)) return false;
  return s.skip(1, 1) && s.skip(8, 4) && s.count(&n);
}

bool scan_image(CdrScan& s) {
  return scan_header(s);
}

bool scan_camera_info(CdrScan& s) {
  uint32_t n = 0;
  return scan_header(s) && s.skip(8, 4) && s.string() && s.count(&n) &&
         s.skip(uint64_t{n} * 8, 8) && s.skip(72 + 72 + 96, 8) && s.skip(8 + 16, 4) && s.skip(1, 1);
}

bool scan_record(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.count(&n)) return false;
  for (uint32_t i = 0; i < n; ++i)
    if (!s.string()) return false;
  return s.count(&n);
}

bool scan_feature_vector(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.string() || !s.count(&n) || !s.skip(uint64_t{n} * 4, 4)) return false;
  return s.count(&n);
}

bool scan_camera_view(CdrScan& s) {
  return scan_header(s);
}

/// Every marker's sequences and strings, so no count outgrows the payload.
bool scan_marker_array(CdrScan& s) {
  uint32_t n = 0;
  if (!s.count(&n)) return false;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t k = 0;
    // header, ns, id type action, pose (7 doubles), scale (3), color (4 floats), lifetime,
    // frame_locked, points, colors, texture_resource, texture (header, format, data),
    // uv_coordinates, text, mesh_resource, mesh_file (filename, data), embedded materials.
    if (!scan_header(s) || !s.string() || !s.skip(12, 4) || !s.skip(80, 8) || !s.skip(16, 4) ||
        !s.skip(8, 4) || !s.skip(1, 1) || !s.count(&k) || !s.skip(uint64_t{k} * 24, 8) ||
        !s.count(&k) || !s.skip(uint64_t{k} * 16, 4) || !s.string() || !scan_header(s) ||
        !s.string() || !s.count(&k) || !s.skip(k, 1) || !s.count(&k) ||
        !s.skip(uint64_t{k} * 8, 4) || !s.string() || !s.string() || !s.string() || !s.count(&k) ||
        !s.skip(k, 1) || !s.skip(1, 1))
      return false;
  }
  return true;
}

/// The scan as a payload precheck of GuardedPubSubType.
template <bool (*Scan)(CdrScan&)>
bool precheck(const uint8_t* data, uint32_t length) {
  CdrScan scan(data, length);
  return scan.ok() && Scan(scan);
}

nlohmann::json stamp_json(const builtin_interfaces::msg::Time& t) {
  return {{"sec", t.sec()}, {"nanosec", t.nanosec()}};
}

template <class T, class Msg, class PubSub, bool (*Scan)(CdrScan&)>
class TypedCodec : public TopicCodec {
 public:
  using TopicCodec::TopicCodec;
  eprosima::fastdds::dds::TypeSupport make_type_support(FailureCounter failures) const override {
    return eprosima::fastdds::dds::TypeSupport(
        new GuardedPubSubType<PubSub, precheck<Scan>>(std::move(failures)));
  }
  std::shared_ptr<void> new_sample() const override { return std::make_shared<Msg>(); }
  Status encode(const Packet& packet, void* sample) const override {
    if (!packet.holds<T>() || packet.empty())
      return Status::Error("packet does not hold a " + port_type());
    const T& value = packet.get<T>();
    if constexpr (std::is_same_v<T, Image>) {
      if (value.data.size() != static_cast<size_t>(std::max(value.height, 0)) * value.stride())
        return Status::Error("image of " + std::to_string(value.width) + "x" +
                             std::to_string(value.height) + " holds " +
                             std::to_string(value.data.size()) + " bytes");
    }
    if constexpr (std::is_same_v<T, Record>) {
      const size_t columns = value.columns ? value.columns->size() : 0;
      if (columns != value.values.size())
        return Status::Error("record has " + std::to_string(columns) + " columns but " +
                             std::to_string(value.values.size()) + " values");
    }
    to_msg(value, packet.timestamp_ns, *static_cast<Msg*>(sample));
    return Status::Ok();
  }
  Status decode(const void* sample, Packet* packet) override {
    auto value = std::make_shared<T>();
    int64_t stamp = 0;
    Status s = from_msg(*static_cast<const Msg*>(sample), *value, &stamp);
    if (!s.ok()) return s;
    if constexpr (std::is_same_v<T, Record>) {
      // Rows of one stream share their column list (sinks rely on it being one table).
      if (last_columns_ && *last_columns_ == *value->columns) value->columns = last_columns_;
      last_columns_ = value->columns;
    }
    *packet = make_packet<T>(std::shared_ptr<const T>(std::move(value)), stamp);
    return Status::Ok();
  }
  nlohmann::json describe(const void* sample, size_t max_items) const override;

 private:
  std::shared_ptr<const std::vector<std::string>> last_columns_;
};

template <>
nlohmann::json
TypedCodec<PointCloud, sensor_msgs::msg::PointCloud2, sensor_msgs::msg::PointCloud2PubSubType,
           scan_point_cloud2>::describe(const void* sample, size_t max_items) const {
  const auto& m = *static_cast<const sensor_msgs::msg::PointCloud2*>(sample);
  nlohmann::json j = {{"type", dds_type()},
                      {"stamp", stamp_json(m.header().stamp())},
                      {"frame", m.header().frame_id()},
                      {"height", m.height()},
                      {"width", m.width()},
                      {"point_step", m.point_step()},
                      {"bytes", m.data().size()},
                      {"is_dense", m.is_dense()}};
  nlohmann::json fields = nlohmann::json::array();
  for (const auto& f : m.fields())
    fields.push_back({{"name", f.name()},
                      {"offset", f.offset()},
                      {"datatype", f.datatype()},
                      {"count", f.count()}});
  j["fields"] = fields;
  PointCloud cloud;
  Status s = from_msg(m, cloud, nullptr);
  if (!s.ok()) {
    j["error"] = s.message();
    return j;
  }
  nlohmann::json points = nlohmann::json::array();
  for (size_t i = 0; i < std::min(max_items, cloud.size()); ++i)
    points.push_back({cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z()});
  j["first_points"] = points;
  return j;
}

template <>
nlohmann::json TypedCodec<Image, sensor_msgs::msg::Image, sensor_msgs::msg::ImagePubSubType,
                          scan_image>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const sensor_msgs::msg::Image*>(sample);
  return {{"type", dds_type()},
          {"stamp", stamp_json(m.header().stamp())},
          {"frame", m.header().frame_id()},
          {"width", m.width()},
          {"height", m.height()},
          {"encoding", m.encoding()},
          {"step", m.step()},
          {"bytes", m.data().size()}};
}

template <>
nlohmann::json
TypedCodec<CameraInfo, sensor_msgs::msg::CameraInfo, sensor_msgs::msg::CameraInfoPubSubType,
           scan_camera_info>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const sensor_msgs::msg::CameraInfo*>(sample);
  return {{"type", dds_type()},
          {"stamp", stamp_json(m.header().stamp())},
          {"frame", m.header().frame_id()},
          {"width", m.width()},
          {"height", m.height()},
          {"distortion_model", m.distortion_model()},
          {"d", m.d()},
          {"k", m.k()},
          {"p", m.p()}};
}

template <>
nlohmann::json
TypedCodec<Record, affordflow_msgs::msg::Record, affordflow_msgs::msg::RecordPubSubType,
           scan_record>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const affordflow_msgs::msg::Record*>(sample);
  nlohmann::json values = nlohmann::json::object();
  for (size_t i = 0; i < m.values().size(); ++i) {
    const std::string name = i < m.columns().size() ? m.columns()[i] : "#" + std::to_string(i);
    const auto& v = m.values()[i];
    if (v.kind() == rv::REAL)
      values[name] = v.real();
    else if (v.kind() == rv::INTEGER)
      values[name] = v.integer();
    else
      values[name] = v.text();
  }
  return {{"type", dds_type()}, {"stamp", stamp_json(m.header().stamp())}, {"values", values}};
}

template <>
nlohmann::json TypedCodec<FeatureVector, affordflow_msgs::msg::FeatureVector,
                          affordflow_msgs::msg::FeatureVectorPubSubType,
                          scan_feature_vector>::describe(const void* sample,
                                                         size_t max_items) const {
  const auto& m = *static_cast<const affordflow_msgs::msg::FeatureVector*>(sample);
  std::vector<float> first(
      m.values().begin(),
      m.values().begin() + static_cast<std::ptrdiff_t>(std::min(max_items, m.values().size())));
  return {{"type", dds_type()},
          {"stamp", stamp_json(m.header().stamp())},
          {"descriptor", m.descriptor()},
          {"size", m.values().size()},
          {"first_values", first}};
}

template <>
nlohmann::json
TypedCodec<CameraView, affordflow_msgs::msg::CameraView, affordflow_msgs::msg::CameraViewPubSubType,
           scan_camera_view>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const affordflow_msgs::msg::CameraView*>(sample);
  const auto image = [](const sensor_msgs::msg::Image& i) {
    return nlohmann::json{{"width", i.width()},
                          {"height", i.height()},
                          {"encoding", i.encoding()},
                          {"bytes", i.data().size()}};
  };
  return {{"type", dds_type()},
          {"stamp", stamp_json(m.header().stamp())},
          {"width", m.width()},
          {"height", m.height()},
          {"fx", m.fx()},
          {"fy", m.fy()},
          {"cx", m.cx()},
          {"cy", m.cy()},
          {"depth", image(m.depth())},
          {"label", image(m.label())},
          {"color", image(m.color())}};
}

template <>
nlohmann::json TypedCodec<MarkerArray, visualization_msgs::msg::MarkerArray,
                          visualization_msgs::msg::MarkerArrayPubSubType,
                          scan_marker_array>::describe(const void* sample, size_t max_items) const {
  const auto& m = *static_cast<const visualization_msgs::msg::MarkerArray*>(sample);
  nlohmann::json first = nlohmann::json::array();
  for (size_t i = 0; i < std::min(max_items, m.markers().size()); ++i) {
    const auto& k = m.markers()[i];
    first.push_back(
        {{"ns", k.ns()},
         {"id", k.id()},
         {"type", k.type()},
         {"action", k.action()},
         {"position",
          {k.pose().position().x(), k.pose().position().y(), k.pose().position().z()}}});
  }
  nlohmann::json j = {{"type", dds_type()}, {"markers", m.markers().size()}, {"first", first}};
  if (!m.markers().empty()) {
    j["stamp"] = stamp_json(m.markers()[0].header().stamp());
    j["frame"] = m.markers()[0].header().frame_id();
  }
  return j;
}

using CloudCodec = TypedCodec<PointCloud, sensor_msgs::msg::PointCloud2,
                              sensor_msgs::msg::PointCloud2PubSubType, scan_point_cloud2>;
using ImageCodec =
    TypedCodec<Image, sensor_msgs::msg::Image, sensor_msgs::msg::ImagePubSubType, scan_image>;
using RecordCodec = TypedCodec<Record, affordflow_msgs::msg::Record,
                               affordflow_msgs::msg::RecordPubSubType, scan_record>;
using FeatureCodec = TypedCodec<FeatureVector, affordflow_msgs::msg::FeatureVector,
                                affordflow_msgs::msg::FeatureVectorPubSubType, scan_feature_vector>;

using ViewCodec = TypedCodec<CameraView, affordflow_msgs::msg::CameraView,
                             affordflow_msgs::msg::CameraViewPubSubType, scan_camera_view>;
using InfoCodec = TypedCodec<CameraInfo, sensor_msgs::msg::CameraInfo,
                             sensor_msgs::msg::CameraInfoPubSubType, scan_camera_info>;
using MarkerCodec = TypedCodec<MarkerArray, visualization_msgs::msg::MarkerArray,
                               visualization_msgs::msg::MarkerArrayPubSubType, scan_marker_array>;

struct CodecEntry {
  const char* port_type;
  const char* ros_type;
  const char* dds_type;
  std::unique_ptr<TopicCodec> (*make)(const CodecEntry&);
};

template <class Codec>
std::unique_ptr<TopicCodec> make(const CodecEntry& e) {
  return std::make_unique<Codec>(e.port_type, e.ros_type, e.dds_type);
}

const std::vector<CodecEntry>& codec_table() {
  static const std::vector<CodecEntry> table = {
      {"CameraInfo", "sensor_msgs/msg/CameraInfo", "sensor_msgs::msg::dds_::CameraInfo_",
       make<InfoCodec>},
      {"CameraView", "affordflow_msgs/msg/CameraView", "affordflow_msgs::msg::dds_::CameraView_",
       make<ViewCodec>},
      {"FeatureVector", "affordflow_msgs/msg/FeatureVector",
       "affordflow_msgs::msg::dds_::FeatureVector_", make<FeatureCodec>},
      {"Image", "sensor_msgs/msg/Image", "sensor_msgs::msg::dds_::Image_", make<ImageCodec>},
      {"MarkerArray", "visualization_msgs/msg/MarkerArray",
       "visualization_msgs::msg::dds_::MarkerArray_", make<MarkerCodec>},
      {"PointCloud", "sensor_msgs/msg/PointCloud2", "sensor_msgs::msg::dds_::PointCloud2_",
       make<CloudCodec>},
      {"Record", "affordflow_msgs/msg/Record", "affordflow_msgs::msg::dds_::Record_",
       make<RecordCodec>},
  };
  return table;
}

bool serialize(eprosima::fastdds::dds::TypeSupport& ts, void* sample, std::vector<uint8_t>& out) {
  const uint32_t bound = ts->getSerializedSizeProvider(sample)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(bound);
  if (!ts.serialize(sample, &payload)) return false;
  out.assign(payload.data, payload.data + payload.length);
  return true;
}

}  // namespace

std::unique_ptr<TopicCodec> make_codec_for_port_type(const std::string& port_type) {
  for (const auto& e : codec_table())
    if (port_type == e.port_type) return e.make(e);
  return nullptr;
}

std::unique_ptr<TopicCodec> make_codec_for_dds_type(const std::string& dds_type) {
  for (const auto& e : codec_table())
    if (dds_type == e.dds_type) return e.make(e);
  return nullptr;
}

std::unique_ptr<TopicCodec> make_codec_for_ros_type(const std::string& ros_type) {
  for (const auto& e : codec_table())
    if (ros_type == e.ros_type) return e.make(e);
  return nullptr;
}

std::vector<std::string> codec_port_types() {
  std::vector<std::string> names;
  for (const auto& e : codec_table()) names.emplace_back(e.port_type);
  return names;
}

// --- CDR bytes ----------------------------------------------------------------------------

struct TopicCodec::Cdr {
  eprosima::fastdds::dds::TypeSupport type;
  std::shared_ptr<void> sample;
};

TopicCodec::TopicCodec(std::string port_type, std::string ros_type, std::string dds_type)
    : port_type_(std::move(port_type)),
      ros_type_(std::move(ros_type)),
      dds_type_(std::move(dds_type)) {}

TopicCodec::~TopicCodec() = default;

TopicCodec::Cdr& TopicCodec::cdr() {
  if (!cdr_) cdr_.reset(new Cdr{make_type_support(nullptr), new_sample()});
  return *cdr_;
}

Status TopicCodec::encode_cdr(const Packet& packet, std::vector<uint8_t>& cdr_bytes) {
  Cdr& c = cdr();
  Status s = encode(packet, c.sample.get());
  if (!s.ok()) return s;
  return sample_to_cdr(c.sample.get(), cdr_bytes);
}

Status TopicCodec::sample_to_cdr(const void* sample, std::vector<uint8_t>& cdr_bytes) {
  // Fast DDS's serialize() takes a non-const sample and does not modify it.
  if (!serialize(cdr().type, const_cast<void*>(sample), cdr_bytes))
    return Status::Error("CDR serialisation of a " + ros_type_ + " failed");
  return Status::Ok();
}

Status TopicCodec::decode_cdr(const uint8_t* data, size_t size, Packet* packet) {
  Cdr& c = cdr();
  if (size > UINT32_MAX)
    return Status::Error(ros_type_ + " message of " + std::to_string(size) + " bytes");
  eprosima::fastrtps::rtps::SerializedPayload_t payload;  // borrows the bytes
  payload.data = const_cast<uint8_t*>(data);
  payload.length = static_cast<uint32_t>(size);
  payload.max_size = static_cast<uint32_t>(size);
  const bool ok = c.type.deserialize(&payload, c.sample.get());
  payload.data = nullptr;  // not ours to free
  if (!ok)
    return Status::Error("malformed CDR for " + ros_type_ + " (" + std::to_string(size) +
                         " bytes)");
  return decode(c.sample.get(), packet);
}

}  // namespace affordflow::dds
