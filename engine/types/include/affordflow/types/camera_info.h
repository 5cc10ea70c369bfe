// CameraInfo: a camera's calibration as ROS 2's sensor_msgs/CameraInfo carries it (the port type
// "CameraInfo"): image size, intrinsic matrix K, distortion model and coefficients D,
// rectification R and projection P, binning and region of interest. Plain data.
// Camera frame: x right, y down, z forward (optical axis), metres; pixels (u right, v down).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace affordflow {

struct CameraInfo {
  std::string frame;  ///< header.frame_id of the camera (e.g. "camera_depth_optical_frame")
  int width = 0;
  int height = 0;
  /// "plumb_bob" (D = k1 k2 p1 p2 k3), "rational_polynomial" (k1 k2 p1 p2 k3 k4 k5 k6),
  /// "equidistant" (fisheye: k1 k2 k3 k4), or "" / "none" (no distortion).
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{};  ///< row-major [fx 0 cx; 0 fy cy; 0 0 1], pixels
  std::array<double, 9> R{};  ///< rectification rotation (stereo); identity for a single camera
  std::array<double, 12>
      P{};  ///< projection of the rectified image [fx' 0 cx' Tx; 0 fy' cy' Ty; 0 0 1 0]
  uint32_t binning_x = 0;  ///< 0 and 1: none
  uint32_t binning_y = 0;
  uint32_t roi_x_offset = 0;  ///< region of interest (all zero: the full image)
  uint32_t roi_y_offset = 0;
  uint32_t roi_width = 0;
  uint32_t roi_height = 0;
  bool roi_do_rectify = false;

  bool operator==(const CameraInfo&) const = default;
};

}  // namespace affordflow
