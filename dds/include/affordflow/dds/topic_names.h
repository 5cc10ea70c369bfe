// ROS 2 topic naming: graph files name topics as ROS 2 does ("/affordflow/tool_cloud"); on the
// wire the DDS topic is "rt/affordflow/tool_cloud" (the prefix rmw implementations use).
#pragma once

#include <string>

namespace affordflow::dds {

/// "" when `name` is a valid absolute ROS 2 topic name, else what is wrong with it.
std::string check_ros_topic_name(const std::string& name);
/// "/affordflow/tool_cloud" -> "rt/affordflow/tool_cloud". `name` must be valid.
std::string to_dds_topic(const std::string& ros_name);
/// "rt/affordflow/tool_cloud" -> "/affordflow/tool_cloud"; other DDS names are returned as they
/// are.
std::string to_ros_topic(const std::string& dds_name);
/// Accepts either form on the command line: "/x", "x" (taken as "/x") or "rt/x".
std::string dds_topic_from_user(const std::string& text);

}  // namespace affordflow::dds
