// recognize_tool (which known tool is in the hand, and how it is held) and recognition_report
// (recognition against the simulator's truth). The known tools are simulator tools, whose
// training views the simulated camera renders, so both nodes live with the simulator.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "recognition_training.h"
#include "report_node.h"
#include "sim_port_types.h"

namespace affordflow::sim {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<const std::vector<std::string>> columns(std::vector<std::string> c) {
  return std::make_shared<const std::vector<std::string>>(std::move(c));
}

struct RecognizeParams {
  std::vector<std::string> known;
  std::vector<std::string> known_files;
  int64_t training_views = 64;
  int64_t seed = 1;
  int64_t candidates = 3;
  int64_t views_per_pose = 1;
  std::string unknown = "report";
  template <class V>
  void visit(V& v) {
    v("known", known,
      "known built-in tools (rake0, hoe3 ...); empty with no known_files = the default library "
      "of 50 tools");
    v("known_files", known_files,
      "known tools as files or directories (meshes .x .obj .ply .stl, clouds .pcd) in the "
      "canonical hand frame, relative to the graph file");
    v("training_views", training_views,
      "views of each known tool rendered in random grasps to train the classifier", range(1, 1000));
    v("seed", seed, "seed of the training views");
    v("candidates", candidates,
      "tools of the classifier's ranking verified by pose estimation, in order, until one fits",
      range(1, 50));
    v("views_per_pose", views_per_pose,
      "views of one tool-pose (timestamps pose * 16 + k): recognition uses the first usable one",
      range(1, kViewsPerToolPose));
    v("unknown", unknown,
      "what an unknown tool gets: report (the result says unknown, no model is emitted) or "
      "reconstruct (its views are merged into an oriented model as reconstruct_tool does, "
      "emitted on `oriented`; give views_per_pose: 5)",
      one_of({"report", "reconstruct"}));
  }
};

std::vector<std::string> result_columns() {
  return {"pose",       "known",      "source",   "tool",          "family",
          "confidence", "phi_deg",    "delta_cm", "tilt_deg",      "tooltip_x",
          "tooltip_y",  "tooltip_z",  "rmse_mm",  "explained_pct", "views_used",
          "cut_view",   "candidates", "reason",   "error"};
}

class RecognizeTool : public Node {
 public:
  static constexpr const char* kType = "recognize_tool";
  using Params = RecognizeParams;
  struct Ports {
    InputPort<CameraView> view;
    OutputPort<Record> result;
    OutputPort<PointCloud> model;
    OutputPort<PointCloud> oriented;
    OutputPort<Record> known;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Recognises which known tool is held (thesis 7, 8.2) from a depth view: a "
            "nearest-neighbour classifier over a descriptor of the partial view that does not "
            "change as the tool turns about its handle (trained on views of each known tool the "
            "simulated camera renders in random grasps, at open), then pose estimation of its "
            "best candidates in order until one fits the view (feasibility, free space, 90 % of "
            "the view within 4 mm of the model). None fits: the tool is unknown (known = 0, "
            "with the reason), and the caller reconstructs it instead. Emits at timestamp = "
            "tool-pose index.");
    return {
        d.input<CameraView>("view", "views of the held tool, grouped by timestamp / 16"),
        d.output<Record>("result",
                         "pose, known (0/1), source (recognised, reconstructed or none), tool, "
                         "family, confidence (0.5 = a tie between "
                         "two tools), grasp, tooltip (hand frame), fit, views_used (views that "
                         "ranked the tools), cut_view "
                         "(the verifying view reaches the image's lower border), the classifier's "
                         "candidates, reason (unknown), error (no usable view)"),
        d.output<PointCloud>("model", "the recognised tool's canonical model").frame("tool"),
        d.output<PointCloud>("oriented", "the recognised model as held, hand frame").frame("hand"),
        d.output<Record>("known", "the known tools, once: tool, family, training_views")};
  }
  RecognizeTool(const Params& p, Ports ports)
      : p_(p), ports_(ports), columns_(columns(result_columns())) {}

  Status open(const NodeEnvironment& env) override {
    std::vector<ToolModel> tools;
    try {
      for (const auto& name : p_.known) tools.push_back(tool_by_name(name));
      for (const auto& f : p_.known_files)
        for (auto& t : load_tool_files(env.read_path(f))) tools.push_back(std::move(t));
      if (p_.known.empty() && p_.known_files.empty()) tools = default_library();
      RecognizerTraining training;
      training.views = static_cast<int>(p_.training_views);
      training.seed = static_cast<uint64_t>(p_.seed);
      RecognitionParams params;
      params.candidates = static_cast<int>(p_.candidates);
      params.pose.max_views = static_cast<int>(p_.views_per_pose);
      recognizer_ = make_recognizer(tools, training, params);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    emit_known(ctx);
    if (!ctx.has(ports_.view)) return Status::Ok();
    const Packet& packet = ctx.packet(ports_.view);
    auto view = packet.share<CameraView>();
    const int64_t pose = tool_pose_of(*view, packet.timestamp_ns);
    if (!views_.empty() && pose != pose_) flush(ctx);
    pose_ = pose;
    views_.push_back(std::move(view));
    if (views_.size() >= static_cast<size_t>(p_.views_per_pose)) flush(ctx);
    return Status::Ok();
  }
  Status finish(ProcessContext& ctx) override {
    emit_known(ctx);
    if (!views_.empty()) flush(ctx);
    return Status::Ok();
  }

 private:
  void emit_known(ProcessContext& ctx) {
    if (known_sent_) return;
    known_sent_ = true;
    auto cols = columns({"tool", "family", "training_views"});
    for (size_t i = 0; i < recognizer_->size(); ++i) {
      auto r = std::make_shared<Record>();
      r->columns = cols;
      r->values = {recognizer_->tool(i).name, recognizer_->tool(i).family,
                   static_cast<int64_t>(recognizer_->training_views(i))};
      ctx.emit(ports_.known, std::move(r), static_cast<int64_t>(i));
    }
  }
  void flush(ProcessContext& ctx) {
    std::vector<const CameraView*> views;
    for (const auto& v : views_) views.push_back(v.get());
    const Recognition r = recognizer_->recognize(views);
    std::string source = r.known ? "recognised" : "none";
    std::shared_ptr<const PointCloud> reconstructed;
    if (!r.known && p_.unknown == "reconstruct") {
      const Reconstruction rec = reconstruct(views, ReconstructParams{});
      if (rec.error.empty()) {
        source = "reconstructed";
        reconstructed = std::make_shared<const PointCloud>(rec.model);
      } else {
        source = "none: " + rec.error;
      }
    }
    views_.clear();
    std::string candidates;
    for (const RecognitionCandidate& c : r.candidates) {
      candidates += (candidates.empty() ? "" : " ") + recognizer_->tool(c.tool).name + ":" +
                    fixed(c.distance, 3);
      if (c.verified) candidates += c.fits ? "(fits)" : "(rejected)";
    }
    const PoseEstimate& e = r.pose;
    double explained = 0;
    for (const RecognitionCandidate& c : r.candidates)
      if (r.known && c.tool == r.tool) explained = c.explained;
    auto rec = std::make_shared<Record>();
    rec->columns = columns_;
    rec->values = {pose_,
                   static_cast<int64_t>(r.known ? 1 : 0),
                   source,
                   r.known ? r.name : std::string(),
                   r.known ? r.family : std::string(),
                   r.confidence,
                   r.known ? e.grasp.phi_deg : 0.0,
                   r.known ? e.grasp.delta_cm : 0.0,
                   r.known ? e.grasp.tilt_deg : 0.0,
                   e.tooltip.x(),
                   e.tooltip.y(),
                   e.tooltip.z(),
                   e.rmse_m * 1000,
                   100 * explained,
                   static_cast<int64_t>(r.views_used),
                   static_cast<int64_t>(r.cut_view ? 1 : 0),
                   candidates,
                   r.reason,
                   r.error};
    ctx.emit(ports_.result, std::move(rec), pose_);
    if (r.known) {
      auto model = std::make_shared<PointCloud>(recognizer_->tool(r.tool).canonical);
      model->frame = "tool";
      ctx.emit(ports_.model, std::move(model), pose_);
      ctx.emit(ports_.oriented, std::make_shared<const PointCloud>(e.oriented), pose_);
    } else if (reconstructed) {
      ctx.emit(ports_.oriented, std::move(reconstructed), pose_);
    }
  }

  Params p_;
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  std::unique_ptr<ToolRecognizer> recognizer_;
  std::vector<std::shared_ptr<const CameraView>> views_;
  int64_t pose_ = 0;
  bool known_sent_ = false;
};
AFFORDFLOW_REGISTER_NODE(RecognizeTool);

// ---- recognition_report
// --------------------------------------------------------------------------

struct ReportParams {
  std::string json = "recognition.json";
  std::string table = "recognition.md";
  std::string confusion = "confusion";
  template <class V>
  void visit(V& v) {
    v("json", json, "recognition.json path (relative to the run directory)", non_empty().written());
    v("table", table, "Markdown report path (relative to the run directory); empty = none",
      written_path());
    v("confusion", confusion,
      "directory of the confusion matrices: families.csv and one <family>.csv per family "
      "(relative to the run directory); empty = none",
      written_path());
  }
};

struct Tally {
  int cases = 0, correct = 0, family = 0, unknown = 0, errors = 0;
};

double pct(int n, int of) {
  return of > 0 ? 100.0 * n / of : 0.0;
}

class RecognitionReport : public ReportNode {
 public:
  static constexpr const char* kType = "recognition_report";
  using Params = ReportParams;
  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<Record> result;
    InputPort<Record> known;
    OutputPort<Record> summary;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception")
        .doc(
            "Tool recognition against the simulator's truth, at the end of the streams: for "
            "views of known tools the share recognised as the right tool (top-1), as the right "
            "family, and reported unknown; for tools outside the known set the share reported "
            "unknown; per family, with the confusion matrices (true family x recognised family "
            "or unknown; per family true tool x recognised tool). Writes recognition.json, "
            "recognition.md and confusion/*.csv. Joins on the tool-pose timestamp.");
    return {d.input<ToolPose>("pose", "the tool-poses (truth)").make_collect(),
            d.input<Record>("result", "recognize_tool results").make_collect(),
            d.input<Record>("known", "recognize_tool's known tools").make_collect(),
            d.output<Record>("summary",
                             "one row per family and 'all': family, cases, top1_pct, "
                             "family_pct, unknown_pct")};
  }
  RecognitionReport(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    resolve_paths(env, p_.json, p_.table, p_.confusion);
    return Status::Ok();
  }

 private:
  Status evaluate(ProcessContext& ctx) override {
    std::set<std::string> known;
    for (const Packet& p : ctx.collected(ports_.known)) known.insert(p.get<Record>().text("tool"));
    if (known.empty()) return Status::Error("known: no known tools arrived");
    std::map<int64_t, const ToolPose*> poses;
    for (const Packet& p : ctx.collected(ports_.pose)) poses[p.timestamp_ns] = &p.get<ToolPose>();
    if (poses.empty()) return Status::Error("pose: no tool-poses arrived");
    std::map<int64_t, const Record*> results;
    for (const Packet& p : ctx.collected(ports_.result)) results[p.timestamp_ns] = &p.get<Record>();

    std::map<std::string, Tally> by_family;  // tools in the known set
    Tally all_known, all_unknown;
    std::map<std::string, Tally> unknown_by_family;
    std::vector<std::string> families;  // in order of appearance
    std::map<std::string, std::map<std::string, int>> family_matrix;
    std::map<std::string, std::map<std::string, std::map<std::string, int>>> tool_matrix;
    std::map<std::string, std::vector<std::string>> family_tools;
    std::vector<double> confidences_right, confidences_wrong;
    for (const auto& [ts, tp] : poses) {
      const ToolModel& tool = *tp->tool;
      if (std::find(families.begin(), families.end(), tool.family) == families.end())
        families.push_back(tool.family);
      auto& ft = family_tools[tool.family];
      if (std::find(ft.begin(), ft.end(), tool.name) == ft.end()) ft.push_back(tool.name);
      const Record* r = results.count(ts) ? results[ts] : nullptr;
      const bool is_known = known.count(tool.name) > 0;
      Tally& t = is_known ? by_family[tool.family] : unknown_by_family[tool.family];
      Tally& a = is_known ? all_known : all_unknown;
      ++t.cases;
      ++a.cases;
      std::string got_tool = "unknown", got_family = "unknown";
      if (!r || !r->text("error", "result").empty()) {
        ++t.errors;
        ++a.errors;
        got_tool = got_family = "no view";
      } else if (r->number("known", "result") != 0.0) {
        got_tool = r->text("tool", "result");
        got_family = r->text("family", "result");
        const bool right = got_tool == tool.name;
        t.correct += right;
        a.correct += right;
        t.family += got_family == tool.family;
        a.family += got_family == tool.family;
        if (is_known)
          (right ? confidences_right : confidences_wrong).push_back(r->number("confidence"));
      } else {
        ++t.unknown;
        ++a.unknown;
      }
      ++family_matrix[tool.family][got_family];
      if (got_family != tool.family && got_tool != "unknown" && got_tool != "no view")
        got_tool = "other family";
      ++tool_matrix[tool.family][tool.name][got_tool];
    }
    auto tally_json = [](const Tally& t) {
      return nlohmann::json{{"cases", t.cases},
                            {"top1_pct", pct(t.correct, t.cases)},
                            {"family_pct", pct(t.family, t.cases)},
                            {"unknown_pct", pct(t.unknown, t.cases)},
                            {"no_usable_view", t.errors}};
    };
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    nlohmann::json j;
    j["known_tools"] = known.size();
    j["known"] = tally_json(all_known);
    j["unknown"] = tally_json(all_unknown);
    j["median_confidence"] = {{"right", median(confidences_right)},
                              {"wrong", median(confidences_wrong)}};
    for (const auto& [f, t] : by_family) j["per_family"][f] = tally_json(t);
    for (const auto& [f, t] : unknown_by_family) j["unknown_per_family"][f] = tally_json(t);
    j["family_confusion"] = family_matrix;
    if (Status w = write_text(json_, j.dump(2) + "\n"); !w.ok()) return w;
    std::vector<std::string> columns_order = families;
    columns_order.push_back("unknown");
    if (all_known.errors + all_unknown.errors > 0) columns_order.push_back("no view");
    if (!directory_.empty()) {
      fs::create_directories(directory_);
      std::ofstream fam(fs::path(directory_) / "families.csv");
      fam << "true\\recognised";
      for (const auto& c : columns_order) fam << "," << c;
      fam << "\n";
      for (const auto& f : families) {
        fam << f;
        for (const auto& c : columns_order) fam << "," << family_matrix[f][c];
        fam << "\n";
      }
      if (!fam) return Status::Error(directory_ + "/families.csv: write failed");
      for (const auto& f : families) {
        std::vector<std::string> cols = family_tools[f];
        for (const char* extra : {"other family", "unknown", "no view"}) cols.push_back(extra);
        std::ofstream m(fs::path(directory_) / (f + ".csv"));
        m << "true\\recognised";
        for (const auto& c : cols) m << "," << c;
        m << "\n";
        for (const auto& tname : family_tools[f]) {
          m << tname;
          for (const auto& c : cols) m << "," << tool_matrix[f][tname][c];
          m << "\n";
        }
        if (!m) return Status::Error(directory_ + "/" + f + ".csv: write failed");
      }
    }
    if (!table_.empty()) {
      std::ostringstream t;
      t << "# Tool recognition (" << all_known.cases << " views of " << known.size()
        << " known tools, " << all_unknown.cases << " views of tools outside the set)\n\n"
        << "| family | views | top-1 % | family % | unknown % |\n|---|---|---|---|---|\n";
      auto row = [&](const std::string& name, const Tally& x) {
        t << "| " << name << " | " << x.cases << " | " << fixed(pct(x.correct, x.cases), 1) << " | "
          << fixed(pct(x.family, x.cases), 1) << " | " << fixed(pct(x.unknown, x.cases), 1)
          << " |\n";
      };
      for (const auto& [f, x] : by_family) row(f, x);
      row("**known tools**", all_known);
      for (const auto& [f, x] : unknown_by_family) row(f + " (not known)", x);
      if (all_unknown.cases) row("**tools not known**", all_unknown);
      auto med = [&](const std::vector<double>& v) {
        return v.empty() ? std::string("-") : fixed(median(v), 2);
      };
      t << "\nMedian confidence: " << med(confidences_right) << " when right ("
        << confidences_right.size() << " views), " << med(confidences_wrong) << " when wrong ("
        << confidences_wrong.size() << ").\n\n## Families: true x recognised\n\n| true |";
      for (const auto& c : columns_order) t << " " << c << " |";
      t << "\n|---|";
      for (size_t i = 0; i < columns_order.size(); ++i) t << "---|";
      t << "\n";
      for (const auto& f : families) {
        t << "| " << f << " |";
        for (const auto& c : columns_order) t << " " << family_matrix[f][c] << " |";
        t << "\n";
      }
      if (Status w = write_text(table_, t.str()); !w.ok()) return w;
    }
    auto cols = columns({"family", "cases", "top1_pct", "family_pct", "unknown_pct"});
    int64_t ts = 0;
    auto emit = [&](const std::string& name, const Tally& x) {
      auto r = std::make_shared<Record>();
      r->columns = cols;
      r->values = {name, static_cast<int64_t>(x.cases), pct(x.correct, x.cases),
                   pct(x.family, x.cases), pct(x.unknown, x.cases)};
      ctx.emit(ports_.summary, std::move(r), ts++);
    };
    for (const auto& [f, x] : by_family) emit(f, x);
    emit("all", all_known);
    for (const auto& [f, x] : unknown_by_family) emit(f + " (not known)", x);
    return Status::Ok();
  }

  Params p_;
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(RecognitionReport);

}  // namespace
}  // namespace affordflow::sim
