// Engine port values <-> CDR messages of the ros2 profile, for recording and replay.
//
//   PointCloud    sensor_msgs/msg/PointCloud2         (the DDS area's codec)
//   Image         sensor_msgs/msg/Image               (the DDS area's codec)
//   Record        affordflow_msgs/msg/Record          (the DDS area's codec)
//   FeatureVector affordflow_msgs/msg/FeatureVector   (the DDS area's codec)
//   CameraView    affordflow_msgs/msg/CameraView      (depth, label, colour, intrinsics, poses)
//
// The bytes are CDR with the 4-byte encapsulation header, exactly what a DDS writer sends; the
// packet timestamp travels as header.stamp, so a decoded packet has the recorded timestamp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/packet.h"
#include "affordflow/engine/status.h"

namespace affordflow::mcap_nodes {

class PortCodec {
 public:
  virtual ~PortCodec() = default;
  virtual const std::string& port_type() const = 0;  ///< e.g. "PointCloud"
  virtual const std::string& ros_type() const = 0;   ///< e.g. "sensor_msgs/msg/PointCloud2"
  /// Serialises a packet of port_type() (CDR, encapsulation header included).
  virtual Status encode(const Packet& packet, std::vector<uint8_t>& cdr) = 0;
  /// Deserialises a message; never trusts the bytes (bad CDR is an error, not a crash).
  virtual Status decode(const uint8_t* cdr, size_t size, Packet* packet) = 0;
};

/// nullptr when no codec serves the port type / ROS type.
std::unique_ptr<PortCodec> make_port_codec(const std::string& port_type);
std::unique_ptr<PortCodec> make_port_codec_for_ros_type(const std::string& ros_type);
/// Port types with a codec, sorted.
std::vector<std::string> port_codec_types();

}  // namespace affordflow::mcap_nodes
