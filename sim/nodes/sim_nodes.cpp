// Engine nodes of the simulator: tool-pose sweeps and action trials.
#include <spdlog/spdlog.h>
#include <algorithm>
#include <charconv>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>

#include "affordflow/common/parallel.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/remote.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/record.h"
#include "sim_port_types.h"
#include "tool_loading.h"

namespace affordflow::sim {

AFFORDFLOW_REGISTER_PORT_TYPE(ToolPose, "ToolPose",
                              "a tool (geometry, canonical cloud, tooltip) held in a grasp");

namespace {

namespace fs = std::filesystem;

std::string fmt(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

struct ToolPosesParams {
  std::string library = "procedural";
  std::string thesis_dir = "../../../shared/data/thesis-tools";
  std::vector<std::string> tools;
  std::vector<std::string> tool_files;
  std::string tool_frame = "auto";
  std::vector<std::string> families;
  int64_t per_family = 0;
  double tilt = 0.0;
  std::vector<double> phis{-90.0, 0.0, 90.0};
  std::vector<double> deltas{0.0};
  int64_t random_grasps = 0;
  std::vector<double> phi_range{-90.0, 90.0};
  std::vector<double> delta_range{-2.0, 2.0};
  int64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("library", library,
      "the tool set when neither tools nor tool_files is given: procedural (the built-in 50) "
      "or thesis (the thesis's own 50 meshes from thesis_dir, held as its simulator held "
      "them, with its names and families)",
      one_of({"procedural", "thesis"}));
    v("thesis_dir", thesis_dir,
      "the thesis's tool set (meshes/*.x), relative to the graph file; read only when "
      "library is thesis");
    v("families", families,
      "with neither tools nor tool_files: only the library's tools of these families, in this "
      "order (rake, hoe, hook, shovel, stick, flat_top, star; the thesis's set also l_stick); "
      "empty = the library's 50 experiment tools");
    v("per_family", per_family,
      "with families: the first this many tools of each (0 = all; the procedural library "
      "makes 10 of each family unless told more)",
      range(0, 1000));
    v("tools", tools, "built-in tool names (rake0, hoe3 ...)");
    v("tool_files", tool_files,
      "tool files or directories (meshes .x .obj .ply .stl .off .dae, clouds .pcd), relative "
      "to the graph file");
    v("tool_frame", tool_frame,
      "the frame of the tool files: canonical (the canonical hand frame), thesis (the thesis "
      "simulator's meshes), shape (any frame: canonized from the shape) or auto (canonical "
      "when the model looks canonical, else shape)",
      one_of({"canonical", "thesis", "shape", "auto"}));
    v("tilt", tilt,
      "grasp tilt about the hand's Z, degrees (0 = handle along the hand's -Y; the thesis's "
      "simulator held tools at 45); actions turn the wrist back, so it changes what the robot "
      "sees, not the effects",
      range(-90, 90));
    v("phis", phis, "grasp orientations phi, degrees (-90 right, 0 front, +90 left)",
      non_empty_range(-180, 180));
    v("deltas", deltas, "grasp displacements along the handle, cm", non_empty_range(-10, 10));
    v("random_grasps", random_grasps,
      "grasps per tool drawn at random (phi and delta uniform in phi_range and delta_range, "
      "from seed) instead of the phis x deltas sweep; 0 = the sweep",
      range(0, 10000));
    v("phi_range", phi_range, "[min, max] of the random phi, degrees", pair(-180, 180));
    v("delta_range", delta_range, "[min, max] of the random delta, cm", pair(-10, 10));
    v("seed", seed, "seed of the random grasps");
  }
  static Constraint pair(double lo, double hi) {
    Constraint c = range(lo, hi);
    c.min_size = 2;
    c.max_size = 2;
    return c;
  }
  std::string validate() const {
    if (phi_range[0] > phi_range[1]) return "phi_range: min above max";
    if (delta_range[0] > delta_range[1]) return "delta_range: min above max";
    return "";
  }
  static Constraint non_empty_range(double lo, double hi) {
    Constraint c = range(lo, hi);
    c.min_size = 1;
    return c;
  }
};

/// Emits every tool x phi x delta as a ToolPose and its oriented model (hand frame, normals).
class ToolPoses : public Node {
 public:
  static constexpr const char* kType = "sim_tool_poses";
  using Params = ToolPosesParams;
  struct Ports {
    OutputPort<ToolPose> pose;
    OutputPort<PointCloud> oriented;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "Sweeps tools x grasps: emits each tool-pose and its oriented model (the canonical cloud "
        "as held, hand frame, with normals). Tool-pose i has timestamp i.");
    return {d.output<ToolPose>("pose", "tool and grasp"),
            d.output<PointCloud>("oriented", "oriented model, metres, hand frame")
                .frame("hand")
                .fields({"normals"})};
  }
  ToolPoses(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    try {
      for (const auto& name : p_.tools)
        tools_.push_back(std::make_shared<const ToolModel>(tool_by_name(name)));
      const ToolFileFrame frame = parse_tool_file_frame(p_.tool_frame);
      for (const auto& f : p_.tool_files) {
        for (auto& t : load_tools_in_frame(env.read_path(f), frame))
          tools_.push_back(std::make_shared<const ToolModel>(std::move(t)));
      }
      if (p_.tools.empty() && p_.tool_files.empty())
        for (auto& t : library_tools(env))
          tools_.push_back(std::make_shared<const ToolModel>(std::move(t)));
      for (const auto& t : tools_) remember_tool(t);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    return Status::Ok();
  }
  /// The library's tools, narrowed to `families` (in their order) and `per_family`.
  std::vector<ToolModel> library_tools(const NodeEnvironment& env) const {
    const bool thesis = p_.library == "thesis";
    if (p_.families.empty()) {
      if (!thesis) return default_library();
      return thesis_tool_set(env.read_path(p_.thesis_dir));
    }
    std::vector<ToolModel> all;
    if (thesis) all = thesis_tool_set(env.read_path(p_.thesis_dir), true);
    std::vector<ToolModel> out;
    for (const std::string& family : p_.families) {
      size_t taken = 0;
      const size_t want = p_.per_family > 0 ? static_cast<size_t>(p_.per_family) : 0;
      if (thesis) {
        for (const ToolModel& t : all)
          if (t.family == family && (want == 0 || taken < want)) {
            out.push_back(t);
            ++taken;
          }
      } else {
        const size_t n = want > 0 ? want : 10;
        for (size_t i = 0; i < n; ++i, ++taken)
          out.push_back(make_tool(family, static_cast<int>(i)));
      }
      if (taken == 0)
        throw std::runtime_error("families: the " + p_.library +
                                 " library has no tool of "
                                 "family '" +
                                 family + "'");
    }
    return out;
  }

  Status process(ProcessContext& ctx) override {
    const size_t per_tool = p_.random_grasps > 0 ? static_cast<size_t>(p_.random_grasps)
                                                 : p_.phis.size() * p_.deltas.size();
    if (ctx.stop_requested() || next_ >= tools_.size() * per_tool) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    const size_t i = next_++;
    auto pose = std::make_shared<ToolPose>();
    pose->tool = tools_[i / per_tool];
    if (p_.random_grasps > 0) {
      std::mt19937_64 gen(
          derive_seed(static_cast<uint64_t>(p_.seed), "grasp/" + pose->tool->name + "/" +
                                                          std::to_string(i / per_tool) + "/" +
                                                          std::to_string(i % per_tool)));
      std::uniform_real_distribution<double> phi(p_.phi_range[0], p_.phi_range[1]);
      std::uniform_real_distribution<double> delta(p_.delta_range[0], p_.delta_range[1]);
      const double a = phi(gen);
      pose->grasp = Grasp{a, delta(gen), p_.tilt};
    } else {
      pose->grasp = Grasp{p_.phis[(i % per_tool) / p_.deltas.size()],
                          p_.deltas[i % p_.deltas.size()], p_.tilt};
    }
    pose->index = static_cast<int>(i);
    auto cloud = std::make_shared<PointCloud>(oriented_cloud(*pose->tool, pose->grasp));
    const auto ts = static_cast<int64_t>(i);
    ctx.emit(ports_.pose, std::move(pose), ts);
    ctx.emit(ports_.oriented, std::move(cloud), ts);
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::vector<std::shared_ptr<const ToolModel>> tools_;
  size_t next_ = 0;
};
AFFORDFLOW_REGISTER_NODE(ToolPoses);

const std::vector<std::string>& trial_columns() {
  static const std::vector<std::string> c = {
      "tool",         "family",   "phi_deg",    "delta_cm",   "trial", "action",
      "param",        "feasible", "effect_m",   "dx_m",       "dy_m",  "direction_deg",
      "rotation_deg", "touched",  "object_x_m", "object_y_m", "seed",  "aim_error_mm"};
  return c;
}

struct TrialsParams {
  std::string action = "drag";
  int64_t trials = 4;
  std::vector<double> values;
  int64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("action", action, "drag (values: theta_deg) or pull (values: alpha_cm)",
      one_of({"drag", "pull"}));
    v("trials", trials, "trials per tool-pose and value (the object is re-placed each time)",
      range(1, 1000));
    v("values", values,
      "action parameters; empty = the thesis's: drag theta 0..315 step 45, pull alpha -5..5 cm");
    v("seed", seed, "base seed; every action's seed derives from it and the action's identity");
    v("observe", observe,
      "also measure each effect as the robot sees it: the object located in the head camera's "
      "depth view of the table before and after the action (the arm withdrawn), in columns "
      "seen_effect_m, seen_dx_m, seen_dy_m, object_seen and effect_error_mm (the seen against "
      "the true displacement)");
    v("executor", executor,
      "local (the simulator in this process) or dds (simulator servers, affordflow sim serve; "
      "tools from files need servers started with --tools and the same files; same records)",
      one_of({"local", "dds"}));
    v("domain", domain, "executor dds: DDS domain id; -1 = AFFORDFLOW_DDS_DOMAIN or 0",
      range(-1, 232));
    v("window", window, "executor dds: requests in flight per server; 0 = 4", range(0, 4096));
    v("server_timeout_s", server_timeout_s,
      "executor dds: a server silent this long is dead and its requests go to another",
      range(0.1, 600.0));
    v("wait_servers_s", wait_servers_s, "executor dds: fail when no server is alive for this long",
      range(0.0, 86400.0));
  }
  bool observe = false;
  std::string executor = "local";
  int64_t domain = -1;
  int64_t window = 0;
  double server_timeout_s = 2.0;
  double wait_servers_s = 60.0;
};

/// Runs every action of a tool-pose (trials x values) in the simulator; emits one Record per
/// action, in a fixed order (trial-major, then value). ODE's quick-step solver draws from one
/// process-wide random generator, so the simulator serialises its steps within a process (see
/// sim/src/world.cpp); actions therefore run one after the other here, and more throughput
/// comes from more processes (simulator servers), not threads.
class ActionTrials : public Node {
 public:
  static constexpr const char* kType = "sim_action_trials";
  using Params = TrialsParams;
  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<Record> aim;
    OutputPort<Record> trials;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "Executes drag or pull trials for each tool-pose in the ODE simulator and emits one "
        "record per action: tool, family, phi_deg, delta_cm, trial, action, param, feasible, "
        "effect_m, dx_m, dy_m, direction_deg, rotation_deg, touched, object_x_m, object_y_m, "
        "seed, aim_error_mm. Infeasible actions have feasible 0 and effect 0. With `aim` "
        "connected, every action places and moves the tooltip the robot perceives instead of "
        "the true one (the true tool does the physics); aim_error_mm is their distance.");
    return {d.input<ToolPose>("pose", "the tool-pose to act with"),
            d.input<Record>("aim",
                            "optional: the perceived tooltip of the tool-pose (columns "
                            "tooltip_x, tooltip_y, tooltip_z, hand frame, metres, e.g. "
                            "estimate_pose's pose or tool_frame's frame), at its timestamp; a "
                            "record with ok 0 (no estimate) aims the grasp's nominal tooltip")
                .make_optional(),
            d.output<Record>("trials", "one record per action")};
  }
  ActionTrials(const Params& p, Ports ports) : p_(p), ports_(ports) {
    if (p_.values.empty()) {
      if (p_.action == "drag")
        for (int k = 0; k < 8; ++k) p_.values.push_back(45.0 * k);
      else
        for (int a = -5; a <= 5; ++a) p_.values.push_back(a);
    }
    std::vector<std::string> columns = trial_columns();
    if (p_.observe)
      for (const char* c :
           {"seen_effect_m", "seen_dx_m", "seen_dy_m", "object_seen", "effect_error_mm"})
        columns.emplace_back(c);
    columns_ = std::make_shared<const std::vector<std::string>>(std::move(columns));
  }
  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (p_.executor != "dds") return Status::Ok();
    RemoteOptions o;
    o.domain = static_cast<int>(p_.domain);
    o.window = static_cast<int>(p_.window);
    o.server_timeout_s = p_.server_timeout_s;
    o.wait_servers_s = p_.wait_servers_s;
    try {
      remote_ = make_remote_executor("dds", o);
    } catch (const std::exception& e) {
      return Status::Error(std::string("executor dds: ") + e.what());
    }
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override {
    const ToolPose& tp = ctx.get(ports_.pose);
    const size_t n = static_cast<size_t>(p_.trials) * p_.values.size();
    std::vector<uint64_t> seeds = action_seeds(tp);
    WorldConfig cfg;
    double aim_error_mm = 0;
    if (ctx.has(ports_.aim)) {
      const Record& a = ctx.get(ports_.aim);
      const std::string where = name_ + ": aim of tool-pose " + std::to_string(ctx.timestamp());
      try {
        // A failed estimate leaves the robot with the tooltip of the grasp it intended, which
        // in this simulator is the grasp it has.
        const bool ok = a.column_index("ok") < 0 || a.number("ok", where) != 0;
        if (ok) {
          const Eigen::Vector3d tip(a.number("tooltip_x", where), a.number("tooltip_y", where),
                                    a.number("tooltip_z", where));
          if (!tip.allFinite() || tip.norm() > 1.0)
            return Status::Error(where +
                                 ": the tooltip is not finite or more than 1 m from the "
                                 "hand");
          cfg.aim_tooltip_hand = tip;
          aim_error_mm = (tip - tooltip_in_hand(*tp.tool, tp.grasp)).norm() * 1000;
        }
      } catch (const std::exception& e) {
        return Status::Error(e.what());
      }
    }
    if (remote_) {
      // Every action goes to the servers at once; records leave in the in-process order, each
      // tool-pose's once all its results are back, while later tool-poses are in flight.
      // Tools from files go by name with their fingerprint: servers started with `--tools` and
      // the same files execute them, others refuse them with an error naming the tool.
      InFlight f{ctx.packet(ports_.pose), ctx.timestamp(), std::move(seeds), {}, aim_error_mm};
      for (size_t i = 0; i < n; ++i)
        f.tickets.push_back(remote_->submit(remote_action(tp.tool->name, tp.grasp, p_.action,
                                                          p_.values[i % p_.values.size()],
                                                          f.seeds[i], cfg.aim_tooltip_hand)));
      queued_ += n;
      in_flight_.push_back(std::move(f));
      while (!in_flight_.empty() && queued_ - in_flight_.front().tickets.size() >= kMaxQueued) {
        Status s = emit_oldest(ctx);
        if (!s.ok()) return s;
      }
      return Status::Ok();
    }
    std::vector<ActionResult> results(n);
    parallel_for(n, 1, [&](size_t i) {
      const double v = p_.values[i % p_.values.size()];
      results[i] = p_.action == "drag" ? drag(*tp.tool, tp.grasp, v, seeds[i], cfg)
                                       : pull(*tp.tool, tp.grasp, v, seeds[i], cfg);
    });
    emit_records(ctx, tp, ctx.timestamp(), results, seeds, aim_error_mm);
    return Status::Ok();
  }
  Status finish(ProcessContext& ctx) override {
    while (!in_flight_.empty()) {
      Status s = emit_oldest(ctx);
      if (!s.ok()) return s;
    }
    if (remote_) spdlog::info("{}: executor dds: {}", name_, remote_->summary());
    return Status::Ok();
  }

 private:
  /// Actions queued at the executor beyond the oldest tool-pose's (the executor bounds what is
  /// on the wire; this bounds what waits in this process).
  static constexpr size_t kMaxQueued = 256;
  struct InFlight {
    Packet pose;
    int64_t timestamp;
    std::vector<uint64_t> seeds;
    std::vector<uint64_t> tickets;
    double aim_error_mm = 0;
  };

  std::vector<uint64_t> action_seeds(const ToolPose& tp) const {
    const size_t n = static_cast<size_t>(p_.trials) * p_.values.size();
    std::vector<uint64_t> seeds(n);
    const std::string id =
        tp.tool->name + "/" + fmt(tp.grasp.phi_deg) + "/" + fmt(tp.grasp.delta_cm);
    for (size_t i = 0; i < n; ++i)
      seeds[i] = derive_seed(static_cast<uint64_t>(p_.seed),
                             p_.action + "/" + id + "/" + std::to_string(i / p_.values.size()) +
                                 "/" + fmt(p_.values[i % p_.values.size()]));
    return seeds;
  }

  Status emit_oldest(ProcessContext& ctx) {
    InFlight f = std::move(in_flight_.front());
    in_flight_.pop_front();
    queued_ -= f.tickets.size();
    std::vector<ActionResult> results;
    std::string error;
    for (uint64_t t : f.tickets) {
      try {
        results.push_back(remote_->wait(t));  // every ticket is waited for once
      } catch (const std::exception& e) {
        if (error.empty()) error = e.what();
      }
    }
    if (!error.empty()) return Status::Error("executor dds: " + error);
    emit_records(ctx, f.pose.get<ToolPose>(), f.timestamp, results, f.seeds, f.aim_error_mm);
    return Status::Ok();
  }

  void emit_records(ProcessContext& ctx, const ToolPose& tp, int64_t timestamp,
                    const std::vector<ActionResult>& results, const std::vector<uint64_t>& seeds,
                    double aim_error_mm) {
    const size_t n = results.size();
    for (size_t i = 0; i < n; ++i) {
      const ActionResult& r = results[i];
      auto rec = std::make_shared<Record>();
      rec->columns = columns_;
      rec->values = {tp.tool->name,
                     tp.tool->family,
                     tp.grasp.phi_deg,
                     tp.grasp.delta_cm,
                     static_cast<int64_t>(i / p_.values.size()),
                     p_.action,
                     p_.values[i % p_.values.size()],
                     static_cast<int64_t>(r.feasible ? 1 : 0),
                     r.effect_m,
                     r.dx_m,
                     r.dy_m,
                     r.direction_deg,
                     r.rotation_deg,
                     static_cast<int64_t>(r.touched ? 1 : 0),
                     r.object_start.x(),
                     r.object_start.y(),
                     std::to_string(seeds[i]),
                     aim_error_mm};
      if (p_.observe) observe_effect(r, p_.values[i % p_.values.size()], seeds[i], *rec);
      ctx.emit(ports_.trials, std::move(rec),
               timestamp * static_cast<int64_t>(n) + static_cast<int64_t>(i));
    }
  }

  /// The effect as the head camera sees it: the object located before and after the action.
  /// Computed here from the result's true start and displacement (not in the simulator), so it
  /// is the same for every executor. An action that was not executed moved nothing, which the
  /// robot knows without looking. An object out of the image gives NaN and object_seen 0.
  void observe_effect(const ActionResult& r, double value, uint64_t seed, Record& rec) const {
    const WorldConfig world;
    Box cube;
    cube.half = Eigen::Vector3d::Constant(world.cube_size / 2);
    cube.center = r.object_start;
    double dx = 0, dy = 0, error_mm = 0;
    bool seen = true;
    if (r.feasible) {
      CameraConfig head;
      const ObjectSighting before =
          observe_object(cube, world.table_z, derive_seed(seed, "before"), head);
      cube.center += Eigen::Vector3d(r.dx_m, r.dy_m, 0);
      cube.rotation = Eigen::AngleAxisd(r.rotation_deg * 3.14159265358979323846 / 180.0,
                                        Eigen::Vector3d::UnitZ())
                          .toRotationMatrix();
      // Afterwards the head looks halfway along the path the robot commanded (what it knows),
      // so the object is in view wherever the action left it: a pull ends 20 cm nearer the
      // robot, at the edge of the first view.
      if (before.seen) {
        constexpr double kRad = 3.14159265358979323846 / 180.0;
        const Eigen::Vector2d half_path =
            p_.action == "drag"
                ? 0.5 * 0.15 * Eigen::Vector2d(-std::sin(value * kRad), std::cos(value * kRad))
                : Eigen::Vector2d(0.5 * 0.20, 0);
        head.table_gaze.head<2>() = before.xy + half_path;
      }
      const ObjectSighting after =
          observe_object(cube, world.table_z, derive_seed(seed, "after"), head);
      seen = before.seen && after.seen;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      dx = seen ? after.xy.x() - before.xy.x() : nan;
      dy = seen ? after.xy.y() - before.xy.y() : nan;
      error_mm = seen ? std::hypot(dx - r.dx_m, dy - r.dy_m) * 1000 : nan;
    }
    rec.values.insert(rec.values.end(),
                      {std::hypot(dx, dy), dx, dy, static_cast<int64_t>(seen ? 1 : 0), error_mm});
  }

  Params p_;
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  std::string name_;
  std::unique_ptr<RemoteExecutor> remote_;
  std::deque<InFlight> in_flight_;
  size_t queued_ = 0;
};
AFFORDFLOW_REGISTER_NODE(ActionTrials);

struct ViewsParams {
  std::vector<double> views{0, 1, 2, 3, 4};
  int64_t choose = 0;
  int64_t seed = 1;
  bool noise = true;
  template <class V>
  void visit(V& v) {
    v("views", views,
      "exploration views to render (0..4: wrist rotations (0,0), (-40,-20), "
      "(30,-20), (0,-20), (0,30) deg)",
      [] {
        Constraint c = range(0, 4);
        c.min_size = 1;
        return c;
      }());
    v("choose", choose,
      "render only this many of `views` per tool-pose, drawn at random (from seed and the "
      "tool-pose); 0 = all",
      range(0, 5));
    v("seed", seed, "base seed of the depth noise");
    v("noise", noise, "stereo noise and holes (false: exact depth)");
    v("repeat", repeat,
      "frames of each view per tool-pose, each from its own observation pose (jitter_deg), e.g. "
      "one per trial so trials do not share a feature vector; views x repeat <= 16",
      range(1, 16));
    v("jitter_deg", jitter_deg,
      "observation pose randomised per frame: the wrist turned by up to this many degrees "
      "about each hand axis (uniform, from seed and the frame); 0 = the view exactly",
      range(0.0, 30.0));
  }
  int64_t repeat = 1;
  double jitter_deg = 0.0;
};

/// Renders the exploration views of each tool-pose with the simulated depth camera.
class CameraViews : public Node {
 public:
  static constexpr const char* kType = "sim_camera_views";
  using Params = ViewsParams;
  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<Record> aim;
    OutputPort<View> view;
    OutputPort<Image> depth;
    OutputPort<Image> color;
    OutputPort<Record> anchors;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "Renders each tool-pose held in front of the robot's eyes from the exploration views: a "
        "640x480 depth frame (metres) with stereo noise, a label and a colour image, the "
        "intrinsics and the camera and hand poses (the kinematics seg2cloud needs). View k of "
        "tool-pose i has timestamp i * 16 + k; with repeat r, frame j of view k has i * 16 + "
        "k * r + j. anchors: the tooltip's and the hand's image positions in each frame (for "
        "shape2d's rotation and crop), from the tooltip the robot perceives (aim) or else the "
        "true one, and the hand's pose, which its kinematics know.");
    return {d.input<ToolPose>("pose", "the tool-pose to show"),
            d.input<Record>("aim",
                            "optional: the perceived tooltip of the tool-pose (tooltip_x, "
                            "tooltip_y, tooltip_z, hand frame, metres; ok 0 = none), at its "
                            "timestamp, for the anchors")
                .make_optional(),
            d.output<View>("view", "frame + intrinsics + T_robot_camera + T_robot_hand"),
            d.output<Image>("depth", "depth, float metres, camera frame").frame("camera"),
            d.output<Image>("color", "shaded colour image, RGB").frame("camera"),
            d.output<Record>("anchors",
                             "tip_u, tip_v, hand_u, hand_v: the tooltip and the hand origin "
                             "projected into the frame, pixels")};
  }
  CameraViews(const Params& p, Ports ports) : p_(p), ports_(ports) {
    cfg_.noise = p.noise;
    anchor_columns_ = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"tip_u", "tip_v", "hand_u", "hand_v"});
  }
  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    const size_t frames = p_.views.size() * static_cast<size_t>(p_.repeat);
    if (frames > static_cast<size_t>(kViewsPerToolPose))
      return Status::Error(name_ + ": " + std::to_string(p_.views.size()) + " views x repeat " +
                           std::to_string(p_.repeat) + " = " + std::to_string(frames) +
                           " frames per tool-pose, more than the " +
                           std::to_string(kViewsPerToolPose) + " its timestamps can name");
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override {
    const ToolPose& tp = ctx.get(ports_.pose);
    Eigen::Vector3d tip = tooltip_in_hand(*tp.tool, tp.grasp);
    if (ctx.has(ports_.aim)) {
      const Record& a = ctx.get(ports_.aim);
      const std::string where = name_ + ": aim of tool-pose " + std::to_string(ctx.timestamp());
      try {
        if (a.column_index("ok") < 0 || a.number("ok", where) != 0) {
          tip = Eigen::Vector3d(a.number("tooltip_x", where), a.number("tooltip_y", where),
                                a.number("tooltip_z", where));
          if (!tip.allFinite() || tip.norm() > 1.0)
            return Status::Error(where +
                                 ": the tooltip is not finite or more than 1 m from the "
                                 "hand");
        }
      } catch (const std::exception& e) {
        return Status::Error(e.what());
      }
    }
    std::vector<double> chosen = p_.views;
    if (p_.choose > 0 && static_cast<size_t>(p_.choose) < chosen.size()) {
      std::mt19937_64 gen(derive_seed(
          static_cast<uint64_t>(p_.seed),
          "choose/" + tp.tool->name + "/" + fmt(tp.grasp.phi_deg) + "/" + fmt(tp.grasp.delta_cm)));
      std::shuffle(chosen.begin(), chosen.end(), gen);
      chosen.resize(static_cast<size_t>(p_.choose));
      std::sort(chosen.begin(), chosen.end());
    }
    const std::string id =
        tp.tool->name + "/" + fmt(tp.grasp.phi_deg) + "/" + fmt(tp.grasp.delta_cm) + "/";
    for (size_t vi = 0; vi < chosen.size(); ++vi) {
      const int k = static_cast<int>(chosen[vi]);
      for (int64_t j = 0; j < p_.repeat; ++j) {
        // Frame 0 of a view keeps the seed it always had, so repeat 1 renders the same bytes.
        const std::string frame = std::to_string(k) + (j == 0 ? "" : "/" + std::to_string(j));
        const uint64_t seed = derive_seed(static_cast<uint64_t>(p_.seed), "view/" + id + frame);
        CameraConfig cfg = cfg_;
        if (p_.jitter_deg > 0) {
          std::mt19937_64 gen(derive_seed(static_cast<uint64_t>(p_.seed), "jitter/" + id + frame));
          std::uniform_real_distribution<double> u(-p_.jitter_deg, p_.jitter_deg);
          constexpr double kRad = 3.14159265358979323846 / 180.0;
          const double ax = u(gen) * kRad, ay = u(gen) * kRad, az = u(gen) * kRad;
          cfg.wrist_offset = (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
        }
        auto view = std::make_shared<View>(render_view(*tp.tool, tp.grasp, k, seed, cfg));
        view->tool_pose = ctx.timestamp();
        view->view = k;
        const int slot =
            static_cast<int>(p_.repeat == 1 ? k : static_cast<int64_t>(vi) * p_.repeat + j);
        const int64_t ts = view_timestamp(view->tool_pose, slot);
        ctx.emit(ports_.anchors, anchors(*view, tip), ts);
        ctx.emit(ports_.depth, std::make_shared<const Image>(view->depth), ts);
        ctx.emit(ports_.color, std::make_shared<const Image>(view->color), ts);
        ctx.emit(ports_.view, std::move(view), ts);
      }
    }
    return Status::Ok();
  }

 private:
  /// The tooltip (hand frame) and the hand origin projected into the view's image.
  std::shared_ptr<Record> anchors(const View& v, const Eigen::Vector3d& tip_hand) const {
    const Eigen::Isometry3d T_cam_hand = v.T_robot_camera.inverse() * v.T_robot_hand;
    auto project = [&](const Eigen::Vector3d& p_hand) {
      const Eigen::Vector3d c = T_cam_hand * p_hand;
      return Eigen::Vector2d(v.intrinsics.fx * c.x() / c.z() + v.intrinsics.cx,
                             v.intrinsics.fy * c.y() / c.z() + v.intrinsics.cy);
    };
    const Eigen::Vector2d t = project(tip_hand), h = project(Eigen::Vector3d::Zero());
    auto rec = std::make_shared<Record>();
    rec->columns = anchor_columns_;
    rec->values = {t.x(), t.y(), h.x(), h.y()};
    return rec;
  }

  Params p_;
  Ports ports_;
  CameraConfig cfg_;
  std::string name_;
  std::shared_ptr<const std::vector<std::string>> anchor_columns_;
};
AFFORDFLOW_REGISTER_NODE(CameraViews);

}  // namespace
}  // namespace affordflow::sim
