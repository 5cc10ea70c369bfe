// The one message layer: engine port values <-> ROS 2 messages in CDR, shared by the DDS
// endpoints (samples handed to Fast DDS) and MCAP recording and replay (CDR bytes with the 4-byte
// encapsulation header, exactly what a DDS writer sends).
//
//   port type      ROS 2 type                            DDS type
//   PointCloud     sensor_msgs/msg/PointCloud2           sensor_msgs::msg::dds_::PointCloud2_
//   Image          sensor_msgs/msg/Image                 sensor_msgs::msg::dds_::Image_
//   Record         affordflow_msgs/msg/Record            affordflow_msgs::msg::dds_::Record_
//   FeatureVector  affordflow_msgs/msg/FeatureVector     affordflow_msgs::msg::dds_::FeatureVector_
//   CameraView     affordflow_msgs/msg/CameraView        affordflow_msgs::msg::dds_::CameraView_
//   CameraInfo     sensor_msgs/msg/CameraInfo            sensor_msgs::msg::dds_::CameraInfo_
//
// The packet timestamp travels as header.stamp. Decoding never trusts the bytes: a bad message
// is an error Status, never a crash. This header exposes neither Fast DDS nor the generated
// message types (conversions.h has the typed functions).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "affordflow/engine/packet.h"
#include "affordflow/engine/status.h"

namespace eprosima::fastdds::dds {
class TypeSupport;
}

namespace affordflow::dds {

/// Counts samples whose CDR could not be deserialised (shared by every reader of one type on
/// one participant).
using FailureCounter = std::shared_ptr<std::atomic<uint64_t>>;

class TopicCodec {
 public:
  TopicCodec(std::string port_type, std::string ros_type, std::string dds_type);
  virtual ~TopicCodec();
  TopicCodec(const TopicCodec&) = delete;
  TopicCodec& operator=(const TopicCodec&) = delete;

  const std::string& port_type() const { return port_type_; }  ///< e.g. "PointCloud"
  const std::string& ros_type() const { return ros_type_; }  ///< e.g. "sensor_msgs/msg/PointCloud2"
  const std::string& dds_type() const {
    return dds_type_;
  }  ///< "sensor_msgs::msg::dds_::PointCloud2_"

  // --- samples, for DDS endpoints ---
  /// A fresh type support whose deserialize() never throws: a malformed sample increments
  /// `failures` and is dropped by Fast DDS.
  virtual eprosima::fastdds::dds::TypeSupport make_type_support(FailureCounter failures) const = 0;
  /// A default-constructed message of the generated type.
  virtual std::shared_ptr<void> new_sample() const = 0;
  /// Fills `sample` from a packet of port_type(); an error when the packet holds another type.
  virtual Status encode(const Packet& packet, void* sample) const = 0;
  /// Builds a packet (data, type, timestamp) from a received sample.
  virtual Status decode(const void* sample, Packet* packet) = 0;
  /// A readable summary of a sample (for `affordflow topics echo`): large arrays shortened to
  /// their first `max_items` elements.
  virtual nlohmann::json describe(const void* sample, size_t max_items) const = 0;

  // --- CDR bytes, for files ---
  /// Serialises a packet of port_type() (encapsulation header included).
  Status encode_cdr(const Packet& packet, std::vector<uint8_t>& cdr);
  /// Serialises a sample taken from a reader, unchanged.
  Status sample_to_cdr(const void* sample, std::vector<uint8_t>& cdr);
  /// Deserialises a message with the same checks as a DDS reader.
  Status decode_cdr(const uint8_t* cdr, size_t size, Packet* packet);

 private:
  struct Cdr;
  Cdr& cdr();
  std::string port_type_, ros_type_, dds_type_;
  std::unique_ptr<Cdr> cdr_;  // type support and a sample, made on first use
};

/// nullptr when no codec serves the type.
std::unique_ptr<TopicCodec> make_codec_for_port_type(const std::string& port_type);
std::unique_ptr<TopicCodec> make_codec_for_dds_type(const std::string& dds_type);
std::unique_ptr<TopicCodec> make_codec_for_ros_type(const std::string& ros_type);
/// Engine port types with a codec, sorted.
std::vector<std::string> codec_port_types();

}  // namespace affordflow::dds
