// Registry of node types by name. Node types register themselves at static-initialisation time
// with AFFORDFLOW_REGISTER_NODE; libraries of nodes are linked whole-archive so that the linker
// keeps those registrations (see nodes/CMakeLists.txt).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/port_types.h"

namespace affordflow {

struct NodeTypeInfo {
  std::string name;
  NodeDecl decl;
  std::vector<ParamInfo> params;
  /// Cross-parameter checks (e.g. min < max); "" when fine. Values are kind- and range-checked.
  std::function<std::string(const ParamValues&)> validate;
  std::function<std::unique_ptr<Node>(const ParamValues&)> create;

  const ParamInfo* find_param(const std::string& param) const;
};

class NodeRegistry {
 public:
  static NodeRegistry& instance();
  void add(NodeTypeInfo info);
  const NodeTypeInfo* find(const std::string& name) const;
  std::vector<const NodeTypeInfo*> all() const;  ///< sorted by name
  /// Problems in the registered declarations (unknown port types, bad same_as ...); empty = fine.
  std::vector<std::string> check() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, NodeTypeInfo> by_name_;
};

/// Fills ParamValues with the declared defaults for every parameter not given.
ParamValues with_defaults(const NodeTypeInfo& info, ParamValues given);

template <class NodeT>
struct NodeRegistration {
  NodeRegistration() {
    NodeTypeInfo info;
    info.name = NodeT::kType;
    NodeT::declare(info.decl);
    using P = typename NodeT::Params;
    info.params = describe_params<P>();
    info.validate = [](const ParamValues& values) -> std::string {
      if constexpr (requires(const P& p) { p.validate(); }) {
        return assign_params<P>(values).validate();
      } else {
        (void)values;
        return std::string();
      }
    };
    info.create = [](const ParamValues& values) -> std::unique_ptr<Node> {
      return std::make_unique<NodeT>(assign_params<P>(values));
    };
    NodeRegistry::instance().add(std::move(info));
  }
};

#define AFFORDFLOW_REGISTER_NODE(NodeT) \
  static const ::affordflow::NodeRegistration<NodeT> AFFORDFLOW_CONCAT(af_node_reg_, __LINE__) {}

}  // namespace affordflow
