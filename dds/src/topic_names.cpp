#include "affordflow/dds/topic_names.h"

#include <cctype>

namespace affordflow::dds {

std::string check_ros_topic_name(const std::string& name) {
  if (name.empty()) return "the topic name is empty";
  if (name[0] != '/') return "'" + name + "' is not absolute: ROS 2 topic names start with '/'";
  if (name.size() == 1) return "'/' is not a topic name";
  if (name.back() == '/') return "'" + name + "' ends with '/'";
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/';
    if (!ok) return "'" + name + "' has '" + std::string(1, c) + "': use letters, digits, _ and /";
    if (c == '/' && i + 1 < name.size()) {
      if (name[i + 1] == '/') return "'" + name + "' has an empty part ('//')";
      if (std::isdigit(static_cast<unsigned char>(name[i + 1])) != 0)
        return "'" + name + "': a part starts with a digit";
    }
  }
  return "";
}

std::string to_dds_topic(const std::string& ros_name) {
  return "rt" + ros_name;
}

std::string to_ros_topic(const std::string& dds_name) {
  if (dds_name.rfind("rt/", 0) == 0) return dds_name.substr(2);
  return dds_name;
}

std::string dds_topic_from_user(const std::string& text) {
  if (text.rfind("rt/", 0) == 0) return text;
  if (!text.empty() && text[0] == '/') return to_dds_topic(text);
  return to_dds_topic("/" + text);
}

}  // namespace affordflow::dds
