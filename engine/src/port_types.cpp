#include "affordflow/engine/port_types.h"

namespace affordflow {

PortTypeRegistry& PortTypeRegistry::instance() {
  static PortTypeRegistry registry;
  return registry;
}

void PortTypeRegistry::add(PortTypeInfo info) {
  std::lock_guard lock(mutex_);
  auto name = info.name;
  by_name_.insert_or_assign(name, std::move(info));
}

const PortTypeInfo* PortTypeRegistry::find(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : &it->second;
}

const PortTypeInfo* PortTypeRegistry::find(std::type_index type) const {
  std::lock_guard lock(mutex_);
  for (const auto& [name, info] : by_name_)
    if (info.type == type) return &info;
  return nullptr;
}

std::vector<const PortTypeInfo*> PortTypeRegistry::all() const {
  std::lock_guard lock(mutex_);
  std::vector<const PortTypeInfo*> out;
  for (const auto& [name, info] : by_name_) out.push_back(&info);
  return out;
}

}  // namespace affordflow
