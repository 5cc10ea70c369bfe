// table_cleaning / table_cleaning_report: the table-cleaning behaviour over seeded scenes, per
// policy, and its evaluation (table_cleaning.h, docs/table_cleaning.md).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/common/parallel.h"
#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/remote.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/record.h"
#include "report_node.h"
#include "table_cleaning.h"
#include "table_markers.h"
#include "table_picture.h"

namespace affordflow::sim {
namespace {

struct CleaningParams {
  std::vector<std::string> policies = {"selection", "handover", "random_action", "oracle"};
  int64_t episodes = 50;
  int64_t seed = 1;
  int64_t min_objects = 3;
  int64_t max_objects = 6;
  std::string model;
  std::vector<std::string> rack = {"rake0", "hoe0", "hook0", "shovel0", "stick0"};
  std::vector<double> phis = {-90, 0, 90};
  std::vector<double> directions = {0, 180, 225, 270, 315};
  int64_t training_views = 24;
  int64_t turns = 16;
  double turn_deg = 3;
  int64_t steps_per_object = 4;
  int64_t tool_requests = 3;
  double min_gain = 0.25;
  std::vector<double> scene = {};
  int64_t stream_episodes = 3;
  std::string executor = "local";
  int64_t domain = -1;
  double wait_servers_s = 60.0;

  template <class V>
  void visit(V& v) {
    v("policies", policies,
      "policies run on the same scenes: selection, handover, random_action, oracle",
      list_size(1, 4));
    v("episodes", episodes, "scenes (episode i is random_table_scene(derive(seed, i)))",
      range(1, 100000));
    v("seed", seed, "of the scenes, perception noise, handovers and actuation", at_least(0));
    v("min_objects", min_objects, "fewest objects per scene", range(0, 30));
    v("max_objects", max_objects, "most objects per scene", range(0, 30));
    v("model", model,
      "saved drag model directory (model.json), relative to the graph file: an oriented OMS-EGI "
      "model such as the main experiment's models/BALAN",
      non_empty());
    v("rack", rack, "the tools on the rack (built-in names); the robot knows their models",
      non_empty());
    v("phis", phis, "the grasps the robot asks for and the experimenter hands, degrees",
      non_empty());
    v("directions", directions,
      "drag directions considered (drag's theta, degrees; each one of the model's values)",
      non_empty());
    v("training_views", training_views, "rendered training views per rack tool for recognition",
      range(1, 1000));
    v("turns", turns, "predictions averaged over this many turned copies of a tool's model",
      range(1, 1000));
    v("turn_deg", turn_deg, "largest turn, degrees", range(0.0, 30.0));
    v("steps_per_object", steps_per_object,
      "episode step budget: this many per object, plus 2 (counted in the results)", range(1, 100));
    v("tool_requests", tool_requests, "tool requests per target before asking for help",
      range(1, 100));
    v("min_gain", min_gain, "least predicted progress (cost units) worth an action",
      range(0.0, 10.0));
    v("scene", scene,
      "a fixed scene instead of random ones: [shape, x, y, yaw_deg, sx, sy, sz] per object with "
      "shape 0 cube, 1 box, 2 cylinder (metres, R); every episode uses it");
    v("stream_episodes", stream_episodes,
      "episodes of each policy sent on `scene` as markers (from the first)", range(0, 100000));
    v("executor", executor,
      "where pushes and drags run: local (the simulator in this process) or dds (simulator "
      "servers, affordflow sim serve; the same results)",
      one_of({"local", "dds"}));
    v("domain", domain, "executor dds: DDS domain id; -1 = AFFORDFLOW_DDS_DOMAIN or 0",
      range(-1, 232));
    v("wait_servers_s", wait_servers_s, "executor dds: fail when no server is alive for this long",
      range(0.0, 86400.0));
  }
  std::string validate() const {
    for (const auto& p : policies) {
      CleaningPolicy x;
      if (!parse_policy(p, &x))
        return "policies: unknown policy '" + p + "' (selection, handover, random_action, oracle)";
    }
    if (min_objects > max_objects) return "min_objects must not exceed max_objects";
    if (scene.size() % 7) return "scene: 7 numbers per object";
    for (size_t i = 0; i < scene.size(); i += 7) {
      if (scene[i] != 0 && scene[i] != 1 && scene[i] != 2)
        return "scene: object " + std::to_string(i / 7) + ": shape must be 0, 1 or 2";
      for (size_t k = 4; k < 7; ++k)
        if (!(scene[i + k] > 0.005 && scene[i + k] < 0.5))
          return "scene: object " + std::to_string(i / 7) + ": sizes must be 0.005 .. 0.5 m";
    }
    return "";
  }
};

std::shared_ptr<const std::vector<std::string>> step_columns() {
  static const auto c = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
      "policy", "episode", "step", "action", "object", "seen_x_m", "seen_y_m", "zone", "tool",
      "phi_deg", "theta_deg", "predicted_gain", "effect_m", "failed", "reason"});
  return c;
}

std::shared_ptr<const std::vector<std::string>> episode_columns() {
  static const auto c = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
      "policy", "episode", "objects", "reachable", "cleared", "reachable_cleared", "actions",
      "failed_actions", "tool_requests", "help_requests", "observations", "budget_exhausted",
      "seconds", "trace"});
  return c;
}

nlohmann::json xy_json(const Eigen::Vector2d& p) {
  if (std::isnan(p.x())) return nullptr;
  return {std::round(p.x() * 1e5) / 1e5, std::round(p.y() * 1e5) / 1e5};
}

/// The episode as JSON for the report's pictures and tables.
std::string trace_of(const EpisodeResult& r, const TableZones& zones) {
  nlohmann::json j{{"objects", nlohmann::json::array()}, {"steps", nlohmann::json::array()}};
  for (size_t i = 0; i < r.start.size(); ++i) {
    const TableObject& o = r.start[i];
    j["objects"].push_back({{"shape", o.shape},
                            {"xy", xy_json(o.xy)},
                            {"yaw_deg", o.yaw_deg},
                            {"size", {o.size.x(), o.size.y(), o.size.z()}},
                            {"zone", zone_name(zones.zone_of(o.xy))},
                            {"outcome", r.outcome[i]}});
  }
  for (const CleaningStep& s : r.steps) {
    nlohmann::json p = nlohmann::json::array();
    for (const auto& q : s.positions) p.push_back(xy_json(q));
    j["steps"].push_back({{"step", s.step},
                          {"action", s.action},
                          {"tool", s.tool},
                          {"seen", xy_json(s.seen_xy)},
                          {"failed", s.failed},
                          {"positions", p}});
  }
  std::vector<double> e = r.map_errors_m;
  std::sort(e.begin(), e.end());
  j["map_errors_mm"] = nlohmann::json::array();
  for (double v : e) j["map_errors_mm"].push_back(std::round(v * 1e5) / 1e2);
  j["map_missed"] = r.map_missed;
  return j.dump();
}

std::vector<TableObject> fixed_scene(const std::vector<double>& v) {
  std::vector<TableObject> out;
  for (size_t i = 0; i + 6 < v.size(); i += 7) {
    TableObject o;
    o.shape = v[i] == 0 ? "cube" : v[i] == 1 ? "box" : "cylinder";
    o.xy = {v[i + 1], v[i + 2]};
    o.yaw_deg = v[i + 3];
    o.size = {v[i + 4], v[i + 5], v[i + 6]};
    if (o.shape == "cylinder") o.size.y() = o.size.x();
    out.push_back(o);
  }
  return out;
}

class TableCleaning : public Node {
 public:
  static constexpr const char* kType = "table_cleaning";
  using Params = CleaningParams;
  struct Ports {
    OutputPort<Record> steps;
    OutputPort<Record> episodes;
    OutputPort<MarkerArray> scene;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "The table-cleaning behaviour (thesis ch. 7) on seeded scenes, once per policy on the "
        "same scenes: observe (head-camera frames fused into an OctoMap), pick the target by "
        "zone priority, take it, push it with the hand, or drag it with a tool whose "
        "affordances are predicted by the saved `model` from the perceived tool (recognition, "
        "pose estimation, OMS-EGI), asking for a tool (selection: the rack's best predicted "
        "tool-pose; handover and random_action: a random one) or for help, until the table is "
        "clear or the step budget is spent. Every push and drag is simulated with every object "
        "in the world. Episodes run on the run's threads; the output does not depend on their "
        "number.");
    return {d.output<Record>("steps",
                             "one per step: policy, episode, step, action (take, push, drag, "
                             "tool_request, help), object, seen_x_m, seen_y_m, zone, tool, "
                             "phi_deg, theta_deg, predicted_gain, effect_m, failed, reason"),
            d.output<Record>("episodes",
                             "one per policy and episode: the counts, seconds, and trace (the "
                             "scene and every step's object positions, JSON)"),
            d.output<MarkerArray>("scene",
                                  "the first `stream_episodes` episodes of every policy as "
                                  "markers (zones, drop box, objects, the action, a status "
                                  "line; frame robot), as each starts and after every step, "
                                  "timestamps 2 s of simulated time apart")
                .frame("robot")};
  }
  TableCleaning(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    threads_ = std::max(1, env.threads);
    const learning::ModelLoadResult m = learning::load_model(env.read_path(p_.model));
    if (!m.error.empty()) return Status::Error("node '" + name_ + "': " + m.error);
    options_.seed = static_cast<uint64_t>(p_.seed);
    options_.phis = p_.phis;
    options_.directions = p_.directions;
    options_.turns = static_cast<int>(p_.turns);
    options_.turn_deg = p_.turn_deg;
    options_.steps_per_object = static_cast<int>(p_.steps_per_object);
    options_.tool_requests_per_target = static_cast<int>(p_.tool_requests);
    options_.min_gain = p_.min_gain;
    try {
      std::vector<ToolModel> rack;
      for (const auto& name : p_.rack) rack.push_back(tool_by_name(name));
      knowledge_ = std::make_unique<ToolKnowledge>(std::move(rack), m.model, options_,
                                                   static_cast<int>(p_.training_views), threads_);
    } catch (const std::exception& e) {
      return Status::Error("node '" + name_ + "': " + e.what());
    }
    for (const auto& p : p_.policies) {
      CleaningPolicy x;
      parse_policy(p, &x);
      policies_.push_back(x);
    }
    if (p_.executor == "dds") {
      RemoteOptions o;
      o.domain = static_cast<int>(p_.domain);
      o.wait_servers_s = p_.wait_servers_s;
      try {
        remote_ = make_remote_executor("dds", o);
      } catch (const std::exception& e) {
        return Status::Error("node '" + name_ + "': executor dds: " + e.what());
      }
      // Every drag goes to the servers at once, then every result is awaited: the oracle's
      // candidates run in parallel on as many servers as there are.
      RemoteExecutor* remote = remote_.get();
      options_.run_drags = [remote](const std::vector<TableDrag>& drags) {
        std::vector<uint64_t> tickets;
        for (const TableDrag& d : drags) {
          RemoteAction a;
          a.tool = d.tool_name;
          a.grasp = d.grasp;
          a.action = "table_drag";
          a.value = d.theta_deg;
          a.seed = d.seed;
          a.aim_tooltip_hand = d.cfg.aim_tooltip_hand;
          a.scene = d.objects;
          a.target = d.target;
          a.tip_start = d.start;
          a.length_m = d.length_m;
          tickets.push_back(remote->submit(a));
        }
        std::vector<TableActionResult> out;
        for (uint64_t t : tickets) out.push_back(remote->wait_table(t));
        return out;
      };
    }
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || (started_ && next_ >= jobs_)) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    if (!started_) {
      started_ = true;
      const size_t episodes = static_cast<size_t>(p_.episodes);
      scenes_.resize(episodes);
      TableSceneOptions so;
      so.min_objects = static_cast<int>(p_.min_objects);
      so.max_objects = static_cast<int>(p_.max_objects);
      for (size_t i = 0; i < episodes; ++i)
        scenes_[i] = p_.scene.empty()
                         ? random_table_scene(derive_seed(static_cast<uint64_t>(p_.seed),
                                                          "table_scene/" + std::to_string(i)),
                                              so)
                         : fixed_scene(p_.scene);
      jobs_ = policies_.size() * episodes;
    }
    // A batch of episodes per call, so their steps, records and markers leave while the next
    // batch runs; the batches do not change what any episode does.
    const size_t episodes = scenes_.size();
    const size_t first = next_, count = std::min(jobs_ - next_, 2 * static_cast<size_t>(threads_));
    next_ += count;
    std::vector<EpisodeResult> results(count);
    std::vector<double> seconds(count);
    try {
      parallel_for(count, threads_, [&](size_t b) {
        if (ctx.stop_requested()) throw std::runtime_error("stopped");
        const size_t j = first + b, e = j % episodes;
        const auto t0 = std::chrono::steady_clock::now();
        results[b] = run_cleaning_episode(
            scenes_[e], policies_[j / episodes], static_cast<int>(e),
            derive_seed(static_cast<uint64_t>(p_.seed), "episode/" + std::to_string(e)),
            *knowledge_, options_);
        seconds[b] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      });
    } catch (const std::exception& e) {
      if (ctx.stop_requested()) {
        ctx.end_of_stream();
        return Status::Ok();
      }
      return Status::Error("node '" + name_ + "': " + e.what());
    }
    ctx.report_progress("table cleaning", static_cast<double>(next_) / static_cast<double>(jobs_));
    emit(ctx, first, results, seconds);
    return Status::Ok();
  }

 private:
  void emit(ProcessContext& ctx, size_t first, const std::vector<EpisodeResult>& results,
            const std::vector<double>& seconds) {
    const TableZones zones = options_.zones;
    for (size_t b = 0; b < results.size(); ++b) {
      const size_t j = first + b;
      const EpisodeResult& r = results[b];
      if (r.episode < p_.stream_episodes) emit_markers(ctx, r);
      const std::string policy = policy_name(r.policy);
      for (const CleaningStep& s : r.steps) {
        auto rec = std::make_shared<Record>();
        rec->columns = step_columns();
        rec->values = {policy,
                       static_cast<int64_t>(r.episode),
                       static_cast<int64_t>(s.step),
                       s.action,
                       static_cast<int64_t>(s.object),
                       s.seen_xy.x(),
                       s.seen_xy.y(),
                       s.zone,
                       s.tool,
                       s.phi_deg,
                       s.theta_deg,
                       s.predicted_gain,
                       s.effect_m,
                       static_cast<int64_t>(s.failed ? 1 : 0),
                       s.reason};
        ctx.emit(ports_.steps, std::shared_ptr<const Record>(std::move(rec)),
                 static_cast<int64_t>(j));
      }
      int64_t reachable = 0, cleared = 0, reachable_cleared = 0;
      for (size_t i = 0; i < r.start.size(); ++i) {
        const bool reach = zones.zone_of(r.start[i].xy) != Zone::kOutOfRange;
        const bool clear = r.outcome[i] == "cleared";
        reachable += reach;
        cleared += clear;
        reachable_cleared += reach && clear;
      }
      auto rec = std::make_shared<Record>();
      rec->columns = episode_columns();
      rec->values = {policy,
                     static_cast<int64_t>(r.episode),
                     static_cast<int64_t>(r.start.size()),
                     reachable,
                     cleared,
                     reachable_cleared,
                     static_cast<int64_t>(r.actions),
                     static_cast<int64_t>(r.failed_actions),
                     static_cast<int64_t>(r.tool_requests),
                     static_cast<int64_t>(r.help_requests),
                     static_cast<int64_t>(r.observations),
                     static_cast<int64_t>(r.budget_exhausted ? 1 : 0),
                     seconds[b],
                     trace_of(r, zones)};
      ctx.emit(ports_.episodes, std::shared_ptr<const Record>(std::move(rec)),
               static_cast<int64_t>(j));
    }
  }

  /// The episode's scene, as it starts and after every step, on `scene`: a simulated clock of
  /// 2 s per step (and 2 s between episodes), so a recording plays like the episode.
  void emit_markers(ProcessContext& ctx, const EpisodeResult& r) {
    const double table_z = options_.world.table_z;
    for (int k = -1; k < static_cast<int>(r.steps.size()); ++k) {
      ctx.emit(
          ports_.scene,
          std::make_shared<const MarkerArray>(table_scene_markers(r, k, options_.zones, table_z)),
          clock_ns_);
      clock_ns_ += 2'000'000'000;
    }
    clock_ns_ += 2'000'000'000;
  }

  Params p_;
  Ports ports_;
  std::string name_;
  int threads_ = 1;
  CleaningOptions options_;
  std::unique_ptr<ToolKnowledge> knowledge_;
  std::unique_ptr<RemoteExecutor> remote_;
  std::vector<CleaningPolicy> policies_;
  std::vector<std::vector<TableObject>> scenes_;
  bool started_ = false;
  size_t jobs_ = 0, next_ = 0;
  int64_t clock_ns_ = 0;
};

// ---------------------------------------------------------------------------------------------

struct CleaningReportParams {
  std::string json = "results.json";
  std::string table = "report.md";
  std::string timings = "timings.json";
  std::string pictures = "pictures";
  int64_t pictured_episodes = 3;

  template <class V>
  void visit(V& v) {
    v("json", json, "results file in the run directory (no timings: the same seed, the same bytes)",
      non_empty().written());
    v("table", table, "Markdown report in the run directory", non_empty().written());
    v("timings", timings, "episode times per policy, seconds (median, total)",
      non_empty().written());
    v("pictures", pictures, "directory of top views of the first episodes (\"\" = none)",
      written_path());
    v("pictured_episodes", pictured_episodes, "episodes pictured per policy", range(0, 1000));
  }
};

struct PolicyTally {
  int64_t episodes = 0, objects = 0, reachable = 0, cleared = 0, reachable_cleared = 0;
  int64_t actions = 0, failed = 0, requests = 0, help = 0, budget = 0, observations = 0;
  std::vector<double> seconds, map_errors_mm;
  int64_t map_missed = 0;
  std::map<std::string, int64_t> outcomes;
  std::map<std::string, std::pair<int64_t, int64_t>> zones;  // start zone -> (cleared, objects)
};

class TableCleaningReport : public ReportNode {
 public:
  static constexpr const char* kType = "table_cleaning_report";
  using Params = CleaningReportParams;
  struct Ports {
    InputPort<Record> episodes;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "The table-cleaning evaluation at the end of the stream: per policy the objects "
        "cleared (of all, and of those that started where a hand or tool reaches), actions per "
        "cleared object, tool requests per episode, help requests, failed actions, episodes "
        "that spent their step budget, and the scene map's position error; writes `json` "
        "(results.json), `table` (report.md), `timings` and top views of the first episodes.");
    return {d.input<Record>("episodes", "table_cleaning.episodes").make_collect()};
  }
  TableCleaningReport(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    resolve_paths(env, p_.json, p_.table, p_.pictures);
    timings_ = env.write_path(p_.timings);
    return Status::Ok();
  }

 private:
  Status evaluate(ProcessContext& ctx) override {
    std::map<std::string, PolicyTally> tally;
    std::vector<std::string> order;
    int64_t episodes = 0, objects = 0;
    const TableZones zones;
    std::vector<std::pair<std::string, std::string>> pictures;
    std::map<std::string, int64_t> pictured;
    for (const Packet& p : ctx.collected(ports_.episodes)) {
      const Record& r = p.get<Record>();
      const std::string policy = r.text("policy", "episodes");
      if (!tally.count(policy)) order.push_back(policy);
      PolicyTally& t = tally[policy];
      ++t.episodes;
      auto n = [&](const char* c) { return static_cast<int64_t>(r.number(c, "episodes")); };
      t.objects += n("objects");
      t.reachable += n("reachable");
      t.cleared += n("cleared");
      t.reachable_cleared += n("reachable_cleared");
      t.actions += n("actions");
      t.failed += n("failed_actions");
      t.requests += n("tool_requests");
      t.help += n("help_requests");
      t.budget += n("budget_exhausted");
      t.observations += n("observations");
      t.seconds.push_back(r.number("seconds", "episodes"));
      const nlohmann::json trace = nlohmann::json::parse(r.text("trace", "episodes"));
      for (const auto& e : trace["map_errors_mm"]) t.map_errors_mm.push_back(e.get<double>());
      t.map_missed += trace["map_missed"].get<int64_t>();
      for (const auto& o : trace["objects"]) {
        ++t.outcomes[o["outcome"].get<std::string>()];
        auto& z = t.zones[o["zone"].get<std::string>()];
        ++z.second;
        z.first += o["outcome"] == "cleared";
      }
      if (policy == order.front()) {
        ++episodes;
        objects += n("objects");
      }
      if (!directory_.empty() && pictured[policy] < p_.pictured_episodes) {
        const std::string file = policy + "_episode" + std::to_string(n("episode")) + ".png";
        if (Status s = picture(trace, zones, directory_ + "/" + file,
                               policy + ", episode " + std::to_string(n("episode")));
            !s.ok())
          return s;
        ++pictured[policy];
        pictures.emplace_back(policy, file);
      }
    }
    nlohmann::json j{{"episodes", episodes}, {"objects", objects}};
    nlohmann::json timing;
    auto pct = [](int64_t a, int64_t b) { return b > 0 ? 100.0 * a / b : 0.0; };
    // Rounded to `d` decimals: the division by a power of ten gives the double nearest the
    // decimal, so the JSON shows it as written (a multiplication by 0.01 would not).
    auto round = [](double v, int d) {
      const double f = std::pow(10.0, d);
      return std::round(v * f) / f;
    };
    std::string md =
        "# Table cleaning: the behaviour of the thesis's chapter 7, per policy\n\n" +
        std::to_string(episodes) + " episodes, " + std::to_string(objects) +
        " objects, the same scenes for every policy. `reachable` objects started where the hand "
        "or a tool reaches (not out of range); actions per object counts every action (take, "
        "push, drag, failed ones too) per object cleared.\n\n"
        "| policy | cleared % | reachable cleared % | actions / object | tool requests / "
        "episode | help requests | failed actions | budget spent | map error median mm |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const std::string& policy : order) {
      const PolicyTally& t = tally[policy];
      const double apo = t.cleared > 0 ? static_cast<double>(t.actions) / t.cleared : 0.0;
      const double tpe = static_cast<double>(t.requests) / std::max<int64_t>(1, t.episodes);
      const double map_median = quantile(t.map_errors_mm, 0.5);
      nlohmann::json pj{{"cleared_pct", round(pct(t.cleared, t.objects), 2)},
                        {"reachable_cleared_pct", round(pct(t.reachable_cleared, t.reachable), 2)},
                        {"actions_per_object", round(apo, 3)},
                        {"tool_requests_per_episode", round(tpe, 3)},
                        {"help_requests", t.help},
                        {"failed_actions", t.failed},
                        {"budget_exhausted_episodes", t.budget},
                        {"actions", t.actions},
                        {"cleared", t.cleared},
                        {"reachable", t.reachable},
                        {"observations", t.observations},
                        {"map_position_error_median_mm", round(map_median, 2)},
                        {"map_missed", t.map_missed}};
      for (const auto& [k, v] : t.outcomes) pj["outcomes"][k] = v;
      for (const auto& [k, v] : t.zones)
        pj["start_zones"][k] = {{"objects", v.second}, {"cleared", v.first}};
      j["policies"][policy] = pj;
      double total = 0;
      for (double s : t.seconds) total += s;
      timing[policy] = {{"episode_median_s", quantile(t.seconds, 0.5)}, {"total_s", total}};
      md += "| " + policy + " | " + fixed(pct(t.cleared, t.objects), 1) + " | " +
            fixed(pct(t.reachable_cleared, t.reachable), 1) + " | " + fixed(apo, 2) + " | " +
            fixed(tpe, 2) + " | " + std::to_string(t.help) + " | " + std::to_string(t.failed) +
            " | " + std::to_string(t.budget) + " | " + fixed(map_median, 1) + " |\n";
    }
    md +=
        "\nHow each object ended (cleared: in the box; help: the robot asked for help with "
        "it; budget: still on the table when the step budget was spent; unseen: on the table "
        "but not in the map; fell: off the table):\n\n| policy | outcomes |\n|---|---|\n";
    for (const std::string& policy : order) {
      std::string o;
      for (const auto& [k, v] : tally[policy].outcomes)
        o += (o.empty() ? "" : ", ") + k + " " + std::to_string(v);
      md += "| " + policy + " | " + o + " |\n";
    }
    md += "\nObjects cleared by the zone they started in:\n\n| policy |";
    std::vector<std::string> zone_names;
    for (const std::string& policy : order)
      for (const auto& [k, v] : tally[policy].zones)
        if (std::find(zone_names.begin(), zone_names.end(), k) == zone_names.end())
          zone_names.push_back(k);
    for (const auto& z : zone_names) md += " " + z + " |";
    md += "\n|---|";
    for (size_t i = 0; i < zone_names.size(); ++i) md += "---:|";
    md += "\n";
    for (const std::string& policy : order) {
      md += "| " + policy + " |";
      for (const auto& z : zone_names) {
        const auto it = tally[policy].zones.find(z);
        const auto c =
            it == tally[policy].zones.end() ? std::pair<int64_t, int64_t>{0, 0} : it->second;
        md += " " + std::to_string(c.first) + " / " + std::to_string(c.second) + " |";
      }
      md += "\n";
    }
    if (tally.count("selection") && tally.count("oracle") && tally["oracle"].cleared > 0 &&
        tally["selection"].cleared > 0) {
      const double s = static_cast<double>(tally["selection"].actions) / tally["selection"].cleared;
      const double o = static_cast<double>(tally["oracle"].actions) / tally["oracle"].cleared;
      md += "\nselection needs " + fixed(s / o, 2) + " times the oracle's actions per object.";
    }
    if (tally.count("selection") && tally.count("handover") && tally["handover"].requests > 0) {
      md += " selection makes " +
            fixed(100.0 * (1.0 - static_cast<double>(tally["selection"].requests) /
                                     tally["handover"].requests),
                  1) +
            " % fewer tool requests than handover.";
    }
    md += "\n";
    if (!pictures.empty()) {
      md +=
          "\n## Episodes\n\nTop views: the zones, each object's path (arrows), the steps "
          "numbered at their targets (failed ones in red), objects taken into the box "
          "crossed.\n\n";
      for (const auto& [policy, file] : pictures)
        md += "![" + policy + "](" + p_.pictures + "/" + file + ")\n";
    }
    if (Status s = write_text(json_, j.dump(2) + "\n"); !s.ok()) return s;
    if (Status s = write_text(table_, md); !s.ok()) return s;
    return write_text(timings_, timing.dump(2) + "\n");
  }

  Status picture(const nlohmann::json& trace, const TableZones& zones, const std::string& path,
                 const std::string& title) const {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    auto pt = [](const nlohmann::json& v) {
      if (v.is_null()) return cv::Point2d(NAN, NAN);
      return cv::Point2d(v[0].get<double>(), v[1].get<double>());
    };
    std::vector<TableObject> start;
    for (const auto& o : trace["objects"]) {
      TableObject t;
      t.shape = o["shape"].get<std::string>();
      const cv::Point2d p = pt(o["xy"]);
      t.xy = {p.x, p.y};
      t.yaw_deg = o["yaw_deg"].get<double>();
      t.size = {o["size"][0].get<double>(), o["size"][1].get<double>(), o["size"][2].get<double>()};
      start.push_back(t);
    }
    std::vector<PictureStep> steps;
    for (const auto& s : trace["steps"]) {
      const std::string action = s["action"].get<std::string>();
      if (action == "tool_request") continue;
      PictureStep st;
      st.label = std::to_string(s["step"].get<int>()) + " " + action +
                 (action == "drag" ? " " + s["tool"].get<std::string>() : "");
      st.seen = pt(s["seen"]);
      st.failed = s["failed"].get<bool>();
      for (const auto& q : s["positions"]) st.positions.push_back(pt(q));
      steps.push_back(std::move(st));
    }
    if (!cv::imwrite(path, table_episode_view(zones, start, steps, title)))
      return Status::Error(path + ": cannot write the picture");
    return Status::Ok();
  }

  Params p_;
  Ports ports_;
  std::string timings_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(TableCleaning);
AFFORDFLOW_REGISTER_NODE(TableCleaningReport);

}  // namespace affordflow::sim
