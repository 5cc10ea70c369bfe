// Engine values <-> the generated DDS message types (schemas/*.idl, fastddsgen), for code that
// handles the messages themselves. Graph endpoints, the CLI and recording use the type-erased
// codecs of codecs.h instead, which do not expose the generated types.
//
//   PointCloud    <-> sensor_msgs/PointCloud2 (x y z float32, + normal_x/y/z, + rgb when present)
//   Image         <-> sensor_msgs/Image (mono8, rgb8, 16UC1 depth mm, 32FC1 depth m, mono16 labels)
//   Record        <-> affordflow_msgs/Record (columns + typed values)
//   FeatureVector <-> affordflow_msgs/FeatureVector
//   CameraView    <-> affordflow_msgs/CameraView (depth, label, colour, intrinsics, poses)
//   CameraInfo    <-> sensor_msgs/CameraInfo (every field)
//   MarkerArray   <-> visualization_msgs/MarkerArray (every marker in the array's frame)
//
// The packet timestamp (ns) travels as header.stamp. Decoding never trusts the message: sizes,
// offsets and encodings are checked and a bad message gives an error Status, never a crash.
#pragma once

#include <cstdint>

#include "affordflow/engine/status.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "affordflow_msgs.h"
#include "builtin_interfaces.h"
#include "sensor_msgs.h"
#include "visualization_msgs.h"

namespace affordflow::dds {

void to_time(int64_t ns, builtin_interfaces::msg::Time& t);
int64_t from_time(const builtin_interfaces::msg::Time& t);

void to_msg(const PointCloud& cloud, int64_t stamp_ns, sensor_msgs::msg::PointCloud2& msg);
/// Accepts any layout with float32/float64 x, y, z (optional normal_x/y/z, rgb or rgba), either
/// byte order, organised or not; points with a non-finite coordinate are dropped.
Status from_msg(const sensor_msgs::msg::PointCloud2& msg, PointCloud& cloud, int64_t* stamp_ns);

void to_msg(const Image& image, int64_t stamp_ns, sensor_msgs::msg::Image& msg);
/// Also accepts bgr8 (converted to rgb8) and row padding (step > width * pixel size).
Status from_msg(const sensor_msgs::msg::Image& msg, Image& image, int64_t* stamp_ns);

void to_msg(const Record& record, int64_t stamp_ns, affordflow_msgs::msg::Record& msg);
Status from_msg(const affordflow_msgs::msg::Record& msg, Record& record, int64_t* stamp_ns);

void to_msg(const FeatureVector& fv, int64_t stamp_ns, affordflow_msgs::msg::FeatureVector& msg);
Status from_msg(const affordflow_msgs::msg::FeatureVector& msg, FeatureVector& fv,
                int64_t* stamp_ns);

/// Poses travel twice: as Transform (for ROS tools) and as exact 3x4 matrices, which decoding
/// prefers (a quaternion round trip is not bit exact).
void to_msg(const CameraView& view, int64_t stamp_ns, affordflow_msgs::msg::CameraView& msg);
Status from_msg(const affordflow_msgs::msg::CameraView& msg, CameraView& view, int64_t* stamp_ns);

void to_msg(const CameraInfo& info, int64_t stamp_ns, sensor_msgs::msg::CameraInfo& msg);
/// Checks sizes (width, height up to 2^16 each; at most 64 coefficients), not the calibration
/// (check_camera_info does, where it is used).
Status from_msg(const sensor_msgs::msg::CameraInfo& msg, CameraInfo& info, int64_t* stamp_ns);

void to_msg(const MarkerArray& markers, int64_t stamp_ns,
            visualization_msgs::msg::MarkerArray& msg);
/// The first marker's frame and stamp stand for the array's (an empty array has neither).
Status from_msg(const visualization_msgs::msg::MarkerArray& msg, MarkerArray& markers,
                int64_t* stamp_ns);

/// Image encodings of sensor_msgs/image_encodings.hpp used here.
const char* ros_encoding(PixelFormat format);

}  // namespace affordflow::dds
