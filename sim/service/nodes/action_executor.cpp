// Action selection on simulator servers: the action executor "sim_dds" of the learning nodes does
// what "sim" does (the requested drag or pull with the named tool in the request's grasp, object
// placement from the request's seed, the tooltip the dataset says its gathering aimed;
// infeasible = effect 0), through the simulator service's
// client on the domain of AFFORDFLOW_DDS_DOMAIN (affordflow run --dds-domain). The executor is
// called one action at a time, so one server at a time works for it.
#include <memory>
#include <optional>
#include <stdexcept>

#include "affordflow/sim_service/client.h"
#include "learning/evaluation.h"

namespace affordflow::sim_service {
namespace {

learning::ActionExecutor dds_executor(const AffordanceDataset& ds) {
  const std::string action = ds.action;
  if (action != "drag" && action != "pull")
    throw std::invalid_argument("executor sim_dds: action '" + action +
                                "' is not one the simulator executes (drag, pull)");
  Status s;
  std::shared_ptr<SimClient> client = SimClient::create(sim::RemoteOptions{}, &s);
  if (!client) throw std::runtime_error("executor sim_dds: " + s.message());
  return [client, action, aims = ds.aims](const learning::ActionRequest& req) {
    std::optional<Eigen::Vector3d> aim;
    auto a = aims.find({req.pose.tool, req.pose.phi_deg, req.pose.delta_cm});
    if (a != aims.end()) aim = a->second;
    const sim::ActionResult r = client->wait(
        client->submit(sim::remote_action(req.pose.tool, {req.pose.phi_deg, req.pose.delta_cm},
                                          action, req.action_value, req.seed, aim)));
    return r.feasible ? r.effect_m : 0.0;
  };
}

const bool kActionExecutorRegistered = [] {
  learning::register_action_executor("sim_dds", dds_executor);
  return true;
}();

}  // namespace
}  // namespace affordflow::sim_service
