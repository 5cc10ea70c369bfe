// Actions executed outside this process (simulator servers, `affordflow sim serve`). The sim
// area only defines the interface and a registry; the DDS area registers the "dds" executor, so
// the simulator's nodes need no DDS code and build without it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {

/// One action of a built-in tool held in a grasp (what sim::drag / sim::pull take), or of a
/// tool (or "hand", hand_pusher()) on a table scene (what sim::drag_on_table takes).
struct RemoteAction {
  std::string tool;
  Grasp grasp;
  std::string action;  ///< drag (value: theta_deg), pull (value: alpha_cm), table_drag (theta)
  double value = 0;
  uint64_t seed = 0;
  std::optional<Eigen::Vector3d> aim_tooltip_hand;  ///< WorldConfig::aim_tooltip_hand
  // table_drag only:
  std::vector<TableObject> scene = {};
  size_t target = 0;
  Eigen::Vector2d tip_start = Eigen::Vector2d::Zero();
  double length_m = 0.15;
};

/// A drag or pull of a built-in tool (the experiment's one-cube actions).
inline RemoteAction remote_action(std::string tool, const Grasp& grasp, std::string action,
                                  double value, uint64_t seed,
                                  std::optional<Eigen::Vector3d> aim_tooltip_hand) {
  RemoteAction a;
  a.tool = std::move(tool);
  a.grasp = grasp;
  a.action = std::move(action);
  a.value = value;
  a.seed = seed;
  a.aim_tooltip_hand = aim_tooltip_hand;
  return a;
}

struct RemoteOptions {
  int domain = -1;      ///< DDS domain; -1 = AFFORDFLOW_DDS_DOMAIN, else 0
  std::string profile;  ///< DDS participant profile; "" = AFFORDFLOW_DDS_PROFILE, else local
  int window = 0;       ///< requests in flight per server worker; 0 = the executor's default
  double server_timeout_s = 2.0;  ///< a server silent this long is dead: its work is re-sent
  double wait_servers_s = 30.0;   ///< with no live server this long, pending actions fail
};

/// Runs actions somewhere else, many at once. Thread-safe.
class RemoteExecutor {
 public:
  virtual ~RemoteExecutor() = default;
  /// Queues an action and returns its ticket at once (the executor bounds what is in flight).
  virtual uint64_t submit(const RemoteAction& action) = 0;
  /// Blocks until the ticket's result arrived (each ticket once). Throws std::runtime_error when
  /// the action cannot be executed (a server's error, no server for wait_servers_s).
  virtual ActionResult wait(uint64_t ticket) = 0;
  /// The same for a table_drag ticket: the target's result and every object afterwards.
  virtual TableActionResult wait_table(uint64_t ticket) = 0;
  /// One line of counters (sent, re-sent, duplicates dropped, ...), for logs.
  virtual std::string summary() const = 0;
};

using RemoteExecutorFactory =
    std::function<std::unique_ptr<RemoteExecutor>(const RemoteOptions& options)>;

namespace detail {
inline std::map<std::string, RemoteExecutorFactory>& remote_executors() {
  static std::map<std::string, RemoteExecutorFactory> m;
  return m;
}
inline std::mutex& remote_executors_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace detail

inline void register_remote_executor(const std::string& kind, RemoteExecutorFactory factory) {
  std::lock_guard lock(detail::remote_executors_mutex());
  detail::remote_executors()[kind] = std::move(factory);
}

/// Throws std::invalid_argument for a kind nobody registered (e.g. a build without DDS), and
/// whatever the factory throws (e.g. no participant).
inline std::unique_ptr<RemoteExecutor> make_remote_executor(const std::string& kind,
                                                            const RemoteOptions& options) {
  RemoteExecutorFactory f;
  {
    std::lock_guard lock(detail::remote_executors_mutex());
    auto it = detail::remote_executors().find(kind);
    if (it == detail::remote_executors().end())
      throw std::invalid_argument("no remote simulator executor '" + kind +
                                  "' in this build (the DDS area registers 'dds')");
    f = it->second;
  }
  return f(options);
}

}  // namespace affordflow::sim
