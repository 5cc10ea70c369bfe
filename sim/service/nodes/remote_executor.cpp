// Registers the simulator service's client as the "dds" remote executor of the simulator's nodes
// (sim_action_trials executor: dds).
#include <stdexcept>

#include "affordflow/sim/remote.h"
#include "affordflow/sim_service/client.h"

namespace affordflow::sim_service {
namespace {

const bool kRegistered = [] {
  sim::register_remote_executor(
      "dds", [](const sim::RemoteOptions& options) -> std::unique_ptr<sim::RemoteExecutor> {
        Status s;
        std::unique_ptr<SimClient> client = SimClient::create(options, &s);
        if (!client) throw std::runtime_error(s.message());
        return client;
      });
  return true;
}();

}  // namespace
}  // namespace affordflow::sim_service
