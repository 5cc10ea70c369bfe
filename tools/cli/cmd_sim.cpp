// `affordflow sim ...`: the simulator from the command line.
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#ifdef AFFORDFLOW_WITH_SIM_SERVICE
#include "affordflow/sim_service/server.h"
#endif
#include "affordflow/engine/stop_signal.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "cli/commands.h"
#include "cli/supervisor.h"
#include "table_picture.h"
#include "tool_loading.h"

namespace affordflow::cli {

namespace fs = std::filesystem;

namespace {

/// A built-in tool by name, or a tool file put in the canonical hand frame from `frame`.
sim::ToolModel load_tool(const std::string& name, const std::string& frame = "auto") {
  if (name.find('/') != std::string::npos || fs::path(name).has_extension())
    return sim::load_tool_in_frame(name, sim::parse_tool_file_frame(frame));
  return sim::tool_by_name(name);
}

constexpr const char* kFrameHelp =
    "frame of a tool file: canonical (the canonical hand frame), thesis (the thesis "
    "simulator's .x meshes), shape (any frame: canonized from the shape) or auto (canonical "
    "when it looks canonical, else shape)";

nlohmann::json result_json(const sim::ActionResult& r) {
  nlohmann::json j{{"feasible", r.feasible},
                   {"effect_m", r.effect_m},
                   {"dx_m", r.dx_m},
                   {"dy_m", r.dy_m},
                   {"direction_deg", r.direction_deg},
                   {"rotation_deg", r.rotation_deg},
                   {"touched", r.touched},
                   {"object_start_m", {r.object_start.x(), r.object_start.y(), r.object_start.z()}},
                   {"object_end_m", {r.object_end.x(), r.object_end.y(), r.object_end.z()}},
                   {"sim_time_s", r.sim_time_s},
                   {"steps", r.steps}};
  if (!r.feasible) j["reason"] = r.reason;
  return j;
}

/// A displacement's direction the way --theta counts it (0 right, 90 away, 270 towards), where
/// R's x points back from the robot and y to its right.
double as_theta_deg(double dx, double dy) {
  const double deg = std::atan2(-dx, dy) * 180.0 / M_PI;
  return deg < -0.05 ? deg + 360.0 : std::abs(deg);
}

void print_result(const sim::ActionResult& r, bool json) {
  if (json) {
    std::cout << result_json(r).dump(2) << "\n";
    return;
  }
  if (!r.feasible) {
    std::cout << "infeasible: " << r.reason << "\n";
    return;
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "effect %.4f m (dx %.4f, dy %.4f; direction %.1f deg in R, %.1f deg as --theta "
                "counts; rotation %.1f deg)%s\n"
                "object (%.4f, %.4f) -> (%.4f, %.4f) m; %.2f s simulated in %d steps\n",
                r.effect_m, r.dx_m, r.dy_m, r.direction_deg, as_theta_deg(r.dx_m, r.dy_m),
                r.rotation_deg, r.touched ? "" : "; the tool never touched the object",
                r.object_start.x(), r.object_start.y(), r.object_end.x(), r.object_end.y(),
                r.sim_time_s, r.steps);
  std::cout << line;
}

template <class F>
void guarded(int* exit_code, F&& f) {
  try {
    f();
    *exit_code = 0;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    *exit_code = 1;
  }
}

}  // namespace

void add_sim_command(CLI::App& app, int* exit_code) {
  auto* sim = app.add_subcommand("sim", "the ODE simulator: tools, actions, camera views");
  sim->require_subcommand(1);

  {
    auto* cmd = sim->add_subcommand("tools", "list the built-in tool library");
    auto json = std::make_shared<bool>(false);
    cmd->add_flag("--json", *json, "machine-readable output");
    cmd->callback([=]() {
      guarded(exit_code, [&] {
        nlohmann::json arr = nlohmann::json::array();
        for (const auto& t : sim::default_library()) {
          if (*json) {
            arr.push_back({{"name", t.name},
                           {"family", t.family},
                           {"points", t.cloud.size()},
                           {"boxes", t.boxes.size()},
                           {"tooltip_m", {t.tooltip.x(), t.tooltip.y(), t.tooltip.z()}},
                           {"shape", t.shape}});
          } else {
            char line[200];
            std::snprintf(line, sizeof line, "%-8s %-7s %5zu points, tooltip (%.3f, %.3f, %.3f) m",
                          t.name.c_str(), t.family.c_str(), t.cloud.size(), t.tooltip.x(),
                          t.tooltip.y(), t.tooltip.z());
            std::cout << line << "\n";
          }
        }
        if (*json) std::cout << arr.dump(2) << "\n";
      });
    });
  }

  struct ActionArgs {
    std::string tool;
    std::string frame = "auto";
    double phi = 0, delta = 0, tilt = 0, theta = 0, alpha = 0;
    uint64_t seed = 1;
    bool json = false;
  };
  for (const char* action : {"drag", "pull"}) {
    const bool is_drag = std::string(action) == "drag";
    auto* cmd = sim->add_subcommand(
        action, is_drag ? "drag the cube 15 cm in direction theta and print the effect"
                        : "pull the cube 20 cm towards the robot with lateral offset alpha");
    auto a = std::make_shared<ActionArgs>();
    cmd->add_option("--tool", a->tool, "built-in tool name (rake0 ...) or a tool file")->required();
    cmd->add_option("--phi", a->phi, "grasp orientation, degrees (-90 right, 0 front, 90 left)")
        ->required()
        ->check(CLI::Range(-180.0, 180.0));
    cmd->add_option("--delta", a->delta, "grasp displacement along the handle, cm")
        ->check(CLI::Range(-10.0, 10.0));
    cmd->add_option("--tilt", a->tilt,
                    "grasp tilt about the hand's Z, degrees (the thesis's simulator: 45); the "
                    "wrist turns it back for the action, so the effect is the untilted one's")
        ->check(CLI::Range(-90.0, 90.0));
    cmd->add_option("--frame", a->frame, kFrameHelp)
        ->check(CLI::IsMember({"canonical", "thesis", "shape", "auto"}));
    if (is_drag)
      cmd->add_option("--theta", a->theta, "direction, degrees (0 right, 90 away, 270 towards)")
          ->required();
    else
      cmd->add_option("--alpha", a->alpha, "lateral offset, cm (-5..5 in the thesis)")
          ->required()
          ->check(CLI::Range(-20.0, 20.0));
    cmd->add_option("--seed", a->seed, "seed of the object's start position");
    cmd->add_flag("--json", a->json, "machine-readable output");
    cmd->callback([=]() {
      guarded(exit_code, [&] {
        const sim::ToolModel tool = load_tool(a->tool, a->frame);
        const sim::Grasp g{a->phi, a->delta, a->tilt};
        print_result(
            is_drag ? sim::drag(tool, g, a->theta, a->seed) : sim::pull(tool, g, a->alpha, a->seed),
            a->json);
      });
    });
  }

  {
    auto* cmd = sim->add_subcommand(
        "scene", "a seeded table-cleaning scene: its objects, their zones, and a top view");
    auto seed = std::make_shared<uint64_t>(1);
    auto json = std::make_shared<bool>(false);
    auto picture = std::make_shared<std::string>();
    cmd->add_option("--seed", *seed, "scene seed");
    cmd->add_flag("--json", *json, "machine-readable output");
    cmd->add_option("--picture", *picture, "write the top view (zones, drop box, objects) as PNG");
    cmd->callback([=]() {
      guarded(exit_code, [&] {
        const sim::TableZones zones;
        const auto objects = sim::random_table_scene(*seed);
        if (!picture->empty() && !cv::imwrite(*picture, sim::table_top_view(zones, objects)))
          throw std::runtime_error("cannot write " + *picture);
        if (*json) {
          nlohmann::json j = nlohmann::json::array();
          for (const auto& o : objects)
            j.push_back({{"shape", o.shape},
                         {"x_m", o.xy.x()},
                         {"y_m", o.xy.y()},
                         {"yaw_deg", o.yaw_deg},
                         {"size_m", {o.size.x(), o.size.y(), o.size.z()}},
                         {"zone", sim::zone_name(zones.zone_of(o.xy))}});
          std::cout << nlohmann::json{{"seed", *seed}, {"objects", j}}.dump(2) << "\n";
          return;
        }
        for (size_t i = 0; i < objects.size(); ++i) {
          const auto& o = objects[i];
          char line[200];
          std::snprintf(line, sizeof line,
                        "%zu %-8s at (%.3f, %.3f) m, yaw %5.1f deg, %.1f x %.1f x %.1f cm: %s\n", i,
                        o.shape.c_str(), o.xy.x(), o.xy.y(), o.yaw_deg, 100 * o.size.x(),
                        100 * o.size.y(), 100 * o.size.z(), sim::zone_name(zones.zone_of(o.xy)));
          std::cout << line;
        }
        if (!picture->empty()) std::cout << "wrote " << *picture << "\n";
      });
    });
  }

  {
    auto* cmd = sim->add_subcommand("render", "render a depth/colour/label view of a held tool");
    auto a = std::make_shared<ActionArgs>();
    auto view = std::make_shared<int>(0);
    auto out = std::make_shared<std::string>();
    cmd->add_option("--tool", a->tool, "built-in tool name or a tool file")->required();
    cmd->add_option("--phi", a->phi, "grasp orientation, degrees")->required();
    cmd->add_option("--delta", a->delta, "grasp displacement, cm");
    cmd->add_option("--tilt", a->tilt, "grasp tilt about the hand's Z, degrees")
        ->check(CLI::Range(-90.0, 90.0));
    cmd->add_option("--frame", a->frame, kFrameHelp)
        ->check(CLI::IsMember({"canonical", "thesis", "shape", "auto"}));
    cmd->add_option("--view", *view, "exploration view 0..4")->check(CLI::Range(0, 4));
    cmd->add_option("--seed", a->seed, "noise seed");
    cmd->add_option("--out", *out, "output directory")->required();
    cmd->callback([=]() {
      guarded(exit_code, [&] {
        const sim::ToolModel tool = load_tool(a->tool, a->frame);
        const sim::View v = sim::render_view(tool, {a->phi, a->delta, a->tilt}, *view, a->seed);
        fs::create_directories(*out);
        Image mm = sim::depth_to_mm16(v.depth);
        cv::Mat depth(mm.height, mm.width, CV_16UC1, mm.data.data());
        cv::Mat rgb(v.color.height, v.color.width, CV_8UC3,
                    const_cast<uint8_t*>(v.color.data.data()));
        cv::Mat bgr;
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
        cv::Mat label(v.label.height, v.label.width, CV_16UC1,
                      const_cast<uint8_t*>(v.label.data.data()));
        const std::string stem =
            (fs::path(*out) / (tool.name + "_view" + std::to_string(*view))).string();
        if (!cv::imwrite(stem + "_depth_mm.png", depth) || !cv::imwrite(stem + "_color.png", bgr) ||
            !cv::imwrite(stem + "_label.png", label))
          throw std::runtime_error("cannot write PNG files under " + *out);
        const auto& in = v.intrinsics;
        nlohmann::json meta{{"intrinsics",
                             {{"width", in.width},
                              {"height", in.height},
                              {"fx", in.fx},
                              {"fy", in.fy},
                              {"cx", in.cx},
                              {"cy", in.cy}}},
                            {"depth_png", "uint16 millimetres, 0 = no measurement"},
                            {"label_png", "uint16: 0 background, 1 tool, 2 hand, 3 table"}};
        auto mat = [](const Eigen::Isometry3d& t) {
          nlohmann::json m = nlohmann::json::array();
          for (int r = 0; r < 4; ++r) m.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
          return m;
        };
        meta["T_robot_camera"] = mat(v.T_robot_camera);
        meta["T_robot_hand"] = mat(v.T_robot_hand);
        std::ofstream(stem + ".json") << meta.dump(2) << "\n";
        std::cout << "wrote " << stem << "_{depth_mm,color,label}.png and " << stem << ".json\n";
      });
    });
  }

#ifdef AFFORDFLOW_WITH_SIM_SERVICE
  {
    auto* cmd = sim->add_subcommand(
        "serve",
        "answer action requests over DDS (topics rt/affordflow/sim/{request,result,servers}) "
        "until SIGINT/SIGTERM");
    struct ServeArgs {
      int workers = 1;
      int domain = -1;
      std::string profile, name;
      std::vector<std::string> tools;
      std::string tool_frame = "auto";
      std::string thesis_tools;
    };
    auto a = std::make_shared<ServeArgs>();
    cmd->add_option("--workers", a->workers,
                    "server processes (the simulator runs one step at a time per process)")
        ->check(CLI::Range(1, 256));
    cmd->add_option("--domain", a->domain, "DDS domain id (default AFFORDFLOW_DDS_DOMAIN or 0)")
        ->check(CLI::Range(0, 232));
    cmd->add_option("--dds-profile", a->profile,
                    "local (default: this machine only), network, secure (network with DDS "
                    "Security), or a Fast DDS XML file");
    cmd->add_option("--name", a->name, "server name (default hostname:pid; workers add /k)");
    cmd->add_option("--tools", a->tools,
                    "tool files or directories the server knows besides the built-in tools "
                    "(as sim_tool_poses's tool_files; clients send each tool's fingerprint and "
                    "a server with another tool of that name answers with an error)");
    cmd->add_option("--tool-frame", a->tool_frame, kFrameHelp)
        ->check(CLI::IsMember({"canonical", "thesis", "shape", "auto"}));
    cmd->add_option("--thesis-tools", a->thesis_tools,
                    "the thesis's tool set (its folder with meshes/), known as sim_tool_poses "
                    "with library: thesis knows it");
    cmd->callback([=]() {
      try {
        std::vector<sim::ToolModel> known;
        for (const auto& path : a->tools)
          for (auto& t : sim::load_tools_in_frame(path, sim::parse_tool_file_frame(a->tool_frame)))
            known.push_back(std::move(t));
        if (!a->thesis_tools.empty())
          for (auto& t : sim::thesis_tool_set(a->thesis_tools)) known.push_back(std::move(t));
        for (auto& t : known) {
          spdlog::info("sim serve: tool {} from {}", t.name, t.source);
          sim::remember_tool(std::make_shared<const sim::ToolModel>(std::move(t)));
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: sim serve: %s\n", e.what());
        *exit_code = 2;
        return;
      }
      std::atomic<int>* stop_requests = install_stop_signals();
      if (a->workers > 1) {
        // One server per process (the simulator steps one world at a time per process), each
        // this executable again with one worker, under the supervisor that runs a graph's
        // processes: output prefixed by worker, all stopped when one fails or on SIGINT/SIGTERM,
        // and none left behind when this process dies.
        std::string base = a->name;
        if (base.empty()) {
          char host[256] = {};
          if (::gethostname(host, sizeof host - 1) != 0 || !host[0]) std::strcpy(host, "host");
          base = std::string(host) + ":" + std::to_string(::getpid());
        }
        std::vector<ChildProcess> children;
        for (int k = 0; k < a->workers; ++k) {
          ChildProcess c;
          c.name = base + "/" + std::to_string(k);
          c.args = {"sim", "serve", "--workers", "1", "--name", c.name};
          if (a->domain >= 0) c.args.insert(c.args.end(), {"--domain", std::to_string(a->domain)});
          if (!a->profile.empty()) c.args.insert(c.args.end(), {"--dds-profile", a->profile});
          for (const auto& t : a->tools) c.args.insert(c.args.end(), {"--tools", t});
          c.args.insert(c.args.end(), {"--tool-frame", a->tool_frame});
          if (!a->thesis_tools.empty())
            c.args.insert(c.args.end(), {"--thesis-tools", a->thesis_tools});
          children.push_back(std::move(c));
        }
        Supervisor supervisor;
        std::string error;
        if (!supervisor.start(std::move(children), &error)) {
          std::fprintf(stderr, "error: sim serve: %s\n", error.c_str());
          *exit_code = 1;
          return;
        }
        supervisor.run(stop_requests, std::chrono::milliseconds(10000));
        *exit_code = supervisor.any_failed() ? 1 : 0;
        return;
      }
      sim_service::SimServerOptions o;
      o.domain = a->domain;
      o.profile = a->profile;
      o.name = a->name;
      *exit_code = sim_service::serve_simulator(o);
    });
  }
#endif

  {
    auto* cmd =
        sim->add_subcommand("export", "write a tool's mesh (.obj .ply .stl) or cloud (.pcd)");
    auto tool = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto frame = std::make_shared<std::string>("auto");
    cmd->add_option("--tool", *tool, "built-in tool name or a tool file")->required();
    cmd->add_option("--out", *out, "output file, in the canonical hand frame")->required();
    cmd->add_option("--frame", *frame, kFrameHelp)
        ->check(CLI::IsMember({"canonical", "thesis", "shape", "auto"}));
    cmd->callback([=]() {
      guarded(exit_code, [&] {
        sim::export_tool(load_tool(*tool, *frame), *out);
        std::cout << "wrote " << *out << "\n";
      });
    });
  }
}

}  // namespace affordflow::cli
