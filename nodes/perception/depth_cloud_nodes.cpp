// depth_to_cloud: a depth image and its camera's calibration -> the point cloud in the camera
// frame (perception/depth_cloud.h), as depth_image_proc's point_cloud_xyz gives it in ROS.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "perception/depth_cloud.h"

namespace affordflow {
namespace {

struct DepthToCloudParams {
  double min_range = 0.0;
  double max_range = 0.0;
  bool rectified = false;
  std::string frame = "camera";

  template <class V>
  void visit(V& v) {
    v("min_range", min_range, "metres along the optical axis; nearer depths are dropped (0: none)",
      at_least(0.0));
    v("max_range", max_range, "metres; farther depths are dropped (0: none)", at_least(0.0));
    v("rectified", rectified,
      "the image is already rectified (image_proc's image_rect): project with P, no distortion; "
      "false: undistort with K and D");
    v("frame", frame,
      "affordflow's name of the camera frame the cloud is in (the calibration's frame_id is the "
      "camera driver's name for it)",
      non_empty());
  }
  std::string validate() const {
    if (max_range > 0 && max_range <= min_range)
      return "max_range must be above min_range (or 0: none)";
    return "";
  }
};

class DepthToCloud : public Node {
 public:
  static constexpr const char* kType = "depth_to_cloud";
  using Params = DepthToCloudParams;
  struct Ports {
    InputPort<Image> depth;
    InputPort<CameraInfo> info;
    OutputPort<PointCloud> cloud;
    OutputPort<Record> stats;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception");
    d.doc(
        "Depth image (16UC1 mm or 32FC1 m) + the camera's calibration (CameraInfo, same "
        "timestamp) -> the points of every valid pixel in the camera frame (x right, y down, z "
        "forward, metres), the distortion model (plumb_bob, rational_polynomial, equidistant) "
        "undone, invalid pixels (0, NaN, inf, out of range) dropped and counted; like "
        "depth_image_proc's point_cloud_xyz. The rays are computed once per calibration.");
    return {
        d.input<Image>("depth", "depth image, 16UC1 (mm) or 32FC1 (m)"),
        d.input<CameraInfo>("info", "the depth camera's calibration"),
        d.output<PointCloud>("cloud", "the points, in the camera frame").frame_from_param("frame"),
        d.output<Record>("stats", "per image: points, invalid pixels")};
  }
  DepthToCloud(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    const CameraInfo& info = ctx.get(ports_.info);
    if (!rays_ || !(rays_->info == info)) {
      const std::string problem = check_camera_info(info, p_.rectified);
      if (!problem.empty()) return Status::Error(problem);
      rays_ = make_depth_rays(info, p_.rectified);
    }
    DepthCloudOptions o;
    o.min_range = static_cast<float>(p_.min_range);
    o.max_range = static_cast<float>(p_.max_range);
    DepthCloudResult r = depth_to_cloud(ctx.get(ports_.depth), *rays_, o);
    if (!r.error.empty()) return Status::Error(r.error);
    r.cloud.frame = p_.frame;
    Record stats;
    stats.columns = columns_;
    stats.values = {static_cast<int64_t>(r.cloud.size()), static_cast<int64_t>(r.invalid)};
    ctx.emit(ports_.cloud, std::make_shared<const PointCloud>(std::move(r.cloud)));
    ctx.emit(ports_.stats, std::make_shared<const Record>(std::move(stats)));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::optional<DepthRays> rays_;
  std::shared_ptr<const std::vector<std::string>> columns_ =
      std::make_shared<const std::vector<std::string>>(
          std::vector<std::string>{"points", "invalid"});
};

AFFORDFLOW_REGISTER_NODE(DepthToCloud);

}  // namespace
}  // namespace affordflow
