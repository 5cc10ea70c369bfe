// One simulator server: executes the action requests addressed to it and publishes its heartbeat.
#include <spdlog/spdlog.h>

#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "affordflow/sim_service/server.h"
#include "affordflow/sim_service/topics.h"
#include "common.h"

namespace affordflow::sim_service {

using namespace detail;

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
        if (req.action() == "table_drag") {
          execute_table_drag(req, tool_name, res);
          return finish(req, res, "");
        }
        const std::shared_ptr<const sim::ToolModel> tool = sim::find_tool(tool_name);
        if (hash != std::string::npos) {
          const std::string mine = sim::tool_fingerprint(*tool);
          if (spec.compare(hash + 1, std::string::npos, mine) != 0)
            throw std::runtime_error(
                "tool '" + tool_name + "' of this server (" + tool->source + ", fingerprint " +
                mine + ") is not the client's (" + spec.substr(hash + 1) +
                "): start the server with --tools and the client's tool files");
        }
        const sim::Grasp g{req.phi_deg(), req.delta_cm(), req.tilt_deg()};
        sim::WorldConfig cfg;
        if (req.aim())
          cfg.aim_tooltip_hand = Eigen::Vector3d(req.aim_x_m(), req.aim_y_m(), req.aim_z_m());
        const sim::ActionResult r = req.action() == "drag"
                                        ? sim::drag(*tool, g, req.param(), req.seed(), cfg)
                                        : sim::pull(*tool, g, req.param(), req.seed(), cfg);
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
    finish(req, res, error);
  }

  void finish(const msg::ActionRequest& req, msg::ActionResult& res, const std::string& error) {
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

  /// A drag on a table scene (sim::drag_on_table): every object goes back in the result.
  /// Throws for a tool it does not know or a scene that does not rebuild.
  void execute_table_drag(const msg::ActionRequest& req, const std::string& tool_name,
                          msg::ActionResult& res) {
    const sim::ToolModel& tool =
        tool_name == "hand" ? sim::hand_pusher() : *sim::find_tool(tool_name);
    std::vector<sim::TableObject> scene;
    for (size_t i = 0; i < req.scene().size(); i += sim::kTableObjectValues)
      scene.push_back(sim::table_object_from(req.scene().data() + i));
    sim::WorldConfig cfg;
    if (req.aim())
      cfg.aim_tooltip_hand = Eigen::Vector3d(req.aim_x_m(), req.aim_y_m(), req.aim_z_m());
    const sim::TableActionResult r =
        sim::drag_on_table(tool, sim::Grasp{req.phi_deg(), req.delta_cm(), req.tilt_deg()}, scene,
                           req.target(), Eigen::Vector2d(req.start_x_m(), req.start_y_m()),
                           req.param(), req.length_m(), req.seed(), cfg);
    res.feasible(r.target.feasible);
    res.reason(r.target.reason);
    res.effect_m(r.target.effect_m);
    res.dx_m(r.target.dx_m);
    res.dy_m(r.target.dy_m);
    res.direction_deg(r.target.direction_deg);
    res.rotation_deg(r.target.rotation_deg);
    res.touched(r.target.touched);
    res.object_x_m(r.target.object_start.x());
    res.object_y_m(r.target.object_start.y());
    res.object_z_m(r.target.object_start.z());
    std::vector<double> after;
    for (const sim::TableObject& o : r.after) sim::append_table_object(o, after);
    res.scene_after(std::move(after));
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
  ServiceTopics topics;
  if (!make_service_topics(p, &topics, status)) return nullptr;
  fdds::Topic* req_topic = topics.requests;
  fdds::Topic* res_topic = topics.results;
  fdds::Topic* st_topic = topics.status;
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

}  // namespace affordflow::sim_service
