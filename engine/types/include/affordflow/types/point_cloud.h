// PointCloud: points (metres) in a named frame, with optional per-point normals and colours.
// Plain data: no engine or PCL types, so algorithm libraries can use it directly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace affordflow {

struct PointCloud {
  std::string frame;                     ///< e.g. "hand", "camera", "world"; empty = unknown
  std::vector<Eigen::Vector3f> points;   ///< metres, in `frame`
  std::vector<Eigen::Vector3f> normals;  ///< empty, or one unit normal per point
  std::vector<uint32_t> rgb;             ///< empty, or one 0x00RRGGBB colour per point

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
  bool has_colors() const { return !rgb.empty() && rgb.size() == points.size(); }
  /// Field names as port contracts state them: "normals", "rgb".
  std::vector<std::string> fields() const {
    std::vector<std::string> f;
    if (has_normals()) f.push_back("normals");
    if (has_colors()) f.push_back("rgb");
    return f;
  }
};

}  // namespace affordflow
