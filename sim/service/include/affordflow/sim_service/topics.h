// The simulator as a DDS service (`affordflow sim serve`): its topics and protocol.
//
// Topics (reliable, transient-local, keep-last 1024; affordflow_msgs, schemas/affordflow_msgs.idl):
//   rt/affordflow/sim/request  ActionRequest     client -> the server named in the request
//   rt/affordflow/sim/result   ActionResult      server -> clients (each keeps its own ids)
//   rt/affordflow/sim/servers  SimServerStatus   every server's heartbeat, 4 per second
//
// Servers are stateless and the simulator is deterministic, so a request gives the same answer
// from any server: the client sends each request to a live server with room in its window,
// re-sends the requests of a server it has not heard from for server_timeout_s to another (same
// correlation id), keeps the first answer per id and drops the others (counted). Malformed
// samples, requests for other servers and answers to other clients are dropped and counted.
#pragma once

namespace affordflow::sim_service {

inline constexpr const char* kSimRequestTopic = "rt/affordflow/sim/request";
inline constexpr const char* kSimResultTopic = "rt/affordflow/sim/result";
inline constexpr const char* kSimStatusTopic = "rt/affordflow/sim/servers";

}  // namespace affordflow::sim_service
