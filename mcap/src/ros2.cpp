#include "affordflow/mcap/ros2.h"

#include <map>
#include <set>
#include <string_view>

namespace affordflow::mcap::ros2 {
namespace {

struct Definition {
  const char* text;               // the .msg file
  std::vector<const char*> uses;  // types its fields name (direct dependencies)
};

// Field for field as in schemas/*.idl (which follow the ROS 2 .msg files).
const std::map<std::string, Definition>& definitions() {
  static const std::map<std::string, Definition> defs = {
      {"builtin_interfaces/msg/Time", {"int32 sec\nuint32 nanosec\n", {}}},
      {"builtin_interfaces/msg/Duration", {"int32 sec\nuint32 nanosec\n", {}}},
      {"std_msgs/msg/Header",
       {"builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/msg/Time"}}},
      {"geometry_msgs/msg/Vector3", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/msg/Quaternion",
       {"float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}}},
      {"geometry_msgs/msg/Point", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/msg/Pose",
       {"Point position\nQuaternion orientation\n",
        {"geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion"}}},
      {"std_msgs/msg/ColorRGBA", {"float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n", {}}},
      {"sensor_msgs/msg/CompressedImage",
       {"std_msgs/Header header\nstring format\nuint8[] data\n", {"std_msgs/msg/Header"}}},
      {"visualization_msgs/msg/UVCoordinate", {"float32 u\nfloat32 v\n", {}}},
      {"visualization_msgs/msg/MeshFile", {"string filename\nuint8[] data\n", {}}},
      {"visualization_msgs/msg/Marker",
       {"int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
        "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
        "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
        "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
        "builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n"
        "std_msgs/ColorRGBA[] colors\nstring texture_resource\n"
        "sensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\n"
        "string mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n",
        {"std_msgs/msg/Header", "geometry_msgs/msg/Pose", "geometry_msgs/msg/Vector3",
         "std_msgs/msg/ColorRGBA", "builtin_interfaces/msg/Duration", "geometry_msgs/msg/Point",
         "sensor_msgs/msg/CompressedImage", "visualization_msgs/msg/UVCoordinate",
         "visualization_msgs/msg/MeshFile"}}},
      {"visualization_msgs/msg/MarkerArray",
       {"Marker[] markers\n", {"visualization_msgs/msg/Marker"}}},
      {"geometry_msgs/msg/Transform",
       {"Vector3 translation\nQuaternion rotation\n",
        {"geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion"}}},
      {"geometry_msgs/msg/TransformStamped",
       {"std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        {"std_msgs/msg/Header", "geometry_msgs/msg/Transform"}}},
      {"sensor_msgs/msg/PointField",
       {"uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n"
        "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
        "string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
        {}}},
      {"sensor_msgs/msg/PointCloud2",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n"
        "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        {"std_msgs/msg/Header", "sensor_msgs/msg/PointField"}}},
      {"sensor_msgs/msg/Image",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
        "uint8 is_bigendian\nuint32 step\nuint8[] data\n",
        {"std_msgs/msg/Header"}}},
      {"sensor_msgs/msg/RegionOfInterest",
       {"uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n", {}}},
      {"sensor_msgs/msg/CameraInfo",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
        "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
        "uint32 binning_y\nRegionOfInterest roi\n",
        {"std_msgs/msg/Header", "sensor_msgs/msg/RegionOfInterest"}}},
      {"affordflow_msgs/msg/RecordValue",
       {"uint8 REAL = 0\nuint8 INTEGER = 1\nuint8 TEXT = 2\nuint8 kind\nfloat64 real\n"
        "int64 integer\nstring text\n",
        {}}},
      {"affordflow_msgs/msg/Record",
       {"std_msgs/Header header\nstring[] columns\nRecordValue[] values\n",
        {"std_msgs/msg/Header", "affordflow_msgs/msg/RecordValue"}}},
      {"affordflow_msgs/msg/FeatureVector",
       {"std_msgs/Header header\nstring descriptor\nfloat32[] values\nstring[] names\n",
        {"std_msgs/msg/Header"}}},
      {"affordflow_msgs/msg/AffordanceVector",
       {"std_msgs/Header header\nstring tool\nfloat64 phi_deg\nfloat64 delta_cm\nstring action\n"
        "float64[] params\nfloat64[] effects_m\n",
        {"std_msgs/msg/Header"}}},
      {"affordflow_msgs/msg/ToolPose",
       {"std_msgs/Header header\nstring tool\nstring family\nfloat64 phi_deg\nfloat64 delta_cm\n"
        "int32 index\ngeometry_msgs/Vector3 tooltip\n",
        {"std_msgs/msg/Header", "geometry_msgs/msg/Vector3"}}},
      {"affordflow_msgs/msg/CameraView",
       {"std_msgs/Header header\nsensor_msgs/Image depth\nsensor_msgs/Image label\n"
        "sensor_msgs/Image color\nuint32 width\nuint32 height\nfloat64 fx\nfloat64 fy\n"
        "float64 cx\nfloat64 cy\ngeometry_msgs/Transform robot_camera\n"
        "geometry_msgs/Transform robot_hand\nfloat64[12] robot_camera_matrix\n"
        "float64[12] robot_hand_matrix\n",
        {"std_msgs/msg/Header", "sensor_msgs/msg/Image", "geometry_msgs/msg/Transform"}}},
      {"affordflow_msgs/msg/RunStatus",
       {"uint8 STARTING = 0\nuint8 RUNNING = 1\nuint8 FINISHED = 2\nuint8 FAILED = 3\n"
        "uint8 INTERRUPTED = 4\nstd_msgs/Header header\nstring graph\nstring run_dir\n"
        "uint8 state\nfloat64 wall_s\nuint64 firings\nuint64 drops\nstring error\n",
        {"std_msgs/msg/Header"}}},
      {"affordflow_msgs/msg/ActionRequest",
       {"string correlation_id\nstring server\nstring tool\nfloat64 phi_deg\nfloat64 delta_cm\n"
        "float64 tilt_deg\nstring action\nfloat64 param\nuint64 seed\nbool aim\n"
        "float64 aim_x_m\nfloat64 aim_y_m\nfloat64 aim_z_m\nfloat64[] scene\nuint32 target\n"
        "float64 start_x_m\nfloat64 start_y_m\nfloat64 length_m\nstd_msgs/Header header\n",
        {"std_msgs/msg/Header"}}},
      {"affordflow_msgs/msg/ActionResult",
       {"string correlation_id\nstring server\nbool feasible\nstring reason\nfloat64 effect_m\n"
        "float64 dx_m\nfloat64 dy_m\nfloat64 direction_deg\nfloat64 rotation_deg\nbool touched\n"
        "float64 object_x_m\nfloat64 object_y_m\nfloat64 object_z_m\nstring error\n"
        "float64[] scene_after\nstd_msgs/Header header\n",
        {"std_msgs/msg/Header"}}},
      {"affordflow_msgs/msg/SimServerStatus",
       {"string server\nuint32 workers\nuint64 served\nuint64 dropped\nbool stopping\n"
        "std_msgs/Header header\n",
        {"std_msgs/msg/Header"}}},
  };
  return defs;
}

/// "sensor_msgs/msg/PointField" -> "sensor_msgs/PointField" (the MSG: line form).
std::string short_name(const std::string& type) {
  const auto a = type.find("/msg/");
  return a == std::string::npos ? type : type.substr(0, a) + "/" + type.substr(a + 5);
}

void collect(const std::string& type, std::vector<std::string>& order,
             std::set<std::string>& seen) {
  const auto& defs = definitions();
  const auto it = defs.find(type);
  if (it == defs.end()) return;
  for (const char* dep : it->second.uses) {
    if (seen.insert(dep).second) {
      order.push_back(dep);
      collect(dep, order, seen);
    }
  }
}

}  // namespace

std::string schema_text(const std::string& ros_type) {
  const auto& defs = definitions();
  const auto it = defs.find(ros_type);
  if (it == defs.end()) return "";
  std::string text = it->second.text;
  std::vector<std::string> deps;
  std::set<std::string> seen{ros_type};
  collect(ros_type, deps, seen);
  for (const std::string& d : deps) {
    text += std::string(80, '=') + "\nMSG: " + short_name(d) + "\n" + defs.at(d).text;
  }
  return text;
}

std::vector<std::string> known_types() {
  std::vector<std::string> v;
  for (const auto& [name, def] : definitions()) v.push_back(name);
  return v;
}

std::string offered_qos_yaml(const Qos& q) {
  // Deadline, lifespan and liveliness lease: "infinite" as rmw reports them.
  const char* inf = "\n    sec: 2147483647\n    nsec: 4294967295";
  return "- history: " + std::to_string(q.history) + "\n  depth: " + std::to_string(q.depth) +
         "\n  reliability: " + std::to_string(q.reliability) +
         "\n  durability: " + std::to_string(q.durability) + "\n  deadline:" + inf +
         "\n  lifespan:" + inf + "\n  liveliness: 1\n  liveliness_lease_duration:" + inf +
         "\n  avoid_ros_namespace_conventions: false";
}

}  // namespace affordflow::mcap::ros2
