// Registry of the C++ types that may travel on ports, by name ("PointCloud", "Record", ...).
// The loader checks edges by these names; the scheduler checks emitted packets against them.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <typeindex>
#include <vector>

#include "affordflow/engine/port_type_names.h"

namespace affordflow {

struct PortTypeInfo {
  std::string name;
  std::string doc;
  std::type_index type = std::type_index(typeid(void));
};

/// The name "any" is reserved: an input of type any accepts every type.
inline constexpr const char* kAnyType = "any";

class PortTypeRegistry {
 public:
  static PortTypeRegistry& instance();
  void add(PortTypeInfo info);
  const PortTypeInfo* find(const std::string& name) const;
  const PortTypeInfo* find(std::type_index type) const;
  std::vector<const PortTypeInfo*> all() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, PortTypeInfo> by_name_;
};

template <class T>
struct PortTypeRegistration {
  PortTypeRegistration(const char* name, const char* doc) {
    PortTypeRegistry::instance().add({name, doc, std::type_index(typeid(T))});
  }
};

#define AFFORDFLOW_CONCAT_INNER(a, b) a##b
#define AFFORDFLOW_CONCAT(a, b) AFFORDFLOW_CONCAT_INNER(a, b)

/// Registers C++ type T under NAME (a string literal, PortType<T>::name) at static-initialisation
/// time.
#define AFFORDFLOW_REGISTER_PORT_TYPE(T, NAME, DOC)                                   \
  static_assert(std::string_view(::affordflow::PortType<T>::name) == NAME,            \
                "a port type registers under its PortType<T>::name");                 \
  static const ::affordflow::PortTypeRegistration<T> AFFORDFLOW_CONCAT(af_port_type_, \
                                                                       __COUNTER__)(NAME, DOC)

}  // namespace affordflow
