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

  static void declare(NodeDecl& d) {
    d.doc("Forwards every packet unchanged: same shared data, same timestamp.").category("core");
    d.input("in", kAnyType, "packets of any type");
    d.output("out", kAnyType, "the input packets, unchanged").same_type_as("in");
  }

  explicit PassThrough(const Params&) {}

  Status process(ProcessContext& ctx) override {
    const Packet& packet = ctx.input(0);
    if (packet.empty()) return Status::Ok();
    ctx.emit(0, packet);  // copies the shared pointer, never the value
    return Status::Ok();
  }
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(PassThrough);

}  // namespace affordflow
