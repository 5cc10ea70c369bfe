// `affordflow incorporate frame|pose|canonize|recognize|accuracy`: tool incorporation from the
// command line.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "affordflow/common/parallel.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "cli/commands.h"
#include "incorporation_accuracy.h"
#include "io/cloud_io.h"
#include "perception/cloud_filters.h"
#include "perception/incorporation.h"
#include "perception/kdtree.h"
#include "perception/recognition.h"
#include "perception/tool_frame.h"
#include "recognition_training.h"
#include "tool_loading.h"

namespace affordflow::cli {

namespace fs = std::filesystem;

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

bool read_or_report(const std::string& path, PointCloud& out) {
  CloudReadResult r = read_cloud_file(path, true);
  if (!r.error.empty()) {
    std::cerr << "error: " << r.error << "\n";
    return false;
  }
  out = std::move(r.cloud);
  return true;
}

int run_frame(const std::string& path, bool json) {
  PointCloud cloud;
  if (!read_or_report(path, cloud)) return 1;
  const ToolFrame f = estimate_tool_frame(cloud);
  if (!f.ok) {
    std::cerr << "error: " << path << ": " << f.error << "\n";
    return 1;
  }
  const GraspAngles g = grasp_angles(f.base);
  nlohmann::json j{
      {"points", cloud.size()},
      {"origin", vec(f.centroid)},
      {"axes",
       {{"eff", vec(f.axes.col(0))}, {"han", vec(f.axes.col(1))}, {"sym", vec(f.axes.col(2))}}},
      {"base_origin", vec(f.base.translation())},
      {"tooltip", vec(f.tooltip)},
      {"stick", f.stick},
      {"phi_deg", g.phi_deg},
      {"delta_cm", g.delta_cm},
      {"tilt_deg", g.tilt_deg}};
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("origin   %.4f %.4f %.4f\n", f.centroid.x(), f.centroid.y(), f.centroid.z());
    for (int k = 0; k < 3; ++k)
      std::printf("%s  %.4f %.4f %.4f\n",
                  k == 0   ? "f_eff"
                  : k == 1 ? "f_han"
                           : "f_sym",
                  f.axes(0, k), f.axes(1, k), f.axes(2, k));
    const Eigen::Vector3d b = f.base.translation();
    std::printf("base     %.4f %.4f %.4f\ntooltip  %.4f %.4f %.4f%s\n", b.x(), b.y(), b.z(),
                f.tooltip.x(), f.tooltip.y(), f.tooltip.z(), f.stick ? " (stick: handle end)" : "");
    std::printf("pose of b: phi %.1f deg, delta %.2f cm, tilt %.1f deg\n", g.phi_deg, g.delta_cm,
                g.tilt_deg);
  }
  return 0;
}

int run_pose(const std::string& model_path, const std::string& view_path, bool json) {
  PointCloud model, view;
  if (!read_or_report(model_path, model) || !read_or_report(view_path, view)) return 1;
  std::unique_ptr<PoseEstimator> est;
  try {
    est = std::make_unique<PoseEstimator>(model);
  } catch (const std::exception& e) {
    std::cerr << "error: " << model_path << ": " << e.what() << "\n";
    return 1;
  }
  const PoseEstimate e = est->estimate_cloud(view, nullptr);
  if (!e.ok) {
    if (json) std::cout << nlohmann::json{{"ok", false}, {"error", e.error}}.dump(2) << "\n";
    std::cerr << "error: pose estimation failed: " << e.error << "\n";
    return 1;
  }
  nlohmann::json P = nlohmann::json::array();
  for (int i = 0; i < 4; ++i)
    P.push_back({e.P.matrix()(i, 0), e.P.matrix()(i, 1), e.P.matrix()(i, 2), e.P.matrix()(i, 3)});
  if (json) {
    std::cout << nlohmann::json{{"ok", true},
                                {"P", P},
                                {"phi_deg", e.grasp.phi_deg},
                                {"delta_cm", e.grasp.delta_cm},
                                {"tilt_deg", e.grasp.tilt_deg},
                                {"tooltip", vec(e.tooltip)},
                                {"fitness_rmse_mm", e.rmse_m * 1000},
                                {"inlier_pct", e.inlier_fraction * 100}}
                     .dump(2)
              << "\n";
  } else {
    for (int i = 0; i < 4; ++i)
      std::printf("P  %8.4f %8.4f %8.4f %8.4f\n", e.P.matrix()(i, 0), e.P.matrix()(i, 1),
                  e.P.matrix()(i, 2), e.P.matrix()(i, 3));
    std::printf(
        "phi %.1f deg, delta %.2f cm, tilt %.1f deg\ntooltip %.4f %.4f %.4f\n"
        "fitness: rmse %.2f mm, %.1f%% of the view fits\n",
        e.grasp.phi_deg, e.grasp.delta_cm, e.grasp.tilt_deg, e.tooltip.x(), e.tooltip.y(),
        e.tooltip.z(), e.rmse_m * 1000, e.inlier_fraction * 100);
  }
  return 0;
}

/// A tool model file in any frame written in the canonical hand frame.
int run_canonize(const std::string& in_path, const std::string& out_path, double min_end_ratio,
                 bool json) {
  sim::ToolModel tool;
  try {
    tool = sim::load_tool_file(in_path);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const Canonization c = canonize_model(tool.cloud, {}, min_end_ratio);
  if (!c.ok) {
    std::cerr << "error: " << in_path << ": " << c.error << "\n";
    return 1;
  }
  const Eigen::Isometry3d& T = c.to_canonical;
  for (auto& v : tool.mesh.vertices) v = T * v;
  tool.cloud = transform_cloud(tool.cloud, T, "tool");
  tool.tooltip = c.tooltip;
  try {
    sim::export_tool(tool, out_path);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  // The model's own frame seen from the canonical one: where the handle's end and axes were.
  const GraspAngles g = grasp_angles(c.frame.base);
  nlohmann::json P = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    P.push_back({T.matrix()(i, 0), T.matrix()(i, 1), T.matrix()(i, 2), T.matrix()(i, 3)});
  const char* side = c.handle_side == HandleSide::Shape ? "shape" : "origin";
  if (json) {
    std::cout << nlohmann::json{{"model", in_path},
                                {"out", out_path},
                                {"points", tool.cloud.size()},
                                {"stick", c.frame.stick},
                                {"handle_side", side},
                                {"end_spread_ratio", c.end_spread_ratio},
                                {"end_spreads_m", {c.handle_end_spread_m, c.effector_end_spread_m}},
                                {"tooltip", vec(c.tooltip)},
                                {"to_canonical", P},
                                {"handle_end_in_model", vec(c.frame.base.translation())},
                                {"phi_deg", g.phi_deg},
                                {"tilt_deg", g.tilt_deg},
                                {"roll_deg", g.roll_deg}}
                     .dump(2)
              << "\n";
  } else {
    const Eigen::Vector3d b = c.frame.base.translation();
    std::printf(
        "handle end (grasp point) in the model's frame %.4f %.4f %.4f m, from the %s%s\n"
        "tooltip (canonical) %.4f %.4f %.4f m\n"
        "model -> canonical: phi %.1f deg, tilt %.1f deg, roll %.1f deg of the model's frame\n"
        "wrote %s\n",
        b.x(), b.y(), b.z(),
        c.handle_side == HandleSide::Shape ? "shape (the end whose cross-section spreads least)"
                                           : "model's origin (both ends alike)",
        c.frame.stick ? "; a stick: the tooltip is the handle's other end" : "", c.tooltip.x(),
        c.tooltip.y(), c.tooltip.z(), g.phi_deg, g.tilt_deg, g.roll_deg, out_path.c_str());
  }
  return 0;
}

struct RecognizeArgs {
  std::vector<std::string> known;
  std::string view;
  int training_views = 24;
  int64_t seed = 1;
  int candidates = 3;
  bool json = false;
};

/// Known tools from names, files and directories (an existing path is a file or directory).
std::vector<sim::ToolModel> known_tools(const std::vector<std::string>& entries) {
  if (entries.empty()) return sim::default_library();
  std::vector<sim::ToolModel> tools;
  for (const auto& e : entries) {
    std::error_code ec;
    if (fs::exists(e, ec)) {
      for (auto& t : sim::load_tools_in_frame(e, sim::ToolFileFrame::Auto))
        tools.push_back(std::move(t));
    } else {
      tools.push_back(sim::tool_by_name(e));
    }
  }
  return tools;
}

int run_recognize(const RecognizeArgs& a) {
  PointCloud view;
  if (!read_or_report(a.view, view)) return 1;
  std::unique_ptr<ToolRecognizer> rec;
  try {
    sim::RecognizerTraining training;
    training.views = a.training_views;
    training.seed = static_cast<uint64_t>(a.seed);
    RecognitionParams params;
    params.candidates = a.candidates;
    rec = sim::make_recognizer(known_tools(a.known), training, params);
  } catch (const std::exception& e) {
    std::cerr << "error: --known: " << e.what() << "\n";
    return 1;
  }
  // A bare cloud carries no camera: pose estimation's free-space check is off.
  const Recognition r = rec->recognize_cloud(view, nullptr);
  if (!r.error.empty()) {
    std::cerr << "error: " << a.view << ": " << r.error << "\n";
    return 1;
  }
  nlohmann::json cands = nlohmann::json::array();
  for (const RecognitionCandidate& c : r.candidates) {
    nlohmann::json j{{"tool", rec->tool(c.tool).name},
                     {"family", rec->tool(c.tool).family},
                     {"distance", c.distance},
                     {"verified", c.verified}};
    if (c.verified) {
      j["fits"] = c.fits;
      if (c.fits) j["explained_pct"] = 100 * c.explained;
      if (!c.fits) j["why"] = c.why;
    }
    cands.push_back(j);
  }
  if (a.json) {
    nlohmann::json j{{"known", r.known}, {"candidates", cands}};
    if (r.known) {
      j["tool"] = r.name;
      j["family"] = r.family;
      j["confidence"] = r.confidence;
      j["phi_deg"] = r.pose.grasp.phi_deg;
      j["delta_cm"] = r.pose.grasp.delta_cm;
      j["tilt_deg"] = r.pose.grasp.tilt_deg;
      j["tooltip"] = vec(r.pose.tooltip);
      j["fitness_rmse_mm"] = r.pose.rmse_m * 1000;
    } else {
      j["reason"] = r.reason;
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (r.known) {
    std::printf(
        "tool %s (%s), confidence %.2f\nphi %.1f deg, delta %.2f cm, tilt %.1f deg\n"
        "tooltip %.4f %.4f %.4f\nfitness: rmse %.2f mm\n",
        r.name.c_str(), r.family.c_str(), r.confidence, r.pose.grasp.phi_deg, r.pose.grasp.delta_cm,
        r.pose.grasp.tilt_deg, r.pose.tooltip.x(), r.pose.tooltip.y(), r.pose.tooltip.z(),
        r.pose.rmse_m * 1000);
  } else {
    std::printf("unknown: %s\n", r.reason.c_str());
  }
  std::printf("candidates:");
  for (const auto& c : cands) {
    std::printf(" %s (%.3f%s)", c["tool"].get<std::string>().c_str(), c["distance"].get<double>(),
                !c["verified"].get<bool>() ? ""
                : c["fits"].get<bool>()    ? ", fits"
                                           : ", rejected");
  }
  std::printf("\n");
  return 0;
}

int run_accuracy(const std::string& out_path, const std::string& tools_dir, int threads,
                 int limit) {
  std::vector<sim::ToolModel> tools;
  if (tools_dir.empty()) {
    tools = sim::default_library();
  } else {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(tools_dir))
      if (e.is_regular_file()) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files)
      tools.push_back(sim::load_tool_in_frame(f, sim::ToolFileFrame::Auto));
  }
  if (limit > 0 && static_cast<size_t>(limit) < tools.size())
    tools.resize(static_cast<size_t>(limit));
  const std::vector<double> phis{-90, 0, 90};
  std::vector<sim::AccuracyRow> rows(tools.size() * phis.size());
  std::vector<int> periods(tools.size());
  parallel_for(tools.size(), threads,
               [&](size_t t) { periods[t] = sim::symmetry_period(tools[t]); });
  parallel_for(rows.size(), threads, [&](size_t i) {
    const sim::ToolModel& tool = tools[i / phis.size()];
    const sim::Grasp g{phis[i % phis.size()], 0};
    sim::AccuracyRow& r = rows[i];
    r.tool = tool.name;
    r.family = tool.family;
    r.phi = g.phi_deg;
    r.symmetry_period = periods[i / phis.size()];
    std::vector<CameraView> views;
    for (int k = 0; k < 5; ++k)
      views.push_back(sim::render_view(
          tool, g, k,
          sim::derive_seed(
              1, "accuracy/" + tool.name + "/" + std::to_string(i) + "/" + std::to_string(k))));
    const Eigen::Vector3d tip = sim::tooltip_in_hand(tool, g);
    auto t0 = std::chrono::steady_clock::now();
    const Reconstruction rec = reconstruct(views, ReconstructParams{});
    auto t1 = std::chrono::steady_clock::now();
    r.rec_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    r.rec_rejected = rec.rejected;
    if (rec.error.empty()) {
      r.nn_mm = 1000 * sim::mean_surface_distance(tool, g, rec.model.points);
      const ToolFrame f = estimate_tool_frame(rec.model);
      if (f.ok) {
        r.rec_tip_mm = 1000 * (f.tooltip - tip).norm();
        r.rec_phi_err =
            sim::phi_error_deg(grasp_angles(f.base).phi_deg, g.phi_deg, r.symmetry_period);
      }
    } else {
      r.error = rec.error;
    }
    try {
      const PoseEstimator est(tool.cloud);
      t0 = std::chrono::steady_clock::now();
      const PoseEstimate e = est.estimate(views);
      t1 = std::chrono::steady_clock::now();
      r.pose_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      r.pose_ok = e.ok;
      if (e.ok) {
        r.pose_tip_mm = 1000 * (e.tooltip - tip).norm();
        r.pose_phi_err = sim::phi_error_deg(e.grasp.phi_deg, g.phi_deg, r.symmetry_period);
      } else {
        r.error += (r.error.empty() ? "" : "; ") + e.error;
      }
    } catch (const std::exception& ex) {
      r.error += std::string("; ") + ex.what();
    }
  });
  const nlohmann::json j = sim::accuracy_json(rows);
  std::ofstream out(out_path);
  out << j.dump(2) << "\n";
  if (!out) {
    std::cerr << "error: " << out_path << ": write failed\n";
    return 1;
  }
  std::printf("%-8s %6s %8s %9s %9s %8s %9s %9s\n", "family", "poses", "nn_mm", "tip_med",
              "tip<=1cm", "phi<=10", "pose_ok", "rec_tip");
  auto line = [&](const std::string& name, const nlohmann::json& s) {
    std::printf("%-8s %6d %8.2f %9.2f %8.1f%% %7.1f%% %8.1f%% %9.2f\n", name.c_str(),
                s["tool_poses"].get<int>(), s["reconstruction_nn_mm"]["median"].get<double>(),
                s["tooltip_error_mm"]["median"].get<double>(),
                s["tooltip_error_mm"]["within_10mm_pct"].get<double>(),
                s["phi_error_deg"]["within_10deg_pct"].get<double>(),
                s["pose_success_pct"].get<double>(),
                s["reconstruction"]["tooltip_error_mm"]["median"].get<double>());
  };
  for (const auto& [f, s] : j["per_family"].items()) line(f, s);
  line("all", j);
  std::cout << "written " << out_path << "\n";
  return 0;
}

}  // namespace

void add_incorporate_command(CLI::App& app, int* exit_code) {
  auto* inc =
      app.add_subcommand("incorporate", "tool incorporation: frame, tooltip, pose, recognition")
          ->require_subcommand(1);
  auto* frame = inc->add_subcommand("frame", "tool frame, base frame and tooltip of a cloud");
  auto cloud = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  frame->add_option("cloud", *cloud, "tool cloud (.pcd/.ply), hand frame")->required();
  frame->add_flag("--json", *json, "JSON output");
  frame->callback([=] { *exit_code = run_frame(*cloud, *json); });

  auto* pose = inc->add_subcommand("pose", "pose of a known tool from one view cloud");
  auto model = std::make_shared<std::string>();
  auto view = std::make_shared<std::string>();
  auto pjson = std::make_shared<bool>(false);
  pose->add_option("--model", *model, "canonical model (.pcd/.ply)")->required();
  pose->add_option("--view", *view, "view cloud in the hand frame (.pcd/.ply)")->required();
  pose->add_flag("--json", *pjson, "JSON output");
  pose->callback([=] { *exit_code = run_pose(*model, *view, *pjson); });

  auto* canon = inc->add_subcommand(
      "canonize",
      "a tool model (mesh or cloud) in any frame written in the canonical hand frame: handle "
      "along -Y from its far end (the assumed grasp point) at the origin, effector towards +X");
  auto cin = std::make_shared<std::string>();
  auto cout_path = std::make_shared<std::string>();
  auto ratio = std::make_shared<double>(1.3);
  auto cjson = std::make_shared<bool>(false);
  canon->add_option("model", *cin, "tool mesh (.x .obj .ply .stl .off .dae) or cloud (.pcd .ply)")
      ->required();
  canon->add_option("--out", *cout_path, "output: a mesh (.obj .ply .stl) or a cloud (.pcd)")
      ->required();
  canon
      ->add_option("--min-end-ratio", *ratio,
                   "the handle's end spreads this many times less than the effector's; below "
                   "it (a stick) the end nearer the model's origin is the handle's")
      ->check(CLI::Range(1.0, 100.0));
  canon->add_flag("--json", *cjson, "JSON output");
  canon->callback([=] { *exit_code = run_canonize(*cin, *cout_path, *ratio, *cjson); });

  auto* recog = inc->add_subcommand(
      "recognize",
      "which known tool a view shows, its grasp and a confidence, or unknown (the classifier is "
      "trained on views of the known tools the simulated camera renders: about 12 s for 50)");
  auto ra = std::make_shared<RecognizeArgs>();
  recog->add_option("--known", ra->known,
                    "known tools: built-in names, tool files or directories (meshes, .pcd "
                    "clouds; a model not in the canonical hand frame is canonized from its "
                    "shape); default: the 50 built-in tools");
  recog
      ->add_option("--view", ra->view,
                   "view cloud in the hand frame (.pcd/.ply), e.g. from depth_to_hand_cloud")
      ->required();
  recog->add_option("--training-views", ra->training_views, "rendered training views per tool")
      ->check(CLI::Range(1, 1000));
  recog->add_option("--seed", ra->seed, "seed of the training views");
  recog
      ->add_option("--candidates", ra->candidates,
                   "classifier candidates verified by pose estimation")
      ->check(CLI::Range(1, 50));
  recog->add_flag("--json", ra->json, "JSON output");
  recog->callback([=] { *exit_code = run_recognize(*ra); });

  auto* acc = inc->add_subcommand("accuracy",
                                  "reconstruction and pose estimation over tools x 3 grasps "
                                  "against the simulator's ground truth; writes accuracy.json");
  auto out = std::make_shared<std::string>("accuracy.json");
  auto dir = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(1);
  auto limit = std::make_shared<int>(0);
  acc->add_option("--out", *out, "output JSON file");
  acc->add_option("--tools-dir", *dir,
                  "tool meshes or clouds to use instead of the built-in 50 (one not in the "
                  "canonical hand frame is canonized from its shape)");
  acc->add_option("--threads", *threads, "worker threads");
  acc->add_option("--limit", *limit, "only the first N tools (0 = all)");
  acc->callback([=] {
    try {
      *exit_code = run_accuracy(*out, *dir, *threads, *limit);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace affordflow::cli
