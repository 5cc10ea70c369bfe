// Port types of the core node library: the plain data types that travel between nodes.
#include "affordflow/engine/port_types.h"

#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"

namespace affordflow {

AFFORDFLOW_REGISTER_PORT_TYPE(PointCloud, "PointCloud",
                              "points (metres) in a named frame, optional normals and rgb");
AFFORDFLOW_REGISTER_PORT_TYPE(Record, "Record",
                              "one table row: named columns of int64, double or string values");
AFFORDFLOW_REGISTER_PORT_TYPE(Image, "Image",
                              "pixels: gray/rgb 8-bit, depth (16-bit mm or float m), labels");
AFFORDFLOW_REGISTER_PORT_TYPE(FeatureVector, "FeatureVector",
                              "a named descriptor of one tool-pose (e.g. OMS-EGI BALAN)");
AFFORDFLOW_REGISTER_PORT_TYPE(AffordanceDataset, "Dataset",
                              "trials of a tool-use experiment: tool-pose, effects (m), features");
AFFORDFLOW_REGISTER_PORT_TYPE(CameraView, "CameraView",
                              "a depth/label/colour frame with intrinsics, camera and hand poses");
AFFORDFLOW_REGISTER_PORT_TYPE(CameraInfo, "CameraInfo",
                              "a camera's calibration (ROS 2 sensor_msgs/CameraInfo): K, D, R, P");
AFFORDFLOW_REGISTER_PORT_TYPE(MarkerArray, "MarkerArray",
                              "shapes for a viewer (ROS 2 visualization_msgs/MarkerArray)");

}  // namespace affordflow
