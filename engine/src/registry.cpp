#include "affordflow/engine/registry.h"

#include <set>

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

std::vector<std::string> NodeRegistry::check() const {
  std::vector<std::string> problems;
  const auto& types = PortTypeRegistry::instance();
  for (const NodeTypeInfo* info : all()) {
    const auto& d = info->decl;
    std::set<std::string> names;
    for (const auto& in : d.inputs()) {
      if (!names.insert(in.name).second)
        problems.push_back(info->name + ": port '" + in.name + "' declared twice");
      if (in.type != kAnyType && !types.find(in.type))
        problems.push_back(info->name + "." + in.name + ": unregistered port type '" + in.type +
                           "'");
    }
    bool any_collect = false, all_collect = true;
    for (const auto& in : d.inputs()) {
      any_collect = any_collect || in.collect;
      all_collect = all_collect && in.collect;
    }
    if (any_collect && !all_collect)
      problems.push_back(info->name + ": mixes collect and streaming inputs");
    for (const auto& out : d.outputs()) {
      if (!names.insert(out.name).second)
        problems.push_back(info->name + ": port '" + out.name + "' declared twice");
      if (!out.same_as.empty()) {
        if (d.input_index(out.same_as) < 0)
          problems.push_back(info->name + "." + out.name + ": same_as names no input '" +
                             out.same_as + "'");
      } else if (!types.find(out.type)) {
        problems.push_back(info->name + "." + out.name + ": unregistered port type '" + out.type +
                           "'");
      }
      if (!out.contract.frame_param.empty() && !info->find_param(out.contract.frame_param))
        problems.push_back(info->name + "." + out.name + ": frame parameter '" +
                           out.contract.frame_param + "' is not a parameter");
    }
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

ParamValues with_defaults(const NodeTypeInfo& info, ParamValues given) {
  for (const auto& p : info.params)
    if (!given.count(p.name)) given.emplace(p.name, p.default_value);
  return given;
}

}  // namespace affordflow
