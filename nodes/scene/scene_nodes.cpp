// octomap_fuse / octomap_objects: the table-top scene as an OctoMap (scene_map.h) and the
// objects in it.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "scene/scene_map.h"

namespace affordflow {
namespace {

using scene::ObjectOptions;
using scene::SceneMap;
using scene::SceneMapOptions;

std::string check_box(const std::vector<double>& lo, const std::vector<double>& hi) {
  const char* axes[3] = {"x", "y", "z"};
  for (size_t i = 0; i < 3; ++i)
    if (!(lo[i] < hi[i]))
      return std::string("workspace_min must be below workspace_max on every axis; on ") + axes[i] +
             " it is not";
  return "";
}

struct FuseParams {
  double resolution = 0.01;
  int64_t pixel_stride = 5;
  double max_range = 1.5;
  std::vector<double> workspace_min = {-0.80, -0.50, -0.175};
  std::vector<double> workspace_max = {-0.10, 0.50, 0.25};
  std::vector<double> exclude_labels = {1, 2};
  double prob_hit = 0.7;
  double prob_miss = 0.3;
  std::string save;
  bool per_group = false;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution,
      "voxel edge, metres (0.005: half the position error, 13 times the time)", range(0.001, 0.5));
    v("pixel_stride", pixel_stride,
      "every n-th pixel in u and v is fused (5: about 7 mm apart on the table)", range(1, 64));
    v("max_range", max_range, "measurements farther from the camera are dropped, metres",
      range(0.01, 100.0));
    v("workspace_min", workspace_min,
      "lower corner [x, y, z] of the fused box in the robot frame, metres", list_size(3, 3));
    v("workspace_max", workspace_max, "upper corner [x, y, z], metres", list_size(3, 3));
    v("exclude_labels", exclude_labels,
      "label-image values never fused: the robot's own body (1 tool, 2 hand), standing for a "
      "self-filter that projects the robot's model into the image; [] for frames without labels",
      list_size(0, 64));
    v("prob_hit", prob_hit, "OctoMap sensor model: occupancy probability of a hit",
      range(0.501, 0.999));
    v("prob_miss", prob_miss, "occupancy probability of a ray passing through",
      range(0.001, 0.499));
    v("save", save,
      "write the map at the end as an OctoMap binary tree (.bt, for octovis), relative to the "
      "run directory; empty: none",
      written_path());
    v("per_group", per_group,
      "start a new map whenever the frame's group changes (timestamp / 16, CameraView's rule: "
      "the frames of one scene or tool-pose); `save` then holds the last group's map");
  }

  std::string validate() const {
    for (double l : exclude_labels)
      if (!(l >= 0 && l <= 65535 && l == std::floor(l)))
        return "exclude_labels must be whole numbers within [0, 65535]";
    if (!save.empty() && (save.size() < 3 || save.substr(save.size() - 3) != ".bt"))
      return "save must name a .bt file";
    return check_box(workspace_min, workspace_max);
  }
};

std::shared_ptr<const std::vector<std::string>> fuse_columns() {
  static const auto c = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"frame", "rays", "excluded", "outside", "occupied"});
  return c;
}

class OctomapFuse : public Node {
 public:
  static constexpr const char* kType = "octomap_fuse";
  using Params = FuseParams;
  struct Ports {
    InputPort<CameraView> view;
    OutputPort<PointCloud> occupied;
    OutputPort<Record> stats;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("scene");
    d.doc(
        "Fuses depth frames into one OctoMap occupancy tree of the workspace (liboctomap), kept "
        "across frames: each measurement inside the workspace box marks its voxel occupied and "
        "clears the voxels its ray crosses, so an object hidden from one frame (behind the arm) "
        "stays in the map and one that left is cleared by the frames that see through where it "
        "was. After each frame it emits the occupied voxels' centres; `save` writes the map as "
        "a .bt file at the end.");
    return {d.input<CameraView>("view", "depth frame with its intrinsics and camera pose in R"),
            d.output<PointCloud>("occupied",
                                 "centres of the occupied voxels after the frame, robot frame")
                .frame("robot"),
            d.output<Record>("stats", "frame, rays, excluded, outside, occupied (per frame)")};
  }
  OctomapFuse(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    SceneMapOptions& o = options_;
    o.resolution = p_.resolution;
    o.pixel_stride = static_cast<int>(p_.pixel_stride);
    o.max_range = p_.max_range;
    o.workspace = Eigen::AlignedBox3d(
        Eigen::Vector3d(p_.workspace_min[0], p_.workspace_min[1], p_.workspace_min[2]),
        Eigen::Vector3d(p_.workspace_max[0], p_.workspace_max[1], p_.workspace_max[2]));
    o.exclude_labels.clear();
    for (double l : p_.exclude_labels) o.exclude_labels.push_back(static_cast<uint16_t>(l));
    o.prob_hit = p_.prob_hit;
    o.prob_miss = p_.prob_miss;
    try {
      map_ = std::make_unique<SceneMap>(o);
    } catch (const std::invalid_argument& e) {
      return Status::Error("node '" + name_ + "': " + e.what());
    }
    if (!p_.save.empty()) save_path_ = env.write_path(p_.save);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.view)) return Status::Ok();
    const int64_t group = tool_pose_of_timestamp(ctx.timestamp());
    if (p_.per_group && frames_ > 0 && group != group_) map_ = std::make_unique<SceneMap>(options_);
    group_ = group;
    scene::FuseStats s;
    try {
      s = map_->insert(ctx.get(ports_.view));
    } catch (const std::invalid_argument& e) {
      return Status::Error("node '" + name_ + "', frame at timestamp " +
                           std::to_string(ctx.timestamp()) + ": " + e.what());
    }
    ctx.emit(ports_.occupied, std::make_shared<PointCloud>(map_->occupied()));
    auto rec = std::make_shared<Record>();
    rec->columns = fuse_columns();
    rec->values = {int64_t{frames_++}, s.rays, s.excluded, s.outside, s.occupied};
    ctx.emit(ports_.stats, std::shared_ptr<const Record>(std::move(rec)));
    return Status::Ok();
  }

  Status finish(ProcessContext&) override {
    if (save_path_.empty() || map_->write_binary(save_path_)) return Status::Ok();
    return Status::Error("node '" + name_ + "': cannot write the map to " + save_path_);
  }

 private:
  Params p_;
  Ports ports_;
  std::string name_;
  SceneMapOptions options_;
  std::unique_ptr<SceneMap> map_;
  std::string save_path_;
  int64_t frames_ = 0;
  int64_t group_ = 0;
};

struct ObjectParams {
  double resolution = 0.01;
  double table_z = -0.155;
  double min_height = 0.015;
  int64_t min_voxels = 6;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution, "voxel edge of the map, metres (octomap_fuse's)",
      range(0.001, 0.5));
    v("table_z", table_z, "table surface height in the robot frame, metres", range(-10.0, 10.0));
    v("min_height", min_height,
      "voxels whose centre lies less high above the table belong to it, metres", range(0.0, 1.0));
    v("min_voxels", min_voxels, "smaller clusters are noise (at 1 cm a 3 x 3 cm top face has 9)",
      range(1, 1000000));
  }
};

std::shared_ptr<const std::vector<std::string>> object_columns() {
  static const auto c = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
      "object", "x_m", "y_m", "top_z_m", "size_x_m", "size_y_m", "height_m", "voxels"});
  return c;
}

class OctomapObjects : public Node {
 public:
  static constexpr const char* kType = "octomap_objects";
  using Params = ObjectParams;
  struct Ports {
    InputPort<PointCloud> occupied;
    OutputPort<Record> objects;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("scene");
    d.doc(
        "Finds the objects on the table in an occupancy map: the occupied voxels above "
        "table_z + min_height grouped into 26-connected clusters; each cluster of at least "
        "min_voxels is an object, its position the centre of its voxels' box, its height its "
        "top above the table. Emits one record per object for each map, ordered by x, then y, "
        "at the map's timestamp.");
    return {d.input<PointCloud>("occupied", "occupied voxel centres (octomap_fuse.occupied)")
                .frame("robot"),
            d.output<Record>("objects",
                             "object (index in this map), x_m, y_m, top_z_m, size_x_m, "
                             "size_y_m, height_m, voxels")};
  }
  OctomapObjects(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.occupied)) return Status::Ok();
    ObjectOptions o;
    o.table_z = p_.table_z;
    o.min_height = p_.min_height;
    o.min_voxels = p_.min_voxels;
    const auto objects = scene::cluster_objects(ctx.get(ports_.occupied), p_.resolution, o);
    for (size_t i = 0; i < objects.size(); ++i) {
      const auto& ob = objects[i];
      auto rec = std::make_shared<Record>();
      rec->columns = object_columns();
      rec->values = {
          static_cast<int64_t>(i), ob.xy.x(), ob.xy.y(), ob.top_z, ob.size.x(), ob.size.y(),
          ob.top_z - p_.table_z,   ob.voxels};
      ctx.emit(ports_.objects, std::shared_ptr<const Record>(std::move(rec)));
    }
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(OctomapFuse);
AFFORDFLOW_REGISTER_NODE(OctomapObjects);

}  // namespace affordflow
