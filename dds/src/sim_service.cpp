#include "affordflow/dds/sim_service.h"

#include <spdlog/spdlog.h>
#include <unistd.h>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "affordflow_msgsPubSubTypes.h"

namespace affordflow::dds {

namespace {

using Clock = std::chrono::steady_clock;
namespace msg = affordflow_msgs::msg;

constexpr int32_t kDepth = 1024;  // history of the request and result topics
/// A request unanswered this long by a server that still sends heartbeats is sent again (a
/// backstop: requests are reliable, and a window's worth of actions takes well under a second).
constexpr std::chrono::seconds kRequestTimeout{15};

/// The generated type support with a deserialize() that never throws (fastcdr throws e.g. for a
/// boolean byte other than 0/1) and counts what it drops. The service's messages hold strings and
/// scalars only, whose lengths fastcdr checks against the payload.
template <class PubSub>
class GuardedPubSub : public PubSub {
 public:
  explicit GuardedPubSub(FailureCounter failures) : failures_(std::move(failures)) {}
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSub::deserialize(payload, data);
    } catch (...) {
      ok = false;
    }
    if (!ok && failures_) failures_->fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

 private:
  FailureCounter failures_;
};

template <class PubSub>
std::string type_name() {
  PubSub probe;
  return probe.getName();
}

template <class PubSub>
fdds::Topic* service_topic(Participant& p, const char* name, Status* status) {
  fdds::Topic* t = p.topic(
      name, type_name<PubSub>(),
      [](FailureCounter c) { return fdds::TypeSupport(new GuardedPubSub<PubSub>(std::move(c))); },
      status);
  if (t) p.expect(name, type_name<PubSub>());
  return t;
}

template <class Qos>
void work_qos(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  // Transient-local: an endpoint matched a moment after a sample was written still gets it
  // (a client may hear a server's heartbeat before its request writer matched the server).
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kDepth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples = kDepth;
  q.resource_limits().max_samples_per_instance = kDepth;
}

template <class Qos>
void status_qos(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 16;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "host";
  return buf;
}

std::string default_server_name() {
  return host_name() + ":" + std::to_string(::getpid());
}

/// Empty when the request can be executed, else why not.
std::string check_request(const msg::ActionRequest& r) {
  if (r.action() != "drag" && r.action() != "pull")
    return "action '" + r.action() + "' is not drag or pull";
  if (!std::isfinite(r.phi_deg()) || std::abs(r.phi_deg()) > 180)
    return "phi_deg outside -180..180";
  if (!std::isfinite(r.delta_cm()) || std::abs(r.delta_cm()) > 10)
    return "delta_cm outside -10..10";
  if (!std::isfinite(r.param()) || std::abs(r.param()) > 1e6) return "param is not finite";
  if (r.action() == "pull" && std::abs(r.param()) > 20) return "pull alpha_cm outside -20..20";
  return "";
}

template <class Entity>
void delete_reader(Participant& p, Entity*& r) {
  if (!r) return;
  r->set_listener(nullptr);
  p.subscriber()->delete_datareader(r);
  r = nullptr;
}

template <class Entity>
void delete_writer(Participant& p, Entity*& w) {
  if (!w) return;
  p.publisher()->delete_datawriter(w);
  w = nullptr;
}

std::atomic<bool> g_signalled{false};
void on_stop_signal(int) {
  g_signalled.store(true);
}

void install_stop_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool stop_asked(const std::atomic<bool>* stop) {
  return g_signalled.load() || (stop && stop->load());
}

}  // namespace

// --- server ---------------------------------------------------------------------------------

struct SimServer::Impl {
  SimServerOptions options;
  std::string name;
  std::shared_ptr<Participant> participant;
  std::string request_type;
  fdds::DataReader* requests = nullptr;
  fdds::DataWriter* results = nullptr;
  fdds::DataWriter* status = nullptr;
  std::thread thread;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> served{0}, errors{0}, others{0};

  ~Impl() {
    stop.store(true);
    if (thread.joinable()) thread.join();
    if (participant) {
      delete_reader(*participant, requests);
      delete_writer(*participant, results);
      delete_writer(*participant, status);
    }
  }

  void heartbeat(bool stopping) {
    msg::SimServerStatus s;
    s.server(name);
    s.workers(1);
    s.served(served.load());
    s.dropped(errors.load() + participant->undecodable(request_type));
    s.stopping(stopping);
    status->write(&s);
  }

  void handle(const msg::ActionRequest& req) {
    if (req.server() != name) {
      others.fetch_add(1);
      return;
    }
    msg::ActionResult res;
    res.correlation_id(req.correlation_id());
    res.server(name);
    std::string error = req.correlation_id().empty() ? "empty correlation_id" : check_request(req);
    if (error.empty()) {
      try {
        // "name" or "name#fingerprint": the client's tool must be the server's.
        const std::string& spec = req.tool();
        const size_t hash = spec.find('#');
        const std::string tool_name = spec.substr(0, hash);
        const std::shared_ptr<const sim::ToolModel> tool = sim::find_tool(tool_name);
        if (hash != std::string::npos) {
          const std::string mine = sim::tool_fingerprint(*tool);
          if (spec.compare(hash + 1, std::string::npos, mine) != 0)
            throw std::runtime_error(
                "tool '" + tool_name + "' of this server (" + tool->source + ", fingerprint " +
                mine + ") is not the client's (" + spec.substr(hash + 1) +
                "): start the server with --tools and the client's tool files");
        }
        const sim::Grasp g{req.phi_deg(), req.delta_cm()};
        const sim::ActionResult r = req.action() == "drag"
                                        ? sim::drag(*tool, g, req.param(), req.seed())
                                        : sim::pull(*tool, g, req.param(), req.seed());
        res.feasible(r.feasible);
        res.reason(r.reason);
        res.effect_m(r.effect_m);
        res.dx_m(r.dx_m);
        res.dy_m(r.dy_m);
        res.direction_deg(r.direction_deg);
        res.rotation_deg(r.rotation_deg);
        res.touched(r.touched);
        res.object_x_m(r.object_start.x());
        res.object_y_m(r.object_start.y());
        res.object_z_m(r.object_start.z());
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    if (!error.empty()) {
      errors.fetch_add(1);
      res.feasible(false);
      res.error(error);
      spdlog::warn("sim server {}: request {}: {}", name, req.correlation_id(), error);
    }
    served.fetch_add(1);  // before the write: a client that has the answer sees it counted
    if (!results->write(&res))
      spdlog::error("sim server {}: cannot write the result of {}", name, req.correlation_id());
  }

  void run() {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.heartbeat_s));
    auto next_beat = Clock::now();
    while (!stop.load()) {
      if (Clock::now() >= next_beat) {
        heartbeat(false);
        next_beat = Clock::now() + period;
      }
      msg::ActionRequest req;
      fdds::SampleInfo info;
      if (requests->take_next_sample(&req, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) handle(req);
        continue;
      }
      requests->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000u));
    }
    heartbeat(true);
    status->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  }
};

SimServer::SimServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimServer::~SimServer() = default;
const std::string& SimServer::name() const {
  return impl_->name;
}

SimServerStats SimServer::stats() const {
  SimServerStats s;
  s.served = impl_->served.load();
  s.errors = impl_->errors.load();
  s.others = impl_->others.load();
  s.malformed = impl_->participant->undecodable(impl_->request_type);
  return s;
}

std::unique_ptr<SimServer> SimServer::start(const SimServerOptions& options, Status* status) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->name = options.name.empty() ? default_server_name() : options.name;
  if (!(options.heartbeat_s > 0) || options.heartbeat_s > 60) {
    *status = Status::Error("heartbeat period must be in (0, 60] s");
    return nullptr;
  }
  impl->participant = Participant::create({options.domain, options.profile}, status);
  if (!impl->participant) return nullptr;
  Participant& p = *impl->participant;
  fdds::Topic* req_topic = service_topic<msg::ActionRequestPubSubType>(p, kSimRequestTopic, status);
  if (!req_topic) return nullptr;
  fdds::Topic* res_topic = service_topic<msg::ActionResultPubSubType>(p, kSimResultTopic, status);
  if (!res_topic) return nullptr;
  fdds::Topic* st_topic = service_topic<msg::SimServerStatusPubSubType>(p, kSimStatusTopic, status);
  if (!st_topic) return nullptr;
  impl->request_type = type_name<msg::ActionRequestPubSubType>();

  fdds::DataReaderQos rq = p.subscriber()->get_default_datareader_qos();
  work_qos(rq);
  impl->requests = p.subscriber()->create_datareader(req_topic, rq);
  fdds::DataWriterQos wq = p.publisher()->get_default_datawriter_qos();
  work_qos(wq);
  impl->results = p.publisher()->create_datawriter(res_topic, wq);
  fdds::DataWriterQos sq = p.publisher()->get_default_datawriter_qos();
  status_qos(sq);
  impl->status = p.publisher()->create_datawriter(st_topic, sq);
  if (!impl->requests || !impl->results || !impl->status) {
    *status = Status::Error("cannot create the simulator service's DDS endpoints");
    return nullptr;
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->run(); });
  *status = Status::Ok();
  return std::unique_ptr<SimServer>(new SimServer(std::move(impl)));
}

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

// --- client ---------------------------------------------------------------------------------

struct SimClient::Impl {
  class Listener : public fdds::DataReaderListener {
   public:
    Listener(Impl* owner, bool results) : owner_(owner), results_(results) {}
    void on_data_available(fdds::DataReader* reader) override {
      if (results_)
        owner_->take_results(reader);
      else
        owner_->take_status(reader);
    }

   private:
    Impl* owner_;
    bool results_;
  };

  struct Pending {
    sim::RemoteAction action;
    std::string server;  // where it is in flight ("" when queued)
    Clock::time_point sent;
    int sends = 0;
    bool done = false;
    sim::ActionResult result;
    std::string error;
  };
  struct Server {
    Clock::time_point last_seen;
    uint32_t workers = 1;
    bool stopping = false;
    bool alive = false;
    size_t in_flight = 0;
  };

  sim::RemoteOptions options;
  int window = SimClient::kDefaultWindow;
  int domain = 0;
  std::shared_ptr<Participant> participant;
  std::string result_type, status_type;
  fdds::DataWriter* requests = nullptr;
  fdds::DataReader* results = nullptr;
  fdds::DataReader* status = nullptr;
  Listener result_listener{this, true}, status_listener{this, false};
  std::string prefix;  // of this client's correlation ids

  mutable std::mutex mu;
  std::condition_variable work_cv, done_cv;
  std::map<uint64_t, Pending> pending;
  std::deque<uint64_t> queue;  // waiting to be sent
  std::set<uint64_t> in_flight;
  std::map<std::string, Server> servers;
  uint64_t next_ticket = 1;
  bool waiting = false;  // there is work but no live server, since waiting_since
  Clock::time_point waiting_since;
  SimClientStats st;
  bool stop = false;
  std::thread dispatcher;

  ~Impl() {
    {
      std::lock_guard lock(mu);
      stop = true;
    }
    work_cv.notify_all();
    if (dispatcher.joinable()) dispatcher.join();
    if (participant) {
      delete_reader(*participant, results);
      delete_reader(*participant, status);
      delete_writer(*participant, requests);
    }
  }

  void take_results(fdds::DataReader* reader) {
    msg::ActionResult m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mu);
      on_result(m);
    }
  }

  void on_result(const msg::ActionResult& m) {
    const std::string& id = m.correlation_id();
    uint64_t ticket = 0;
    if (id.size() <= prefix.size() || id.compare(0, prefix.size(), prefix) != 0 ||
        std::from_chars(id.data() + prefix.size(), id.data() + id.size(), ticket).ptr !=
            id.data() + id.size()) {
      ++st.foreign;
      return;
    }
    auto it = pending.find(ticket);
    if (it == pending.end() || it->second.done) {
      ++st.duplicates;
      return;
    }
    Pending& p = it->second;
    if (in_flight.erase(ticket)) {
      auto s = servers.find(p.server);
      if (s != servers.end() && s->second.in_flight > 0) --s->second.in_flight;
    } else {
      // Re-queued after its server went silent, and answered before the re-send.
      auto q = std::find(queue.begin(), queue.end(), ticket);
      if (q != queue.end()) queue.erase(q);
    }
    p.done = true;
    ++st.results;
    if (!m.error().empty()) {
      p.error = "simulator server " + m.server() + ": " + m.error();
    } else {
      sim::ActionResult& r = p.result;
      r.feasible = m.feasible();
      r.reason = m.reason();
      r.effect_m = m.effect_m();
      r.dx_m = m.dx_m();
      r.dy_m = m.dy_m();
      r.direction_deg = m.direction_deg();
      r.rotation_deg = m.rotation_deg();
      r.touched = m.touched();
      r.object_start = Eigen::Vector3d(m.object_x_m(), m.object_y_m(), m.object_z_m());
    }
    done_cv.notify_all();
    work_cv.notify_one();
  }

  void take_status(fdds::DataReader* reader) {
    msg::SimServerStatus m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || m.server().empty()) continue;
      std::lock_guard lock(mu);
      auto [it, fresh] = servers.try_emplace(m.server());
      Server& s = it->second;
      if (fresh || !s.alive)
        spdlog::info("sim client: server {} {}", m.server(), m.stopping() ? "stopping" : "alive");
      s.last_seen = Clock::now();
      s.workers = std::max<uint32_t>(1, std::min<uint32_t>(m.workers(), 1024));
      s.stopping = m.stopping();
      work_cv.notify_one();
    }
  }

  /// The fingerprint of a tool this process knows by name (cached; the servers check it).
  std::string fingerprint_of(const std::string& tool) const {
    std::lock_guard<std::mutex> lock(fingerprint_mutex);
    auto it = fingerprints.find(tool);
    if (it == fingerprints.end()) {
      std::string fp;
      try {
        fp = sim::tool_fingerprint(*sim::find_tool(tool));
      } catch (const std::exception&) {
        // Unknown here too: the request goes by name and the server says what it knows.
      }
      it = fingerprints.emplace(tool, fp).first;
    }
    return it->second;
  }
  mutable std::mutex fingerprint_mutex;
  mutable std::map<std::string, std::string> fingerprints;

  msg::ActionRequest request(uint64_t ticket, const Pending& p) const {
    msg::ActionRequest r;
    r.correlation_id(prefix + std::to_string(ticket));
    r.server(p.server);
    const std::string fp = fingerprint_of(p.action.tool);
    r.tool(fp.empty() ? p.action.tool : p.action.tool + "#" + fp);
    r.phi_deg(p.action.grasp.phi_deg);
    r.delta_cm(p.action.grasp.delta_cm);
    r.action(p.action.action);
    r.param(p.action.value);
    r.seed(p.action.seed);
    return r;
  }

  void fail_queued(const std::string& why) {
    for (uint64_t t : queue) {
      Pending& p = pending[t];
      p.done = true;
      p.error = why;
    }
    queue.clear();
    done_cv.notify_all();
  }

  void run() {
    const auto timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.server_timeout_s));
    const auto wait_servers = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.wait_servers_s));
    std::unique_lock lock(mu);
    while (!stop) {
      const auto now = Clock::now();
      bool any_alive = false;
      for (auto& [name, s] : servers) {
        const bool alive = !s.stopping && now - s.last_seen <= timeout;
        if (s.alive && !alive)
          spdlog::warn("sim client: server {} {}; re-sending its {} request(s)", name,
                       s.stopping ? "is stopping" : "went silent", s.in_flight);
        s.alive = alive;
        any_alive |= alive;
      }
      // Requests of silent servers, and any unanswered for too long, go back to the queue.
      for (auto it = in_flight.begin(); it != in_flight.end();) {
        Pending& p = pending[*it];
        auto s = servers.find(p.server);
        if (s == servers.end() || !s->second.alive || now - p.sent > kRequestTimeout) {
          if (s != servers.end() && s->second.in_flight > 0) --s->second.in_flight;
          p.server.clear();
          queue.push_front(*it);
          ++st.resent;
          it = in_flight.erase(it);
        } else {
          ++it;
        }
      }
      std::vector<msg::ActionRequest> out;
      while (!queue.empty()) {
        Server* best = nullptr;
        const std::string* best_name = nullptr;
        double best_load = 0;
        for (auto& [name, s] : servers) {
          if (!s.alive || s.in_flight >= static_cast<size_t>(window) * s.workers) continue;
          const double load = static_cast<double>(s.in_flight) / s.workers;
          if (!best || load < best_load) {
            best = &s;
            best_name = &name;
            best_load = load;
          }
        }
        if (!best) break;
        const uint64_t t = queue.front();
        queue.pop_front();
        Pending& p = pending[t];
        p.server = *best_name;
        p.sent = now;
        ++p.sends;
        ++best->in_flight;
        in_flight.insert(t);
        out.push_back(request(t, p));
      }
      if (!out.empty()) {
        lock.unlock();
        size_t failed = 0;
        for (auto& r : out)
          if (!requests->write(&r)) ++failed;
        lock.lock();
        st.sent += out.size() - failed;
        if (failed)
          spdlog::warn("sim client: {} request write(s) failed; they are re-sent later", failed);
        continue;
      }
      if (!any_alive && !queue.empty()) {
        if (!waiting) {
          waiting = true;
          waiting_since = now;
        } else if (now - waiting_since > wait_servers) {
          fail_queued("no simulator server (affordflow sim serve) answered on DDS domain " +
                      std::to_string(domain) + " within " + std::to_string(options.wait_servers_s) +
                      " s");
          waiting = false;
        }
      } else {
        waiting = false;
      }
      work_cv.wait_for(lock, std::chrono::milliseconds(50));
    }
  }
};

SimClient::SimClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimClient::~SimClient() = default;

std::unique_ptr<SimClient> SimClient::create(const sim::RemoteOptions& options, Status* status) {
  if (options.window < 0 || options.window > 4096) {
    *status = Status::Error("window must be in 0..4096");
    return nullptr;
  }
  if (!(options.server_timeout_s > 0) || !(options.wait_servers_s >= 0)) {
    *status = Status::Error("server_timeout_s must be > 0 and wait_servers_s >= 0");
    return nullptr;
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->window = options.window > 0 ? options.window : kDefaultWindow;
  impl->participant = Participant::create({options.domain, options.profile}, status);
  if (!impl->participant) return nullptr;
  Participant& p = *impl->participant;
  impl->domain = p.domain();
  fdds::Topic* req_topic = service_topic<msg::ActionRequestPubSubType>(p, kSimRequestTopic, status);
  if (!req_topic) return nullptr;
  fdds::Topic* res_topic = service_topic<msg::ActionResultPubSubType>(p, kSimResultTopic, status);
  if (!res_topic) return nullptr;
  fdds::Topic* st_topic = service_topic<msg::SimServerStatusPubSubType>(p, kSimStatusTopic, status);
  if (!st_topic) return nullptr;
  impl->result_type = type_name<msg::ActionResultPubSubType>();
  impl->status_type = type_name<msg::SimServerStatusPubSubType>();

  std::random_device rd;
  char tag[32];
  std::snprintf(tag, sizeof tag, "%08x", rd());
  impl->prefix = host_name() + ":" + std::to_string(::getpid()) + ":" + tag + "/";

  fdds::DataWriterQos wq = p.publisher()->get_default_datawriter_qos();
  work_qos(wq);
  impl->requests = p.publisher()->create_datawriter(req_topic, wq);
  fdds::DataReaderQos rq = p.subscriber()->get_default_datareader_qos();
  work_qos(rq);
  impl->results = p.subscriber()->create_datareader(res_topic, rq, &impl->result_listener,
                                                    fdds::StatusMask::data_available());
  fdds::DataReaderQos sq = p.subscriber()->get_default_datareader_qos();
  status_qos(sq);
  impl->status = p.subscriber()->create_datareader(st_topic, sq, &impl->status_listener,
                                                   fdds::StatusMask::data_available());
  if (!impl->requests || !impl->results || !impl->status) {
    *status = Status::Error("cannot create the simulator client's DDS endpoints");
    return nullptr;
  }
  Impl* raw = impl.get();
  impl->dispatcher = std::thread([raw] { raw->run(); });
  *status = Status::Ok();
  return std::unique_ptr<SimClient>(new SimClient(std::move(impl)));
}

uint64_t SimClient::submit(const sim::RemoteAction& action) {
  std::lock_guard lock(impl_->mu);
  const uint64_t t = impl_->next_ticket++;
  impl_->pending[t].action = action;
  impl_->queue.push_back(t);
  impl_->work_cv.notify_one();
  return t;
}

sim::ActionResult SimClient::wait(uint64_t ticket) {
  std::unique_lock lock(impl_->mu);
  auto it = impl_->pending.find(ticket);
  if (it == impl_->pending.end())
    throw std::runtime_error("sim client: unknown ticket " + std::to_string(ticket));
  impl_->done_cv.wait(lock, [&] { return it->second.done; });
  Impl::Pending p = std::move(it->second);
  impl_->pending.erase(it);
  if (!p.error.empty()) throw std::runtime_error(p.error);
  return std::move(p.result);
}

SimClientStats SimClient::stats() const {
  SimClientStats s;
  {
    std::lock_guard lock(impl_->mu);
    s = impl_->st;
    s.servers = 0;
    for (const auto& [name, server] : impl_->servers) s.servers += server.alive ? 1 : 0;
  }
  s.malformed = impl_->participant->undecodable(impl_->result_type) +
                impl_->participant->undecodable(impl_->status_type);
  return s;
}

std::string SimClient::summary() const {
  const SimClientStats s = stats();
  return std::to_string(s.sent) + " request(s) sent (" + std::to_string(s.resent) + " re-sent), " +
         std::to_string(s.results) + " result(s), " + std::to_string(s.duplicates) +
         " duplicate(s) and " + std::to_string(s.foreign) + " foreign answer(s) dropped, " +
         std::to_string(s.malformed) + " malformed sample(s) dropped, " +
         std::to_string(s.servers) + " live server(s)";
}

}  // namespace affordflow::dds
