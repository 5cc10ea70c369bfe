#include "port_codecs.h"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <Eigen/Geometry>
#include <array>

#include "affordflow/dds/codecs.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/types/camera_view.h"
#include "affordflow_msgsPubSubTypes.h"

namespace affordflow::mcap_nodes {

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

bool serialize(eprosima::fastdds::dds::TypeSupport& ts, void* sample, std::vector<uint8_t>& out) {
  const uint32_t bound = ts->getSerializedSizeProvider(sample)();
  SerializedPayload_t payload(bound);
  if (!ts.serialize(sample, &payload)) return false;
  out.assign(payload.data, payload.data + payload.length);
  return true;
}

bool deserialize(eprosima::fastdds::dds::TypeSupport& ts, const uint8_t* data, size_t size,
                 void* sample) {
  SerializedPayload_t payload;  // borrows the bytes: no copy, released before it goes
  payload.data = const_cast<uint8_t*>(data);
  payload.length = static_cast<uint32_t>(size);
  payload.max_size = static_cast<uint32_t>(size);
  bool ok = false;
  try {
    ok = ts.deserialize(&payload, sample);
  } catch (...) {
    ok = false;
  }
  payload.data = nullptr;
  return ok;
}

/// The four types the DDS area has codecs for.
class DdsPortCodec final : public PortCodec {
 public:
  explicit DdsPortCodec(std::unique_ptr<dds::TopicCodec> codec)
      : codec_(std::move(codec)),
        ros_type_(mcap::ros2::ros_type_from_dds(codec_->dds_type())),
        ts_(codec_->make_type_support(nullptr)),
        sample_(codec_->new_sample()) {}
  const std::string& port_type() const override { return codec_->port_type(); }
  const std::string& ros_type() const override { return ros_type_; }
  Status encode(const Packet& packet, std::vector<uint8_t>& cdr) override {
    Status s = codec_->encode(packet, sample_.get());
    if (!s.ok()) return s;
    if (!serialize(ts_, sample_.get(), cdr)) return Status::Error("CDR serialisation failed");
    return Status::Ok();
  }
  Status decode(const uint8_t* cdr, size_t size, Packet* packet) override {
    if (!deserialize(ts_, cdr, size, sample_.get()))
      return Status::Error("malformed CDR for " + ros_type_ + " (" + std::to_string(size) +
                           " bytes)");
    return codec_->decode(sample_.get(), packet);
  }

 private:
  std::unique_ptr<dds::TopicCodec> codec_;
  std::string ros_type_;
  eprosima::fastdds::dds::TypeSupport ts_;
  std::shared_ptr<void> sample_;
};

void to_transform(const Eigen::Isometry3d& T, geometry_msgs::msg::Transform& t) {
  t.translation().x(T.translation().x());
  t.translation().y(T.translation().y());
  t.translation().z(T.translation().z());
  const Eigen::Quaterniond q(T.rotation());
  t.rotation().x(q.x());
  t.rotation().y(q.y());
  t.rotation().z(q.z());
  t.rotation().w(q.w());
}

Eigen::Isometry3d from_transform(const geometry_msgs::msg::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q(t.rotation().w(), t.rotation().x(), t.rotation().y(), t.rotation().z());
  if (q.norm() > 0) q.normalize();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation().x(), t.translation().y(), t.translation().z());
  return T;
}

void to_matrix(const Eigen::Isometry3d& T, std::array<double, 12>& m) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(r * 4 + c)] = T.matrix()(r, c);
}

/// The exact matrix when the message has one (not all zero), else the Transform.
Eigen::Isometry3d from_matrix(const std::array<double, 12>& m,
                              const geometry_msgs::msg::Transform& t) {
  bool any = false;
  for (double v : m) any = any || v != 0.0;
  if (!any) return from_transform(t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[static_cast<size_t>(r * 4 + c)];
  return T;
}

/// CameraView <-> affordflow_msgs/msg/CameraView. Poses travel as Transform (for ROS tools) and
/// as exact 3x4 matrices (what the decoder uses).
class ViewCodec final : public PortCodec {
 public:
  ViewCodec() : ts_(new affordflow_msgs::msg::CameraViewPubSubType()) {}
  const std::string& port_type() const override { return port_type_; }
  const std::string& ros_type() const override { return ros_type_; }
  Status encode(const Packet& packet, std::vector<uint8_t>& cdr) override {
    if (!packet.holds<CameraView>() || packet.empty())
      return Status::Error("packet does not hold a CameraView");
    const CameraView& v = packet.get<CameraView>();
    dds::to_time(packet.timestamp_ns, msg_.header().stamp());
    msg_.header().frame_id("camera");
    dds::to_msg(v.depth, packet.timestamp_ns, msg_.depth());
    dds::to_msg(v.label, packet.timestamp_ns, msg_.label());
    dds::to_msg(v.color, packet.timestamp_ns, msg_.color());
    msg_.width(static_cast<uint32_t>(v.intrinsics.width));
    msg_.height(static_cast<uint32_t>(v.intrinsics.height));
    msg_.fx(v.intrinsics.fx);
    msg_.fy(v.intrinsics.fy);
    msg_.cx(v.intrinsics.cx);
    msg_.cy(v.intrinsics.cy);
    to_transform(v.T_robot_camera, msg_.robot_camera());
    to_transform(v.T_robot_hand, msg_.robot_hand());
    to_matrix(v.T_robot_camera, msg_.robot_camera_matrix());
    to_matrix(v.T_robot_hand, msg_.robot_hand_matrix());
    if (!serialize(ts_, &msg_, cdr)) return Status::Error("CDR serialisation failed");
    return Status::Ok();
  }
  Status decode(const uint8_t* cdr, size_t size, Packet* packet) override {
    if (!deserialize(ts_, cdr, size, &msg_))
      return Status::Error("malformed CDR for " + ros_type_ + " (" + std::to_string(size) +
                           " bytes)");
    auto v = std::make_shared<CameraView>();
    int64_t stamp = 0;
    for (auto [img, m] : {std::pair{&v->depth, &msg_.depth()}, std::pair{&v->label, &msg_.label()},
                          std::pair{&v->color, &msg_.color()}}) {
      if (m->width() == 0 && m->height() == 0) continue;
      Status s = dds::from_msg(*m, *img, nullptr);
      if (!s.ok()) return Status::Error("CameraView: " + s.message());
    }
    constexpr uint32_t kMaxSide = 1u << 16;
    if (msg_.width() > kMaxSide || msg_.height() > kMaxSide)
      return Status::Error("CameraView: intrinsics of " + std::to_string(msg_.width()) + "x" +
                           std::to_string(msg_.height()) + " pixels");
    v->intrinsics.width = static_cast<int>(msg_.width());
    v->intrinsics.height = static_cast<int>(msg_.height());
    v->intrinsics.fx = msg_.fx();
    v->intrinsics.fy = msg_.fy();
    v->intrinsics.cx = msg_.cx();
    v->intrinsics.cy = msg_.cy();
    v->T_robot_camera = from_matrix(msg_.robot_camera_matrix(), msg_.robot_camera());
    v->T_robot_hand = from_matrix(msg_.robot_hand_matrix(), msg_.robot_hand());
    stamp = dds::from_time(msg_.header().stamp());
    *packet = make_packet<CameraView>(std::shared_ptr<const CameraView>(std::move(v)), stamp);
    return Status::Ok();
  }

 private:
  std::string port_type_ = "CameraView";
  std::string ros_type_ = "affordflow_msgs/msg/CameraView";
  eprosima::fastdds::dds::TypeSupport ts_;
  affordflow_msgs::msg::CameraView msg_;
};

}  // namespace

std::unique_ptr<PortCodec> make_port_codec(const std::string& port_type) {
  if (port_type == "CameraView") return std::make_unique<ViewCodec>();
  auto c = dds::make_codec_for_port_type(port_type);
  if (!c) return nullptr;
  return std::make_unique<DdsPortCodec>(std::move(c));
}

std::unique_ptr<PortCodec> make_port_codec_for_ros_type(const std::string& ros_type) {
  if (ros_type == "affordflow_msgs/msg/CameraView") return std::make_unique<ViewCodec>();
  auto c = dds::make_codec_for_dds_type(mcap::ros2::dds_type_from_ros(ros_type));
  if (!c) return nullptr;
  return std::make_unique<DdsPortCodec>(std::move(c));
}

std::vector<std::string> port_codec_types() {
  std::vector<std::string> v = dds::codec_port_types();
  v.push_back("CameraView");
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace affordflow::mcap_nodes
