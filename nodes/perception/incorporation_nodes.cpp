// Tool incorporation nodes (methods.md 1.2-1.5) over the algorithms of incorporation.h:
// depth_to_hand_cloud, reconstruct_tool, tool_frame, estimate_pose. Views travel as shared
// CameraViews and are never copied; the views of a tool-pose are grouped by their tool-pose index,
// or by the timestamp rule of camera_view.h for views that carry none (replayed ones).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "io/cloud_io.h"
#include "perception/cloud_filters.h"
#include "perception/incorporation.h"
#include "perception/tool_frame.h"

namespace affordflow {
namespace {

using SharedView = std::shared_ptr<const CameraView>;

std::vector<const CameraView*> pointers(const std::vector<SharedView>& views) {
  std::vector<const CameraView*> out;
  out.reserve(views.size());
  for (const SharedView& v : views) out.push_back(v.get());
  return out;
}

std::shared_ptr<const std::vector<std::string>> columns(std::vector<std::string> c) {
  return std::make_shared<const std::vector<std::string>>(std::move(c));
}

/// Filter parameters shared by the nodes that turn views into hand-frame clouds.
struct ViewFilterParams {
  std::vector<double> crop_min{-0.20, -0.45, -0.20};
  std::vector<double> crop_max{0.20, -0.008, 0.20};
  double hand_radius = 0.0;
  double near_range = 0.20;

  template <class V>
  void visit_filters(V& v) {
    v("crop_min", crop_min, "hand-frame crop box corner [x, y, z], metres", list_size(3, 3));
    v("crop_max", crop_max, "hand-frame crop box corner [x, y, z], metres", list_size(3, 3));
    v("hand_radius", hand_radius,
      "points within this radius of the hand origin are removed (metres; 0 = off: the "
      "simulator's palm lies above y = 0, and the crop box stops 8 mm below it)",
      range(0, 0.3));
    v("near_range", near_range, "segmentation: depths kept behind the closest one, metres",
      range(0.01, 2.0));
  }
  /// `p` with this node's filter parameters (the rest, e.g. voxel size and normals, as given).
  ViewCloudParams view_params(ViewCloudParams p) const {
    p.crop_min = Eigen::Vector3f(static_cast<float>(crop_min[0]), static_cast<float>(crop_min[1]),
                                 static_cast<float>(crop_min[2]));
    p.crop_max = Eigen::Vector3f(static_cast<float>(crop_max[0]), static_cast<float>(crop_max[1]),
                                 static_cast<float>(crop_max[2]));
    p.hand_radius_m = static_cast<float>(hand_radius);
    p.segment.near_range_m = near_range;
    return p;
  }
  std::string validate() const {
    for (size_t i = 0; i < 3; ++i)
      if (!(crop_min[i] < crop_max[i])) return "crop_min must be below crop_max on every axis";
    return "";
  }
};

struct DepthCloudParams : ViewFilterParams {
  template <class V>
  void visit(V& v) {
    visit_filters(v);
  }
};

class DepthToHandCloud : public Node {
 public:
  static constexpr const char* kType = "depth_to_hand_cloud";
  using Params = DepthCloudParams;
  struct Ports {
    InputPort<CameraView> view;
    OutputPort<PointCloud> cloud;
    OutputPort<Image> mask;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Segments the closest blob of a depth view, back-projects it (seg2cloud) into the hand "
            "frame and filters it (crop box, hand sphere, 2 mm voxel grid, statistical outliers). "
            "A view without a usable tool is an error naming the cause.");
    return {d.input<CameraView>("view", "depth frame + intrinsics + camera and hand poses"),
            d.output<PointCloud>("cloud", "the tool's points, metres, hand frame").frame("hand"),
            d.output<Image>("mask", "segmentation mask (255 = blob)").frame("camera")};
  }
  DepthToHandCloud(const Params& p, Ports ports)
      : ports_(ports), p_(p.view_params(ViewCloudParams{})) {}
  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.view)) return Status::Ok();
    const ViewCloud vc = view_to_cloud(ctx.get(ports_.view), p_);
    if (!vc.error.empty()) return Status::Error(vc.error);
    ctx.emit(ports_.cloud, std::make_shared<const PointCloud>(vc.cloud));
    ctx.emit(ports_.mask, std::make_shared<const Image>(vc.segment.mask));
    return Status::Ok();
  }

 private:
  Ports ports_;
  ViewCloudParams p_;
};

struct ReconstructNodeParams : ViewFilterParams {
  int64_t views_per_pose = 5;
  template <class V>
  void visit(V& v) {
    visit_filters(v);
    v("views_per_pose", views_per_pose,
      "views of one tool-pose (timestamps pose * 16 + k, as sim_camera_views emits them); the "
      "model is emitted when they have all arrived (or at the end of the stream)",
      range(1, kViewsPerToolPose));
  }
};

class ReconstructTool : public Node {
 public:
  static constexpr const char* kType = "reconstruct_tool";
  using Params = ReconstructNodeParams;
  struct Ports {
    InputPort<CameraView> view;
    OutputPort<PointCloud> model;
    OutputPort<Record> report;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Merges the exploration views of each held tool into an oriented model (methods.md "
            "1.2): per view seg2cloud + filters + normals facing the camera; the largest view "
            "first, then ICP of each view to the model so far (pairs only where the normals "
            "agree within 45 deg) with the plausibility limits (10 cm, 30 deg) and scale "
            "retries; a view whose every correction is implausible stays at its kinematic pose "
            "when it fits there, else it is rejected and counted in the report; 2 mm voxel grid, "
            "final outlier filters. Emits at timestamp = tool-pose index.");
    return {d.input<CameraView>("view", "exploration views, grouped by timestamp / 16"),
            d.output<PointCloud>("model", "oriented model, metres, hand frame").frame("hand"),
            d.output<Record>("report",
                             "columns pose, views, accepted, rejected, points, reasons (of "
                             "rejected views and of views kept at their kinematic pose)")};
  }
  ReconstructTool(const Params& p, Ports ports)
      : ports_(ports), per_pose_(static_cast<size_t>(p.views_per_pose)) {
    params_.view = p.view_params(params_.view);
    columns_ = columns({"pose", "views", "accepted", "rejected", "points", "reasons"});
  }
  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.view)) return Status::Ok();
    const Packet& packet = ctx.packet(ports_.view);
    SharedView view = packet.share<CameraView>();
    const int64_t pose = tool_pose_of(*view, packet.timestamp_ns);
    if (!views_.empty() && pose != pose_) flush(ctx);
    pose_ = pose;
    views_.push_back(std::move(view));
    if (views_.size() >= per_pose_) flush(ctx);
    return Status::Ok();
  }
  Status finish(ProcessContext& ctx) override {
    if (!views_.empty()) flush(ctx);
    return Status::Ok();
  }

 private:
  void flush(ProcessContext& ctx) {
    const Reconstruction rec = reconstruct(pointers(views_), params_);
    std::string reasons;
    for (size_t i = 0; i < rec.views.size(); ++i)
      if (!rec.views[i].accepted || rec.views[i].kinematic)
        reasons += (reasons.empty() ? "" : "; ") + ("view " + std::to_string(i) + ": ") +
                   rec.views[i].reason;
    auto r = std::make_shared<Record>();
    r->columns = columns_;
    r->values = {pose_,
                 static_cast<int64_t>(views_.size()),
                 static_cast<int64_t>(rec.accepted),
                 static_cast<int64_t>(rec.rejected),
                 static_cast<int64_t>(rec.model.size()),
                 reasons};
    ctx.emit(ports_.report, std::move(r), pose_);
    if (rec.error.empty())
      ctx.emit(ports_.model, std::make_shared<const PointCloud>(rec.model), pose_);
    views_.clear();
  }
  Ports ports_;
  size_t per_pose_;
  ReconstructParams params_;
  std::vector<SharedView> views_;  // of tool-pose pose_
  int64_t pose_ = 0;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

std::vector<std::string> frame_columns() {
  return {"points",    "stick",     "origin_x", "origin_y", "origin_z", "eff_x",
          "eff_y",     "eff_z",     "han_x",    "han_y",    "han_z",    "sym_x",
          "sym_y",     "sym_z",     "base_x",   "base_y",   "base_z",   "tooltip_x",
          "tooltip_y", "tooltip_z", "phi_deg",  "delta_cm", "tilt_deg", "roll_deg"};
}

class ToolFrameNode : public Node {
 public:
  static constexpr const char* kType = "tool_frame";
  using Params = NoParams;
  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<Record> frame;
    OutputPort<PointCloud> canonical;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Tool frame f (PCA axes, symmetry plane by mirrored distances, handle/effector sign "
            "rules), base frame b, tooltip and canonization of an oriented model (methods.md "
            "1.3-1.4). The frame record's phi/delta/tilt/roll are those of the pose P = b.");
    return {d.input<PointCloud>("in", "oriented model, hand frame").frame("hand"),
            d.output<Record>("frame",
                             "columns points, stick, origin_*, eff_*, han_*, sym_* (axes), base_* "
                             "(base origin), tooltip_* (hand frame, metres), phi_deg, delta_cm, "
                             "tilt_deg, roll_deg"),
            d.output<PointCloud>("canonical", "the model in its base frame").frame("tool")};
  }
  ToolFrameNode(const Params&, Ports ports) : ports_(ports), columns_(columns(frame_columns())) {}
  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    const PointCloud& cloud = ctx.get(ports_.in);
    const ToolFrame f = estimate_tool_frame(cloud);
    if (!f.ok) return Status::Error(f.error);
    const GraspAngles g = grasp_angles(f.base);
    auto r = std::make_shared<Record>();
    r->columns = columns_;
    r->values = {static_cast<int64_t>(cloud.size()), static_cast<int64_t>(f.stick ? 1 : 0)};
    for (const Eigen::Vector3d& v :
         {f.centroid, Eigen::Vector3d(f.axes.col(0)), Eigen::Vector3d(f.axes.col(1)),
          Eigen::Vector3d(f.axes.col(2)), Eigen::Vector3d(f.base.translation()), f.tooltip})
      for (int k = 0; k < 3; ++k) r->values.emplace_back(v[k]);
    for (double v : {g.phi_deg, g.delta_cm, g.tilt_deg, g.roll_deg}) r->values.emplace_back(v);
    ctx.emit(ports_.frame, std::move(r));
    ctx.emit(ports_.canonical, std::make_shared<const PointCloud>(canonize(cloud, f)));
    return Status::Ok();
  }

 private:
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

struct CanonizeToolParams {
  double min_end_ratio = 1.3;
  template <class V>
  void visit(V& v) {
    v("min_end_ratio", min_end_ratio,
      "the handle's end is the end of the long axis whose cross-section spreads this many "
      "times less than the other's; below it (a stick) the end nearer the model's origin");
  }
};

/// A tool model in any frame (a mesh file's, a scan's, a reconstruction's) put in the canonical
/// hand frame, held at the far end of its handle.
class CanonizeTool : public Node {
 public:
  static constexpr const char* kType = "canonize_tool";
  using Params = CanonizeToolParams;
  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<Record> frame;
    OutputPort<PointCloud> canonical;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Canonization of a tool model given in any frame (methods.md 1.4): the tool frame "
            "of tool_frame, with the handle's end found from the shape (the end whose "
            "cross-section spreads least) rather than from the hand origin; the model is "
            "assumed held at that end, on the handle's axis, as every thesis tool is. The "
            "record gives the tooltip in the canonical frame and the model-to-canonical "
            "transform.");
    return {
        d.input<PointCloud>("in", "tool model, any frame (at least 50 finite points)"),
        d.output<Record>("frame",
                         "columns points, stick, handle_side (shape or origin), "
                         "end_spread_ratio, tooltip_x/y/z (canonical, metres), r00..r22 and "
                         "t0..t2 (model -> canonical)"),
        d.output<PointCloud>("canonical", "the model in the canonical hand frame").frame("tool")};
  }
  CanonizeTool(const Params& p, Ports ports) : p_(p), ports_(ports) {
    std::vector<std::string> c{"points",    "stick",     "handle_side", "end_spread_ratio",
                               "tooltip_x", "tooltip_y", "tooltip_z"};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c.push_back("r" + std::to_string(i) + std::to_string(j));
    for (int i = 0; i < 3; ++i) c.push_back("t" + std::to_string(i));
    columns_ = columns(std::move(c));
  }
  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    const PointCloud& cloud = ctx.get(ports_.in);
    const Canonization c = canonize_model(cloud, {}, p_.min_end_ratio);
    if (!c.ok) return Status::Error(c.error);
    auto r = std::make_shared<Record>();
    r->columns = columns_;
    r->values = {static_cast<int64_t>(cloud.size()), static_cast<int64_t>(c.frame.stick ? 1 : 0),
                 std::string(c.handle_side == HandleSide::Shape ? "shape" : "origin"),
                 c.end_spread_ratio};
    for (int k = 0; k < 3; ++k) r->values.emplace_back(c.tooltip[k]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r->values.emplace_back(c.to_canonical.linear()(i, j));
    for (int i = 0; i < 3; ++i) r->values.emplace_back(c.to_canonical.translation()[i]);
    ctx.emit(ports_.frame, std::move(r));
    ctx.emit(ports_.canonical,
             std::make_shared<const PointCloud>(transform_cloud(cloud, c.to_canonical, "tool")));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

struct EstimatePoseParams : ViewFilterParams {
  std::string model;
  int64_t views_per_pose = 1;
  template <class V>
  void visit(V& v) {
    visit_filters(v);
    v("model", model,
      "canonical model file (.pcd/.ply, relative to the graph file); empty = take models from "
      "the 'model' input (timestamp = tool-pose index)");
    v("views_per_pose", views_per_pose,
      "retry budget: views of one tool-pose tried in turn before reporting failure",
      range(1, kViewsPerToolPose));
  }
};

std::vector<std::string> pose_columns() {
  return {"pose",
          "ok",
          "error",
          "phi_deg",
          "delta_cm",
          "tilt_deg",
          "roll_deg",
          "tooltip_x",
          "tooltip_y",
          "tooltip_z",
          "rmse_mm",
          "inlier_pct",
          "free_space_pct",
          "scale",
          "views_tried",
          "p00",
          "p01",
          "p02",
          "p03",
          "p10",
          "p11",
          "p12",
          "p13",
          "p20",
          "p21",
          "p22",
          "p23"};
}

class EstimatePose : public Node {
 public:
  static constexpr const char* kType = "estimate_pose";
  using Params = EstimatePoseParams;
  struct Ports {
    InputPort<CameraView> view;
    InputPort<PointCloud> model;
    OutputPort<Record> pose;
    OutputPort<PointCloud> oriented;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .sync(SyncPolicy::kLatest)
        .doc(
            "Pose of a known tool in the hand by aligning its canonical model to a view "
            "(methods.md "
            "1.5): multi-start ICP, feasibility checks (translation, tilt, roll, fit, free space "
            "seen by the camera), scale retries and further views up to the retry budget. Emits "
            "one record per tool-pose (ok 0 with the reason on failure) and the oriented model.");
    return {d.input<CameraView>("view", "views; tool-pose = timestamp / 16"),
            d.input<PointCloud>("model", "canonical models; timestamp = tool-pose index")
                .make_optional()
                .frame("tool"),
            d.output<Record>("pose", "P (p00..p23), phi_deg, delta_cm, tilt_deg, tooltip ..."),
            d.output<PointCloud>("oriented", "the model as held, hand frame").frame("hand")};
  }
  EstimatePose(const Params& p, Ports ports)
      : p_(p), ports_(ports), columns_(columns(pose_columns())) {
    params_.view = p.view_params(params_.view);
    params_.max_views = static_cast<int>(p.views_per_pose);
  }
  Status open(const NodeEnvironment& env) override {
    if (p_.model.empty()) return Status::Ok();
    CloudReadResult r = read_cloud_file(env.read_path(p_.model), true);
    if (!r.error.empty()) return Status::Error(r.error);
    try {
      fixed_ = std::make_shared<PoseEstimator>(std::move(r.cloud), params_);
    } catch (const std::exception& e) {
      return Status::Error(p_.model + ": " + e.what());
    }
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override {
    if (ctx.has(ports_.model) && ctx.packet(ports_.model).timestamp_ns != last_model_ts_) {
      last_model_ts_ = ctx.packet(ports_.model).timestamp_ns;
      try {
        models_[last_model_ts_] = std::make_shared<PoseEstimator>(ctx.get(ports_.model), params_);
      } catch (const std::exception& e) {
        return Status::Error("model of tool-pose " + std::to_string(last_model_ts_) + ": " +
                             e.what());
      }
    }
    if (ctx.has(ports_.view) && ctx.packet(ports_.view).timestamp_ns != last_view_ts_) {
      const Packet& packet = ctx.packet(ports_.view);
      last_view_ts_ = packet.timestamp_ns;
      SharedView view = packet.share<CameraView>();
      views_[tool_pose_of(*view, last_view_ts_)].push_back(std::move(view));
    }
    return drain(ctx, false);
  }
  Status finish(ProcessContext& ctx) override { return drain(ctx, true); }

 private:
  Status drain(ProcessContext& ctx, bool all) {
    for (auto it = views_.begin(); it != views_.end();) {
      const int64_t pose = it->first;
      std::shared_ptr<PoseEstimator> est = fixed_;
      if (!est) {
        auto m = models_.find(pose);
        if (m != models_.end()) est = m->second;
      }
      const bool complete = it->second.size() >= static_cast<size_t>(p_.views_per_pose);
      if (!est || (!complete && !all)) {
        if (all && !est)
          return Status::Error("no canonical model for tool-pose " + std::to_string(pose));
        ++it;
        continue;
      }
      const PoseEstimate e = est->estimate(pointers(it->second));
      auto r = std::make_shared<Record>();
      r->columns = columns_;
      r->values = {pose,
                   static_cast<int64_t>(e.ok ? 1 : 0),
                   e.error,
                   e.grasp.phi_deg,
                   e.grasp.delta_cm,
                   e.grasp.tilt_deg,
                   e.grasp.roll_deg,
                   e.tooltip.x(),
                   e.tooltip.y(),
                   e.tooltip.z(),
                   e.rmse_m * 1000,
                   e.inlier_fraction * 100,
                   e.free_space_fraction * 100,
                   e.scale,
                   static_cast<int64_t>(e.views_tried)};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j) r->values.emplace_back(e.P.matrix()(i, j));
      ctx.emit(ports_.pose, std::move(r), pose);
      if (e.ok) ctx.emit(ports_.oriented, std::make_shared<const PointCloud>(e.oriented), pose);
      models_.erase(pose);
      it = views_.erase(it);
    }
    return Status::Ok();
  }
  Params p_;
  Ports ports_;
  PoseParams params_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  std::shared_ptr<PoseEstimator> fixed_;
  std::map<int64_t, std::shared_ptr<PoseEstimator>> models_;
  std::map<int64_t, std::vector<SharedView>> views_;  // by tool-pose
  int64_t last_model_ts_ = -1, last_view_ts_ = -1;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(DepthToHandCloud);
AFFORDFLOW_REGISTER_NODE(ReconstructTool);
AFFORDFLOW_REGISTER_NODE(ToolFrameNode);
AFFORDFLOW_REGISTER_NODE(CanonizeTool);
AFFORDFLOW_REGISTER_NODE(EstimatePose);

}  // namespace affordflow
