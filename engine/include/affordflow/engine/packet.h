// Packet: an immutable, shared value plus timestamp and sequence number.
// Fan-out copies the shared pointer, never the value.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <typeindex>
#include <typeinfo>

#include "affordflow/engine/status.h"

namespace affordflow {

struct Packet {
  std::shared_ptr<const void> data;
  std::type_index type = std::type_index(typeid(void));
  int64_t timestamp_ns = 0;  ///< stream time, nanoseconds
  uint64_t sequence = 0;     ///< per output port, assigned by the engine on emit

  bool empty() const { return data == nullptr; }

  template <class T>
  bool holds() const {
    return type == std::type_index(typeid(T));
  }

  /// The value; throws EngineBug when the packet holds another type (a node bug).
  template <class T>
  const T& get() const {
    if (!holds<T>() || !data) {
      throw EngineBug(std::string("packet holds ") + type.name() + ", asked for " +
                      typeid(T).name());
    }
    return *static_cast<const T*>(data.get());
  }

  template <class T>
  std::shared_ptr<const T> share() const {
    get<T>();  // type check
    return std::static_pointer_cast<const T>(data);
  }
};

template <class T>
Packet make_packet(std::shared_ptr<const T> value, int64_t timestamp_ns) {
  Packet p;
  p.data = std::move(value);
  p.type = std::type_index(typeid(T));
  p.timestamp_ns = timestamp_ns;
  return p;
}

template <class T>
Packet make_packet(T value, int64_t timestamp_ns) {
  return make_packet<T>(std::make_shared<const T>(std::move(value)), timestamp_ns);
}

}  // namespace affordflow
