// affordance_prediction_report: predicted affordances against the effects the simulator
// measured. For every tool-pose the action a saved model predicts best (from what the robot
// perceives, and optionally from the true oriented model) is looked up in the executed trials
// and compared with the truly best action's effect.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/types/record.h"
#include "report_node.h"
#include "sim_port_types.h"

namespace affordflow::sim {
namespace {

namespace fs = std::filesystem;

struct PredictionReportParams {
  std::string json = "prediction.json";
  std::string table = "prediction.md";
  std::string pictures = "pictures";
  template <class V>
  void visit(V& v) {
    v("json", json, "prediction.json path (relative to the run directory)", non_empty().written());
    v("table", table, "Markdown report path (relative to the run directory); empty = none",
      written_path());
    v("pictures", pictures,
      "directory of one picture per tool-pose (relative to the run directory); empty = none",
      written_path());
  }
};

std::string key_of(const std::string& tool, double phi, double delta) {
  return tool + "/" + fixed(phi, 6) + "/" + fixed(delta, 6);
}

/// One chain's choice for a tool-pose.
struct Choice {
  bool made = false;
  double action = 0;
  double achieved = 0;            ///< the chosen action's mean measured effect (0 when none)
  std::vector<double> predicted;  ///< predicted effect per action value
};

struct PredictionTally {
  int poses = 0, chosen = 0, optimal = 0;
  double achieved = 0, best = 0, ratio_sum = 0;
  int ratio_n = 0;
  void add(const Choice& c, double best_effect, double ratio_floor) {
    ++poses;
    chosen += c.made;
    achieved += c.achieved;
    best += best_effect;
    if (best_effect > ratio_floor) {
      ratio_sum += c.achieved / best_effect;
      ++ratio_n;
    }
  }
  nlohmann::json json() const {
    return {{"tool_poses", poses},
            {"predicted", chosen},
            {"best_action_pct", poses ? 100.0 * optimal / poses : 0.0},
            {"effect_of_best_pct", best > 0 ? 100.0 * achieved / best : 0.0},
            {"mean_ratio_pct", ratio_n ? 100.0 * ratio_sum / ratio_n : 0.0},
            {"ratio_poses", ratio_n}};
  }
};

class AffordancePredictionReport : public ReportNode {
 public:
  static constexpr const char* kType = "affordance_prediction_report";
  using Params = PredictionReportParams;
  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<Record> trials;
    InputPort<Record> perceived;
    InputPort<Record> truth;
    InputPort<Record> recognition;
    OutputPort<Record> table;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning")
        .doc(
            "Predicted affordances against the simulator's measured effects, at the end of the "
            "streams: per tool-pose the mean measured effect of every action value (from "
            "sim_action_trials), the truly best action, and the effect the predicted best "
            "action reaches (predict_affordance on what the robot perceives, and on the true "
            "oriented model when `truth` is connected). A tool-pose without a prediction "
            "(perception failed) reaches 0. Writes prediction.json (effect_of_best_pct = sum of "
            "the reached effects / sum of the best ones; mean_ratio_pct over tool-poses whose "
            "best effect exceeds 1 cm; best_action_pct), prediction.md and one picture per "
            "tool-pose. Joins predictions on the tool-pose timestamp and trials on tool, phi "
            "and delta.");
    return {
        d.input<ToolPose>("pose", "the tool-poses (truth)").make_collect(),
        d.input<Record>("trials", "sim_action_trials records of these tool-poses").make_collect(),
        d.input<Record>("perceived", "predict_affordance records from what is perceived")
            .make_collect(),
        d.input<Record>("truth", "predict_affordance records from the true oriented models")
            .make_collect()
            .make_optional(),
        d.input<Record>("recognition", "recognize_tool results (source, recognised tool)")
            .make_collect()
            .make_optional(),
        d.output<Record>("table",
                         "one row per tool-pose: tool, family, phi_deg, delta_cm, source, "
                         "recognised, best_action, best_effect_m, perceived_action, "
                         "perceived_effect_m, truth_action, truth_effect_m")};
  }
  AffordancePredictionReport(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    resolve_paths(env, p_.json, p_.table, p_.pictures);
    return Status::Ok();
  }

 private:
  /// The chain's choice: its best action's measured effect, checked against the trials' actions.
  static Choice choose(const Record* pred, const std::vector<double>& values,
                       const std::map<double, double>& effect, const std::string& where) {
    Choice c;
    if (!pred) return c;
    c.made = true;
    c.action = pred->number("best_action", where);
    for (size_t k = 0;; ++k) {
      const std::string col = "eff_" + std::to_string(k);
      if (pred->column_index(col) < 0) break;
      c.predicted.push_back(pred->number(col, where));
    }
    if (c.predicted.size() != values.size())
      throw std::invalid_argument(where + ": the model predicts " +
                                  std::to_string(c.predicted.size()) +
                                  " actions, the trials hold " + std::to_string(values.size()));
    const auto it = effect.find(c.action);
    if (it == effect.end())
      throw std::invalid_argument(where + ": best_action " + fixed(c.action, 3) +
                                  " is not among the trials' action values");
    c.achieved = it->second;
    return c;
  }

  Status evaluate(ProcessContext& ctx) override {
    std::map<std::string, std::map<double, std::pair<double, int>>> trials;  // key -> value -> sum
    for (const Packet& p : ctx.collected(ports_.trials)) {
      const Record& r = p.get<Record>();
      auto& cell = trials[key_of(r.text("tool", "trials"), r.number("phi_deg", "trials"),
                                 r.number("delta_cm", "trials"))][r.number("param", "trials")];
      cell.first += r.number("effect_m", "trials");
      ++cell.second;
    }
    const auto perceived = by_timestamp(ctx.collected(ports_.perceived), ports_.perceived);
    const auto truth = by_timestamp(ctx.collected(ports_.truth), ports_.truth);
    const auto recognition = by_timestamp(ctx.collected(ports_.recognition), ports_.recognition);
    const bool with_truth = !ctx.collected(ports_.truth).empty();
    std::map<int64_t, const ToolPose*> poses;
    for (const Packet& p : ctx.collected(ports_.pose)) poses[p.timestamp_ns] = &p.get<ToolPose>();
    if (poses.empty()) return Status::Error("pose: no tool-poses arrived");
    if (!directory_.empty()) fs::create_directories(directory_);

    constexpr double kRatioFloor = 0.01;  // best effects below 1 cm give no meaningful ratio
    PredictionTally all_p, all_t;
    std::map<std::string, PredictionTally> fam_p, fam_t, source_p;
    int recognised_right = 0, recognised = 0;
    auto cols = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"pose", "tool", "family", "phi_deg", "delta_cm", "source",
                                 "recognised", "best_action", "best_effect_m", "perceived_action",
                                 "perceived_effect_m", "truth_action", "truth_effect_m"});
    std::ostringstream rows;
    for (const auto& [ts, tp] : poses) {
      const ToolModel& tool = *tp->tool;
      const auto tit = trials.find(key_of(tool.name, tp->grasp.phi_deg, tp->grasp.delta_cm));
      if (tit == trials.end())
        return Status::Error("trials: none for " + tool.name + " phi " +
                             fixed(tp->grasp.phi_deg, 1) + " delta " +
                             fixed(tp->grasp.delta_cm, 2));
      std::vector<double> values;
      std::map<double, double> effect;
      for (const auto& [v, s] : tit->second) {
        values.push_back(v);
        effect[v] = s.first / s.second;
      }
      double best_action = values.front(), best_effect = effect[values.front()];
      for (double v : values)
        if (effect[v] > best_effect) best_effect = effect[v], best_action = v;
      Choice cp = choose(find_at(perceived, ts), values, effect, "perceived");
      Choice ct = with_truth ? choose(find_at(truth, ts), values, effect, "truth") : Choice{};
      std::string source = "-", rec_tool = "-";
      if (const Record* r = find_at(recognition, ts)) {
        source = r->text("source", "recognition");
        rec_tool = r->text("tool", "recognition");
        if (r->number("known", "recognition") != 0.0) {
          ++recognised;
          recognised_right += rec_tool == tool.name;
        }
      }
      const bool p_opt = cp.made && cp.action == best_action;
      const bool t_opt = ct.made && ct.action == best_action;
      all_p.add(cp, best_effect, kRatioFloor);
      all_p.optimal += p_opt;
      fam_p[tool.family].add(cp, best_effect, kRatioFloor);
      fam_p[tool.family].optimal += p_opt;
      source_p[source.substr(0, source.find(':'))].add(cp, best_effect, kRatioFloor);
      source_p[source.substr(0, source.find(':'))].optimal += p_opt;
      if (with_truth) {
        all_t.add(ct, best_effect, kRatioFloor);
        all_t.optimal += t_opt;
        fam_t[tool.family].add(ct, best_effect, kRatioFloor);
        fam_t[tool.family].optimal += t_opt;
      }
      auto rec = std::make_shared<Record>();
      rec->columns = cols;
      rec->values = {ts,
                     tool.name,
                     tool.family,
                     tp->grasp.phi_deg,
                     tp->grasp.delta_cm,
                     source,
                     rec_tool,
                     best_action,
                     best_effect,
                     cp.made ? RecordValue(cp.action) : RecordValue(std::string("none")),
                     cp.achieved,
                     ct.made ? RecordValue(ct.action) : RecordValue(std::string("none")),
                     ct.achieved};
      ctx.emit(ports_.table, std::move(rec), ts);
      if (!directory_.empty())
        picture(tool.name, tp->grasp.phi_deg, values, effect, best_action, cp, ct);
    }
    nlohmann::json j;
    j["perceived"] = all_p.json();
    if (with_truth) j["true_model"] = all_t.json();
    for (const auto& [f, t] : fam_p) j["per_family"][f]["perceived"] = t.json();
    for (const auto& [f, t] : fam_t) j["per_family"][f]["true_model"] = t.json();
    for (const auto& [s, t] : source_p) j["perceived_by_source"][s] = t.json();
    j["recognised"] = recognised;
    j["recognised_right"] = recognised_right;
    if (Status w = write_text(json_, j.dump(2) + "\n"); !w.ok()) return w;
    if (!table_.empty()) {
      std::ostringstream t;
      t << "# Predicted affordances against the measured effects (" << all_p.poses
        << " tool-poses)\n\n"
        << "effect of best = the effects the predicted best actions reached / the truly best "
           "actions' (measured means); mean ratio = the same per tool-pose, averaged over those "
           "whose best effect exceeds 1 cm; best action = the predicted best is the truly best.\n\n"
        << "| family | chain | effect of best % | mean ratio % | best action % |\n"
        << "|---|---|---|---|---|\n";
      auto row = [&](const std::string& name, const std::string& chain, const nlohmann::json& x) {
        t << "| " << name << " | " << chain << " | "
          << fixed(x["effect_of_best_pct"].get<double>(), 1) << " | "
          << fixed(x["mean_ratio_pct"].get<double>(), 1) << " | "
          << fixed(x["best_action_pct"].get<double>(), 1) << " |\n";
      };
      for (const auto& [f, x] : j["per_family"].items()) {
        row(f, "perceived", x["perceived"]);
        if (x.contains("true_model")) row(f, "true model", x["true_model"]);
      }
      row("**all**", "perceived", j["perceived"]);
      if (with_truth) row("**all**", "true model", j["true_model"]);
      t << "\nPerceived tool-poses by source:";
      for (const auto& [s, x] : j["perceived_by_source"].items())
        t << " " << s << " " << x["tool_poses"].get<int>();
      t << "; recognised as the right tool: " << recognised_right << " of " << recognised << ".\n";
      if (Status w = write_text(table_, t.str()); !w.ok()) return w;
    }
    return Status::Ok();
  }

  /// Measured mean effect per action (grey bars), the predicted effects of both chains (blue:
  /// perceived, orange: true model) and their chosen actions.
  void picture(const std::string& tool, double phi, const std::vector<double>& values,
               std::map<double, double>& effect, double best_action, const Choice& cp,
               const Choice& ct) const {
    const int w = 640, h = 360, left = 60, right = 20, top = 50, bottom = 60;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    double lo = 0, hi = 0.01;
    for (double v : values) lo = std::min(lo, effect[v]), hi = std::max(hi, effect[v]);
    for (const Choice* c : {&cp, &ct})
      for (double e : c->predicted) lo = std::min(lo, e), hi = std::max(hi, e);
    const double span = hi - lo;
    auto y_of = [&](double e) {
      return top + static_cast<int>((hi - e) / span * (h - top - bottom));
    };
    const int n = static_cast<int>(values.size());
    const double slot = static_cast<double>(w - left - right) / std::max(n, 1);
    cv::line(img, {left, y_of(0)}, {w - right, y_of(0)}, {120, 120, 120}, 1);
    for (int i = 0; i < n; ++i) {
      const int x0 = left + static_cast<int>(i * slot),
                x1 = left + static_cast<int>((i + 1) * slot);
      const double v = values[static_cast<size_t>(i)];
      cv::rectangle(
          img, {x0 + 6, y_of(std::max(0.0, effect[v]))}, {x1 - 6, y_of(std::min(0.0, effect[v]))},
          v == best_action ? cv::Scalar(110, 110, 110) : cv::Scalar(200, 200, 200), cv::FILLED);
      const int xc = (x0 + x1) / 2;
      if (i < static_cast<int>(cp.predicted.size()))
        cv::circle(img, {xc - 8, y_of(cp.predicted[static_cast<size_t>(i)])}, 5,
                   v == cp.action ? cv::Scalar(200, 60, 0) : cv::Scalar(230, 170, 120), cv::FILLED);
      if (i < static_cast<int>(ct.predicted.size()))
        cv::circle(img, {xc + 8, y_of(ct.predicted[static_cast<size_t>(i)])}, 5,
                   v == ct.action ? cv::Scalar(0, 110, 230) : cv::Scalar(120, 190, 250),
                   cv::FILLED);
      cv::putText(img, fixed(v, 0), {xc - 12, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                  {0, 0, 0}, 1, cv::LINE_AA);
    }
    char title[160];
    std::snprintf(title, sizeof title, "%s, phi %+.0f deg: effect per action (cm)", tool.c_str(),
                  phi);
    cv::putText(img, title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img,
                "bars: measured mean (dark: best); dots: predicted, blue perceived, orange true "
                "model (dark: chosen)",
                {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.38, {60, 60, 60}, 1, cv::LINE_AA);
    for (double e : {lo, hi})
      cv::putText(img, fixed(100 * e, 1), {4, y_of(e) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                  {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, "action value", {w / 2 - 40, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                {0, 0, 0}, 1, cv::LINE_AA);
    char name[128];
    std::snprintf(name, sizeof name, "%s_phi%+.0f.png", tool.c_str(), phi);
    const std::string path = (fs::path(directory_) / name).string();
    if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": could not write the picture");
  }

  Params p_;
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(AffordancePredictionReport);

}  // namespace
}  // namespace affordflow::sim
