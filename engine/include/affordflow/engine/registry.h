// Registry of node types by name. Node types register themselves at static-initialisation time
// with AFFORDFLOW_REGISTER_NODE; libraries of nodes are linked whole-archive so that the linker
// keeps those registrations (see nodes/CMakeLists.txt).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <typeindex>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/port_types.h"

namespace affordflow {

struct NodeTypeInfo {
  std::string name;
  NodeDecl decl;  ///< the declaration with default parameters (what `affordflow nodes` lists)
  std::vector<ParamInfo> params;
  /// Cross-parameter checks (e.g. min < max); "" when fine. Values are kind- and range-checked.
  std::function<std::string(const ParamValues&)> validate;
  std::function<std::unique_ptr<Node>(const ParamValues&)> create;
  /// The declaration for complete, checked parameter values: a node's ports may depend on them.
  std::function<NodeDecl(const ParamValues&)> declare;

  const ParamInfo* find_param(const std::string& param) const;
};

/// Problems in one declaration (duplicate ports, unregistered types, bad same_as, mixed collect
/// and streaming inputs, a frame parameter that is not a parameter); empty = fine.
std::vector<std::string> check_decl(const NodeTypeInfo& info, const NodeDecl& decl);

/// A parameter problem found by resolve_params(): `param` is empty for cross-parameter checks.
struct ParamProblem {
  std::string param;
  std::string code;  ///< unknown-param, param-type, param-range, missing-param
  std::string message;
  std::string hint;
};

/// The one parameter resolver of the loader and the test harness: checks given values (names,
/// kinds, ranges), required parameters and the type's cross-parameter validate(), and fills the
/// defaults into `values`. `node` names the instance in the messages. Parameters in
/// `failed_before` were rejected by the caller already (e.g. unreadable YAML): they are not
/// reported missing, and the cross-parameter check is skipped while any failed.
std::vector<ParamProblem> resolve_params(const NodeTypeInfo& info, const std::string& node,
                                         ParamValues& values,
                                         const std::vector<std::string>& failed_before = {});

/// The one emit check of the scheduler and the test harness: "" when `packet` may leave on
/// output `output` of a node declared by `decl` (registered output types in `types`, nullopt for
/// outputs whose type follows an input), else the error message.
std::string emit_problem(const NodeDecl& decl,
                         const std::vector<std::optional<std::type_index>>& types, int output,
                         const Packet& packet);
/// The registered C++ type of each output of `decl` (nullopt: same_type_as or unregistered).
std::vector<std::optional<std::type_index>> output_types(const NodeDecl& decl);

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

/// Node types declare themselves in one of two forms:
///   struct Ports {...}; static Ports declare(NodeDecl&, const Params&); NodeT(const Params&,
///   Ports) static void declare(NodeDecl&); explicit NodeT(const Params&)   (ports fixed, read by
///   name)
template <class NodeT>
struct NodeRegistration {
  using P = typename NodeT::Params;
  static constexpr bool kTyped = requires(NodeDecl & d, const P& p) { NodeT::declare(d, p); };

  NodeRegistration() {
    NodeTypeInfo info;
    info.name = NodeT::kType;
    info.params = describe_params<P>();
    info.declare = [](const ParamValues& values) {
      NodeDecl d;
      (void)NodeT::declare(d, assign_params<P>(values));
      return d;
    };
    ParamValues defaults;
    for (const auto& p : info.params) defaults[p.name] = p.default_value;
    info.decl = info.declare(defaults);
    info.validate = [](const ParamValues& values) -> std::string {
      if constexpr (requires(const P& p) { p.validate(); }) {
        return assign_params<P>(values).validate();
      } else {
        (void)values;
        return std::string();
      }
    };
    info.create = [](const ParamValues& values) -> std::unique_ptr<Node> {
      P p = assign_params<P>(values);
      NodeDecl d;  // the same declaration the loader checked: the handles' indices match it
      auto ports = NodeT::declare(d, p);
      return std::make_unique<NodeT>(p, std::move(ports));
    };
    NodeRegistry::instance().add(std::move(info));
  }
};

// __COUNTER__, not __LINE__: the names stay unique when several files compile as one unity unit.
#define AFFORDFLOW_REGISTER_NODE(NodeT) \
  static const ::affordflow::NodeRegistration<NodeT> AFFORDFLOW_CONCAT(af_node_reg_, __COUNTER__) {}

}  // namespace affordflow
