// tool_canonical_cloud: the simulator's true canonical model of each tool-pose's tool (the
// known-tool input of estimate_pose); true_tooltip: the true tooltip of each tool-pose. They read
// simulator truth, so they live with the simulator.
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "sim_port_types.h"

namespace affordflow::sim {
namespace {

class ToolCanonicalCloud : public Node {
 public:
  static constexpr const char* kType = "tool_canonical_cloud";
  using Params = NoParams;
  struct Ports {
    InputPort<ToolPose> pose;
    OutputPort<PointCloud> model;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "The canonical model (cloud with normals, tool frame) of each tool-pose's tool, at the "
            "tool-pose's timestamp: the known-tool input of estimate_pose.");
    return {
        d.input<ToolPose>("pose", "tool-poses"),
        d.output<PointCloud>("model", "canonical cloud, metres").frame("tool").fields({"normals"})};
  }
  ToolCanonicalCloud(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    const ToolPose& tp = ctx.get(ports_.pose);
    auto c = std::make_shared<PointCloud>(tp.tool->cloud);
    c->frame = "tool";
    ctx.emit(ports_.model, std::move(c));
    return Status::Ok();
  }

 private:
  Ports ports_;
};

class TrueTooltip : public Node {
 public:
  static constexpr const char* kType = "true_tooltip";
  using Params = NoParams;
  struct Ports {
    InputPort<ToolPose> pose;
    OutputPort<Record> tooltip;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "The simulator's true tooltip of each tool-pose in the hand frame, at the tool-pose's "
        "timestamp, in the columns of estimate_pose's pose record (pose, ok, tooltip_x, "
        "tooltip_y, tooltip_z): what a robot that knew its tool and grasp exactly would aim.");
    return {
        d.input<ToolPose>("pose", "tool-poses"),
        d.output<Record>("tooltip", "columns pose, ok (1), tooltip_x/y/z (hand frame, metres)")};
  }
  TrueTooltip(const Params&, Ports ports)
      : ports_(ports),
        columns_(std::make_shared<const std::vector<std::string>>(
            std::vector<std::string>{"pose", "ok", "tooltip_x", "tooltip_y", "tooltip_z"})) {}
  Status process(ProcessContext& ctx) override {
    const ToolPose& tp = ctx.get(ports_.pose);
    const Eigen::Vector3d t = tooltip_in_hand(*tp.tool, tp.grasp);
    auto r = std::make_shared<Record>();
    r->columns = columns_;
    r->values = {static_cast<int64_t>(tp.index), static_cast<int64_t>(1), t.x(), t.y(), t.z()};
    ctx.emit(ports_.tooltip, std::move(r));
    return Status::Ok();
  }

 private:
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(ToolCanonicalCloud);
AFFORDFLOW_REGISTER_NODE(TrueTooltip);

}  // namespace affordflow::sim
