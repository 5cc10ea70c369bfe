// The MCAP `ros2` profile (https://mcap.dev/spec/registry): schemas of encoding `ros2msg` named
// `pkg/msg/Type` whose text is the .msg definition followed by every dependency
// ("=====...\nMSG: pkg/Type\n..."), messages of encoding `cdr` (with the 4-byte encapsulation
// header, as DDS sends them), and channel metadata `offered_qos_profiles` (YAML, as
// `ros2 bag record` writes it). The definitions match schemas/*.idl field for field.
#pragma once

#include <string>
#include <vector>

namespace affordflow::mcap::ros2 {

inline constexpr const char* kProfile = "ros2";
inline constexpr const char* kSchemaEncoding = "ros2msg";
inline constexpr const char* kMessageEncoding = "cdr";
inline constexpr const char* kQosKey = "offered_qos_profiles";

/// "sensor_msgs/msg/PointCloud2" -> its full ros2msg schema text; "" for an unknown type.
std::string schema_text(const std::string& ros_type);
/// Every message type with a definition here, sorted.
std::vector<std::string> known_types();

/// A publisher's offered QoS (rmw enum values: reliability 1 reliable / 2 best effort;
/// durability 1 transient local / 2 volatile; history 1 keep last / 2 keep all).
struct Qos {
  int history = 1;
  int depth = 10;
  int reliability = 1;
  int durability = 2;
};
/// The YAML list of one profile, as rosbag2 writes `offered_qos_profiles`.
std::string offered_qos_yaml(const Qos& qos);

}  // namespace affordflow::mcap::ros2
