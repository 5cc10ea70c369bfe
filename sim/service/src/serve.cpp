// `affordflow sim serve`: one server in this process until SIGINT/SIGTERM (several workers are
// several such processes under the CLI's process supervisor).
#include "affordflow/sim_service/server.h"
#include "common.h"

namespace affordflow::sim_service {

using namespace detail;
int serve_simulator(const SimServerOptions& given, const std::atomic<bool>* stop) {
  install_stop_handlers();
  SimServerOptions options = given;
  if (options.name.empty()) options.name = default_server_name();
  Status s;
  auto server = SimServer::start(options, &s);
  if (!server) {
    std::fprintf(stderr, "error: sim serve: %s\n", s.message().c_str());
    return 1;
  }
  int domain = 0;
  resolve_domain(options.domain, &domain);
  std::fprintf(stderr, "sim serve: server %s on DDS domain %d (profile %s), pid %d\n",
               server->name().c_str(), domain, resolve_profile(options.profile).c_str(),
               static_cast<int>(::getpid()));
  while (!stop_asked(stop)) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const SimServerStats st = server->stats();
  std::fprintf(stderr,
               "sim serve: server %s stops: %llu served (%llu errors), %llu malformed, %llu for "
               "other servers\n",
               server->name().c_str(), static_cast<unsigned long long>(st.served),
               static_cast<unsigned long long>(st.errors),
               static_cast<unsigned long long>(st.malformed),
               static_cast<unsigned long long>(st.others));
  return 0;
}

}  // namespace affordflow::sim_service
