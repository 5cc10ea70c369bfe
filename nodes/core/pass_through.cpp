// pass_through: forwards every packet unchanged (same shared data, same timestamp).
#include <utility>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"

namespace affordflow {
namespace {

class PassThrough : public Node {
 public:
  static constexpr const char* kType = "pass_through";
  using Params = NoParams;

  struct Ports {
    InputPort<AnyValue> in;
    OutputPort<AnyValue> out;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("Forwards every packet unchanged: same shared data, same timestamp.").category("core");
    return {d.input<AnyValue>("in", "packets of any type"),
            d.output<AnyValue>("out", "the input packets, unchanged").same_type_as("in")};
  }

  PassThrough(const Params&, Ports ports) : ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    const Packet& packet = ctx.packet(ports_.in);
    if (packet.empty()) return Status::Ok();
    ctx.emit(ports_.out, packet);  // copies the shared pointer, never the value
    return Status::Ok();
  }

 private:
  Ports ports_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(PassThrough);

}  // namespace affordflow
