#include "affordflow/engine/registry.h"

#include <algorithm>
#include <set>

#include "affordflow/engine/diagnostics.h"

namespace affordflow {

const ParamInfo* NodeTypeInfo::find_param(const std::string& param) const {
  for (const auto& p : params)
    if (p.name == param) return &p;
  return nullptr;
}

NodeRegistry& NodeRegistry::instance() {
  static NodeRegistry registry;
  return registry;
}

void NodeRegistry::add(NodeTypeInfo info) {
  std::lock_guard lock(mutex_);
  auto name = info.name;
  if (by_name_.count(name)) throw EngineBug("node type '" + name + "' registered twice");
  by_name_.emplace(name, std::move(info));
}

const NodeTypeInfo* NodeRegistry::find(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : &it->second;
}

std::vector<const NodeTypeInfo*> NodeRegistry::all() const {
  std::lock_guard lock(mutex_);
  std::vector<const NodeTypeInfo*> out;
  for (const auto& [name, info] : by_name_) out.push_back(&info);
  return out;
}

std::vector<std::string> check_decl(const NodeTypeInfo& info, const NodeDecl& d) {
  std::vector<std::string> problems;
  const auto& types = PortTypeRegistry::instance();
  std::set<std::string> names;
  for (const auto& in : d.inputs()) {
    if (!names.insert(in.name).second)
      problems.push_back(info.name + ": port '" + in.name + "' declared twice");
    if (in.type != kAnyType && !types.find(in.type))
      problems.push_back(info.name + "." + in.name + ": unregistered port type '" + in.type + "'");
  }
  bool any_collect = false, all_collect = true;
  for (const auto& in : d.inputs()) {
    any_collect = any_collect || in.collect;
    all_collect = all_collect && in.collect;
  }
  if (any_collect && !all_collect)
    problems.push_back(info.name + ": mixes collect and streaming inputs");
  for (const auto& out : d.outputs()) {
    if (!names.insert(out.name).second)
      problems.push_back(info.name + ": port '" + out.name + "' declared twice");
    if (!out.same_as.empty()) {
      if (d.input_index(out.same_as) < 0)
        problems.push_back(info.name + "." + out.name + ": same_as names no input '" + out.same_as +
                           "'");
    } else if (!types.find(out.type)) {
      problems.push_back(info.name + "." + out.name + ": unregistered port type '" + out.type +
                         "'");
    }
    if (!out.contract.frame_param.empty() && !info.find_param(out.contract.frame_param))
      problems.push_back(info.name + "." + out.name + ": frame parameter '" +
                         out.contract.frame_param + "' is not a parameter");
  }
  return problems;
}

std::vector<std::string> NodeRegistry::check() const {
  std::vector<std::string> problems;
  for (const NodeTypeInfo* info : all()) {
    for (auto& p : check_decl(*info, info->decl)) problems.push_back(std::move(p));
    if (!info->declare) problems.push_back(info->name + ": no declare function");
    for (const auto& p : info->params) {
      std::string err = check_param_value(p, p.default_value);
      // An empty default of a required (non_empty) string is how "must be given" is spelled.
      bool required_empty = p.kind == ParamKind::kString &&
                            std::get<std::string>(p.default_value).empty() &&
                            p.constraint.min_size.has_value();
      if (!err.empty() && !required_empty)
        problems.push_back(info->name + ": default of '" + p.name + "' " + err);
    }
  }
  return problems;
}

namespace {

std::string join_names(const std::vector<std::string>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
  return out;
}

}  // namespace

std::vector<ParamProblem> resolve_params(const NodeTypeInfo& info, const std::string& node,
                                         ParamValues& values,
                                         const std::vector<std::string>& failed_before) {
  std::vector<ParamProblem> problems;
  std::vector<std::string> names;
  for (const auto& p : info.params) names.push_back(p.name);
  const std::string who = "node '" + node + "' (" + info.name + ")";
  for (auto it = values.begin(); it != values.end();) {
    const std::string& pname = it->first;
    const ParamInfo* pi = info.find_param(pname);
    const std::string label = "node '" + node + "': parameter '" + pname + "'";
    if (!pi) {
      std::string near = nearest_name(pname, names);
      problems.push_back({pname, "unknown-param", who + " has no parameter '" + pname + "'",
                          near.empty() ? (names.empty() ? info.name + " takes no parameters"
                                                        : "parameters: " + join_names(names))
                                       : "did you mean '" + near + "'?"});
      it = values.erase(it);
      continue;
    }
    if (it->second.index() != pi->default_value.index()) {
      problems.push_back({pname, "param-type",
                          label + " must be " + std::string(param_kind_name(pi->kind)) + ", got '" +
                              param_value_text(it->second) + "'",
                          pi->doc.empty() ? "" : pi->name + ": " + pi->doc});
      it = values.erase(it);
      continue;
    }
    if (std::string err = check_param_value(*pi, it->second); !err.empty()) {
      problems.push_back(
          {pname, "param-range", label + " " + err,
           pi->constraint.one_of.empty() ? "" : "allowed: " + join_names(pi->constraint.one_of)});
      it = values.erase(it);
      continue;
    }
    ++it;
  }
  // Required parameters: a non_empty string whose default is empty must be given.
  for (const auto& p : info.params) {
    if (values.count(p.name)) continue;
    bool failed =
        std::find(failed_before.begin(), failed_before.end(), p.name) != failed_before.end();
    for (const auto& pr : problems) failed = failed || pr.param == p.name;
    if (failed) continue;
    if (!check_param_value(p, p.default_value).empty())
      problems.push_back(
          {p.name, "missing-param", who + " needs parameter '" + p.name + "'", p.doc});
  }
  values = with_defaults(info, std::move(values));
  if (problems.empty() && failed_before.empty() && info.validate) {
    if (std::string err = info.validate(values); !err.empty())
      problems.push_back({"", "param-range", who + ": " + err, ""});
  }
  return problems;
}

std::vector<std::optional<std::type_index>> output_types(const NodeDecl& decl) {
  const auto& types = PortTypeRegistry::instance();
  std::vector<std::optional<std::type_index>> out;
  for (const auto& o : decl.outputs()) {
    const PortTypeInfo* t = o.same_as.empty() ? types.find(o.type) : nullptr;
    out.push_back(t ? std::optional<std::type_index>(t->type) : std::nullopt);
  }
  return out;
}

std::string emit_problem(const NodeDecl& decl,
                         const std::vector<std::optional<std::type_index>>& types, int output,
                         const Packet& packet) {
  if (output < 0 || output >= static_cast<int>(decl.outputs().size()))
    return "emit on an output port this node does not declare";
  if (packet.empty())
    return "emit of an empty packet on output '" + decl.outputs()[output].name + "'";
  const auto& expected = types[output];
  if (expected && *expected != packet.type) {
    const auto& o = decl.outputs()[output];
    return "emitted a packet of the wrong C++ type on output '" + o.name + "' (declared " + o.type +
           ")";
  }
  return "";
}

ParamValues with_defaults(const NodeTypeInfo& info, ParamValues given) {
  for (const auto& p : info.params)
    if (!given.count(p.name)) given.emplace(p.name, p.default_value);
  return given;
}

}  // namespace affordflow
