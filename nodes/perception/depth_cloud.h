// Depth image + camera calibration -> point cloud in the camera frame, as depth_image_proc's
// point_cloud_xyz does for ROS: every pixel with a valid depth gives the point where its viewing
// ray meets that depth (z along the optical axis).
//
// Rays: pixel centre (u, v) (column, row) of the image as it came from the camera is undistorted
// with the calibration's K and D (plumb_bob, rational_polynomial, equidistant; OpenCV's
// undistortPoints / fisheye::undistortPoints) into normalised coordinates (x/z, y/z) of the
// camera frame; an image that was already rectified (image_proc's image_rect) is projected with
// P instead and D is not applied (`rectified`). A point is (x/z * d, y/z * d, d) for depth d in
// metres: 16UC1 holds millimetres, 32FC1 metres. Invalid pixels (0, NaN, inf, outside
// [min_range, max_range]) are dropped and counted. Camera frame: x right, y down, z forward.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "affordflow/types/camera_info.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"

namespace affordflow {

/// "" when the calibration can project an image (size, finite K with fx, fy > 0, D of the
/// model's length, or P with fx', fy' > 0 when `rectified`), else what is wrong.
std::string check_camera_info(const CameraInfo& info, bool rectified);

/// The normalised viewing ray (x/z, y/z) of every pixel, row-major: the costly part, made once
/// per calibration and reused for every image of it.
struct DepthRays {
  CameraInfo info;  ///< the calibration the rays are for
  bool rectified = false;
  std::vector<Eigen::Vector2f> xy;
};
/// Throws std::invalid_argument with check_camera_info's message.
DepthRays make_depth_rays(const CameraInfo& info, bool rectified);

struct DepthCloudOptions {
  float min_range = 0.0f;  ///< metres along z; depths below are invalid (0: none)
  float max_range = 0.0f;  ///< metres; depths above are invalid (0: none)
};

struct DepthCloudResult {
  PointCloud cloud;    ///< frame left empty: the caller names it
  size_t invalid = 0;  ///< pixels without a valid depth
  std::string error;   ///< "" on success
};
/// The cloud of a 16UC1 (mm) or 32FC1 (m) depth image of the rays' size.
DepthCloudResult depth_to_cloud(const Image& depth, const DepthRays& rays,
                                const DepthCloudOptions& options = {});

}  // namespace affordflow
