// Closest-blob segmentation of a depth image and back-projection of the blob into the hand
// frame (the thesis's dispBlobber + seg2cloud, thesis 4.3, its first two steps).
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"

namespace affordflow {

struct SegmentParams {
  double min_depth_m = 0.10;        ///< nearer measurements are ignored (sensor minimum)
  double max_depth_m = 2.0;         ///< further measurements are ignored
  double near_range_m = 0.20;       ///< keep depths within this of the closest depth
  double closest_quantile = 0.002;  ///< closest depth = this quantile (robust to speckles)
  double depth_jump_m = 0.02;       ///< neighbours differing more than this are not connected
  int morph_radius_px = 1;          ///< opening then closing with a (2r+1) square; 0 = none
  int min_pixels = 200;             ///< a smaller largest blob is "no object"
};

struct SegmentResult {
  Image mask;            ///< kGray8, 255 = blob (same size as the depth); empty on error
  size_t pixels = 0;     ///< blob pixels with a valid depth
  double closest_m = 0;  ///< the closest depth used for the threshold
  std::string error;     ///< "" on success, else what is wrong with the input
};

/// Segments the closest blob of a depth image (kDepth32F metres or kDepth16Mm; 0, NaN and inf
/// are "no measurement"): threshold the near range, cut depth discontinuities, open/close,
/// keep the largest 8-connected component.
SegmentResult segment_closest_blob(const Image& depth, const SegmentParams& params);

/// Back-projects the mask pixels with valid depth through the pinhole intrinsics and maps them
/// with T_hand_camera into the hand frame (frame "hand"). Mask empty = all pixels.
PointCloud seg2cloud(const Image& depth, const Image& mask, const CameraIntrinsics& intrinsics,
                     const Eigen::Isometry3d& T_hand_camera);

}  // namespace affordflow
