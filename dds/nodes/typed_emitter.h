// The DDS sources choose their output by a `type` parameter at run time: an Emitter sends a
// decoded packet through the typed handle of the output whose port type has that name.
#pragma once

#include <functional>
#include <string>
#include <utility>

#include "affordflow/engine/node.h"

namespace affordflow::dds {

using Emitter = std::function<void(ProcessContext&, Packet)>;

/// The emitter of whichever of `ports` carries port type `type`; empty when none does.
template <class... T>
Emitter emitter_for(const std::string& type, OutputPort<T>... ports) {
  Emitter out;
  ((type == PortType<T>::name
        ? void(out = [ports](ProcessContext& ctx,
                             Packet packet) { ctx.emit(ports, std::move(packet)); })
        : void()),
   ...);
  return out;
}

}  // namespace affordflow::dds
