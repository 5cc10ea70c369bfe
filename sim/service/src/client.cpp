// The simulator service's client: a sim::RemoteExecutor over the live servers of one domain.
#include <spdlog/spdlog.h>

#include "affordflow/sim_service/client.h"
#include "affordflow/sim_service/topics.h"
#include "common.h"

namespace affordflow::sim_service {

using namespace detail;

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
    std::vector<double> scene_after;  // table_drag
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
      p.scene_after = m.scene_after();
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
    r.tilt_deg(p.action.grasp.tilt_deg);
    r.action(p.action.action);
    r.param(p.action.value);
    r.seed(p.action.seed);
    r.aim(p.action.aim_tooltip_hand.has_value());
    if (p.action.aim_tooltip_hand) {
      r.aim_x_m(p.action.aim_tooltip_hand->x());
      r.aim_y_m(p.action.aim_tooltip_hand->y());
      r.aim_z_m(p.action.aim_tooltip_hand->z());
    }
    if (p.action.action == "table_drag") {
      std::vector<double> scene;
      for (const sim::TableObject& o : p.action.scene) sim::append_table_object(o, scene);
      r.scene(std::move(scene));
      r.target(static_cast<uint32_t>(p.action.target));
      r.start_x_m(p.action.tip_start.x());
      r.start_y_m(p.action.tip_start.y());
      r.length_m(p.action.length_m);
    }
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
  ServiceTopics topics;
  if (!make_service_topics(p, &topics, status)) return nullptr;
  fdds::Topic* req_topic = topics.requests;
  fdds::Topic* res_topic = topics.results;
  fdds::Topic* st_topic = topics.status;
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
    std::string which = !impl->requests  ? std::string("the writer of ") + kSimRequestTopic
                        : !impl->results ? std::string("the reader of ") + kSimResultTopic
                                         : std::string("the reader of ") + kSimStatusTopic;
    std::string why = "cannot create the simulator client's DDS endpoints (" + which + ")";
    if (p.profile() == "secure")
      why +=
          ": with the secure profile, the identity's permissions may not allow it (Fast DDS's "
          "log above names the topic)";
    *status = Status::Error(why);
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

sim::TableActionResult SimClient::wait_table(uint64_t ticket) {
  std::vector<double> after;
  size_t objects = 0;
  {
    std::lock_guard lock(impl_->mu);
    auto it = impl_->pending.find(ticket);
    if (it == impl_->pending.end())
      throw std::runtime_error("sim client: unknown ticket " + std::to_string(ticket));
    if (it->second.action.action != "table_drag")
      throw std::runtime_error("sim client: ticket " + std::to_string(ticket) +
                               " is not a table_drag");
    objects = it->second.action.scene.size();
  }
  std::unique_lock lock(impl_->mu);
  auto it = impl_->pending.find(ticket);
  impl_->done_cv.wait(lock, [&] { return it->second.done; });
  Impl::Pending p = std::move(it->second);
  impl_->pending.erase(it);
  if (!p.error.empty()) throw std::runtime_error(p.error);
  if (p.scene_after.size() != objects * sim::kTableObjectValues)
    throw std::runtime_error("simulator server: a table_drag result of " +
                             std::to_string(p.scene_after.size()) + " values for " +
                             std::to_string(objects) + " objects");
  sim::TableActionResult r;
  r.target = std::move(p.result);
  for (size_t i = 0; i < objects; ++i)
    r.after.push_back(sim::table_object_from(p.scene_after.data() + i * sim::kTableObjectValues));
  const Eigen::Vector3d end = r.after[p.action.target].centre(sim::WorldConfig{}.table_z);
  r.target.object_end = end;
  return r;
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

}  // namespace affordflow::sim_service
