// MarkerArray: shapes for a viewer to draw (the port type "MarkerArray"; on DDS and in MCAP it is
// ROS 2's visualization_msgs/MarkerArray, which RViz and Foxglove show), e.g. the table-cleaning
// scene as the behaviour runs.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace affordflow {

/// One shape, as visualization_msgs/Marker has it (the fields a viewer needs; the texture and
/// mesh fields travel empty).
struct Marker {
  /// visualization_msgs/Marker's type constants used here.
  enum Type : int32_t {
    kArrow = 0,
    kCube = 1,
    kSphere = 2,
    kCylinder = 3,
    kLineStrip = 4,
    kLineList = 5,
    kText = 9
  };
  /// ... and its action constants.
  enum Action : int32_t { kAdd = 0, kDelete = 2, kDeleteAll = 3 };

  std::string ns;  ///< namespace: ns and id name the marker, so a later one replaces it
  int32_t id = 0;
  int32_t type = kCube;
  int32_t action = kAdd;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< metres, in the array's frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< metres (text: scale.z is the height)
  Eigen::Vector4f color = Eigen::Vector4f::Ones();  ///< r, g, b, a in [0, 1]
  int64_t lifetime_ns = 0;                          ///< 0 = until replaced or deleted
  bool frame_locked = false;
  std::vector<Eigen::Vector3d> points;  ///< line strips and lists
  std::string text;                     ///< text markers
};

struct MarkerArray {
  std::string frame = "robot";  ///< every marker's header frame
  std::vector<Marker> markers;
};

}  // namespace affordflow
