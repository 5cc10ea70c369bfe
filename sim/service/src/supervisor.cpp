// `affordflow sim serve`: one server in this process, or one per forked worker process.
#include "affordflow/sim_service/server.h"
#include "common.h"

namespace affordflow::sim_service {

using namespace detail;
namespace {

int serve_one(const SimServerOptions& options, const std::atomic<bool>* stop) {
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

}  // namespace

int serve_simulator(const SimServerOptions& options, int workers, const std::atomic<bool>* stop) {
  if (workers < 1) {
    std::fprintf(stderr, "error: sim serve: --workers must be >= 1\n");
    return 1;
  }
  install_stop_handlers();
  const std::string base = options.name.empty() ? default_server_name() : options.name;
  if (workers == 1) {
    SimServerOptions o = options;
    o.name = base;
    return serve_one(o, stop);
  }
  // One process per worker (the simulator serialises its steps within a process). Fork before
  // this process creates any DDS entity: a forked child must not inherit Fast DDS's threads.
  std::vector<pid_t> children;
  for (int k = 0; k < workers; ++k) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::perror("sim serve: fork");
      for (pid_t c : children) ::kill(c, SIGTERM);
      break;
    }
    if (pid == 0) {
      SimServerOptions o = options;
      o.name = base + "/" + std::to_string(k);
      std::fflush(nullptr);
      ::_exit(serve_one(o, stop));
    }
    children.push_back(pid);
  }
  int code = children.size() == static_cast<size_t>(workers) ? 0 : 1;
  std::set<pid_t> running(children.begin(), children.end());
  bool stopping = false;
  while (!running.empty()) {
    if (!stopping && stop_asked(stop)) {
      stopping = true;
      for (pid_t c : running) ::kill(c, SIGTERM);
    }
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, WNOHANG);
    if (pid > 0 && running.erase(pid)) {
      const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
      if (!clean) {
        code = 1;
        if (WIFSIGNALED(st))
          std::fprintf(stderr, "sim serve: worker pid %d killed by signal %d\n",
                       static_cast<int>(pid), WTERMSIG(st));
        else
          std::fprintf(stderr, "sim serve: worker pid %d exited with %d\n", static_cast<int>(pid),
                       WIFEXITED(st) ? WEXITSTATUS(st) : -1);
      }
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return code;
}

}  // namespace affordflow::sim_service
