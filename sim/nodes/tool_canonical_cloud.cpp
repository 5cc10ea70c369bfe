// tool_canonical_cloud: the simulator's true canonical model of each tool-pose's tool (the
// known-tool input of estimate_pose). It reads simulator truth, so it lives with the simulator.
#include <memory>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/types/point_cloud.h"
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

}  // namespace

AFFORDFLOW_REGISTER_NODE(ToolCanonicalCloud);

}  // namespace affordflow::sim
