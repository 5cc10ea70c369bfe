// Where the simulator meets affordance learning: the node that assembles a gathered experiment
// (tool-poses, action trials, feature vectors) into a dataset, and the "sim" action executor
// that action selection uses to execute chosen actions in the simulator. Compiled when both
// the sim and learning areas are built.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/record.h"
#include "learning/evaluation.h"
#include "learning/model.h"
#include "sim_port_types.h"

namespace affordflow::sim {
namespace {

using learning::preset_of_descriptor;

struct AssembleParams {
  std::string effect_column = "effect_m";
  int64_t timestamp_stride = 1;
  template <class V>
  void visit(V& v) {
    v("effect_column", effect_column,
      "column of the trial records holding the effect, metres (sim_action_trials: effect_m)",
      non_empty());
    v("timestamp_stride", timestamp_stride,
      "a feature vector at timestamp t belongs to the tool-pose at timestamp floor(t / stride): 1 "
      "for features of the oriented model, 16 for features of sim_camera_views frames",
      range(1, 1000000));
  }
};

/// Collects the streams of a gathering run and builds the dataset: one row per (tool-pose,
/// trial), effects by action value in increasing order, every tool-pose's feature vectors
/// (one per preset, from any number of feature nodes) on each of its trials.
class AssembleDataset : public Node {
 public:
  static constexpr const char* kType = "assemble_dataset";
  using Params = AssembleParams;

  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<Record> trials;
    InputPort<FeatureVector> features;
    InputPort<FeatureVector> augmented;
    InputPort<Record> aim;
    OutputPort<AffordanceDataset> dataset;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Builds the affordance dataset of a simulated experiment at the end of its streams: "
        "one row per tool-pose and trial (tool, family, phi, delta, trial), the effect of each "
        "action value (sim_action_trials records, joined on tool, phi_deg, delta_cm), and the "
        "tool-pose's feature vectors, joined on the tool-pose timestamp (one vector per preset "
        "for all its trials, or one per trial: vector k for trial k); the preset of a vector is "
        "its descriptor (omsegi:BALAN -> BALAN, omsegi:EGI:canonical -> EGI_CANON).");
    return {
        d.input<ToolPose>("pose", "the tool-poses (timestamps name them)").make_collect(),
        d.input<Record>("trials", "one record per action (sim_action_trials)").make_collect(),
        d.input<FeatureVector>("features", "per tool-pose and preset: one vector, or one per trial")
            .make_collect()
            .allow_fan_in(),
        d.input<FeatureVector>(
             "augmented",
             "extra vectors per tool-pose and preset (omsegi_augment), for the tool-pose SOM")
            .make_collect()
            .allow_fan_in()
            .make_optional(),
        d.input<Record>("aim",
                        "optional: the tooltip each tool-pose's actions aimed (the record "
                        "sim_action_trials' aim had: tooltip_x, tooltip_y, tooltip_z in the hand "
                        "frame, ok 0 = the true one), at the tool-pose's timestamp; kept in the "
                        "dataset so that executors of new actions aim the same")
            .make_collect()
            .make_optional(),
        d.output<AffordanceDataset>("dataset", "the assembled dataset")};
  }

  AssembleDataset(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    try {
      auto ds = std::make_shared<AffordanceDataset>(assemble(ctx));
      ctx.emit(ports_.dataset, std::move(ds));
    } catch (const std::invalid_argument& e) {
      return Status::Error(e.what());
    }
    return Status::Ok();
  }

 private:
  using PoseKey = std::tuple<std::string, double, double>;  // tool, phi, delta

  AffordanceDataset assemble(ProcessContext& ctx) const {
    // Tool-poses by timestamp.
    std::map<int64_t, const ToolPose*> poses;
    std::map<PoseKey, int64_t> pose_ts;
    for (const Packet& p : ctx.collected(ports_.pose)) {
      const ToolPose& tp = p.get<ToolPose>();
      poses[p.timestamp_ns] = &tp;
      pose_ts[{tp.tool->name, tp.grasp.phi_deg, tp.grasp.delta_cm}] = p.timestamp_ns;
    }
    if (poses.empty()) throw std::invalid_argument("pose: no tool-poses arrived");

    // Effects: (tool-pose, trial) -> value -> effect.
    std::map<std::pair<int64_t, int64_t>, std::map<double, double>> effects;
    std::set<double> values;
    std::string action;
    size_t row = 0;
    for (const Packet& p : ctx.collected(ports_.trials)) {
      const Record& r = p.get<Record>();
      const std::string where = "trials record " + std::to_string(row++);
      const PoseKey key{r.text("tool", where), r.number("phi_deg", where),
                        r.number("delta_cm", where)};
      auto it = pose_ts.find(key);
      if (it == pose_ts.end()) {
        throw std::invalid_argument(where + " (tool " + std::get<0>(key) +
                                    "): its tool-pose is not among the 'pose' inputs");
      }
      const auto trial = static_cast<int64_t>(r.number("trial", where));
      const double value = r.number("param", where);
      const double effect = r.number(p_.effect_column, where);
      if (!std::isfinite(effect)) {
        throw std::invalid_argument(where + " (tool " + std::get<0>(key) + "): effect '" +
                                    p_.effect_column + "' is not finite");
      }
      if (r.column_index("action") >= 0) {
        const std::string a = r.text("action", where);
        if (!action.empty() && a != action) {
          throw std::invalid_argument(where + ": action '" + a + "' after '" + action +
                                      "': one dataset holds one action");
        }
        action = a;
      }
      if (!effects[{it->second, trial}].emplace(value, effect).second) {
        throw std::invalid_argument(where + " (tool " + std::get<0>(key) + ", trial " +
                                    std::to_string(trial) + "): a second effect for value " +
                                    std::to_string(value));
      }
      values.insert(value);
    }
    if (effects.empty()) throw std::invalid_argument("trials: no trial records arrived");

    // Features: timestamp -> preset -> vectors (one for all trials, or one per trial).
    std::map<int64_t, std::map<std::string, std::vector<const FeatureVector*>>> features;
    std::map<std::string, size_t> preset_size;
    for (const Packet& p : ctx.collected(ports_.features)) {
      const FeatureVector& f = p.get<FeatureVector>();
      const std::string preset = preset_of_descriptor(f.descriptor);
      check_size(preset_size, preset, f, "features");
      features[p.timestamp_ns / p_.timestamp_stride][preset].push_back(&f);
    }
    if (preset_size.empty()) throw std::invalid_argument("features: no feature vectors arrived");

    AffordanceDataset ds;
    ds.action = action.empty() ? "drag" : action;
    ds.action_values.assign(values.begin(), values.end());
    const auto k = static_cast<Eigen::Index>(values.size());
    ds.effects.resize(static_cast<Eigen::Index>(effects.size()), k);
    for (const auto& [preset, n] : preset_size) {
      ds.features[preset].resize(static_cast<Eigen::Index>(effects.size()),
                                 static_cast<Eigen::Index>(n));
    }
    Eigen::Index i = 0;
    for (const auto& [id, by_value] : effects) {
      const ToolPose& tp = *poses.at(id.first);
      const std::string who = "tool-pose " + tp.tool->name + " phi " +
                              std::to_string(tp.grasp.phi_deg) + " trial " +
                              std::to_string(id.second);
      if (static_cast<Eigen::Index>(by_value.size()) != k) {
        throw std::invalid_argument("trials: " + who + " has " + std::to_string(by_value.size()) +
                                    " action values, others have " + std::to_string(k));
      }
      ds.trials.push_back(TrialInfo{tp.tool->name, tp.tool->family, tp.grasp.phi_deg,
                                    tp.grasp.delta_cm, id.second});
      Eigen::Index c = 0;
      for (const auto& [value, effect] : by_value) ds.effects(i, c++) = effect;
      auto f = features.find(id.first);
      for (const auto& [preset, n] : preset_size) {
        const FeatureVector* v =
            f == features.end() ? nullptr : lookup(f->second, preset, id.second, who);
        if (!v) {
          throw std::invalid_argument("features: no '" + preset + "' vector for " + who +
                                      " (timestamp " + std::to_string(id.first) + ")");
        }
        for (size_t j = 0; j < n; ++j) {
          ds.features[preset](i, static_cast<Eigen::Index>(j)) = static_cast<double>(v->values[j]);
        }
      }
      ++i;
    }

    // Augmentation: per tool-pose and preset, the vectors in arrival order are samples 0, 1, ...
    std::map<int64_t, std::map<std::string, std::vector<const FeatureVector*>>> aug;
    for (const Packet& p : ctx.collected(ports_.augmented)) {
      const FeatureVector& f = p.get<FeatureVector>();
      const std::string preset = preset_of_descriptor(f.descriptor);
      if (!preset_size.count(preset)) continue;  // a preset not in the trials: unused
      check_size(preset_size, preset, f, "augmented");
      const int64_t ts = p.timestamp_ns / p_.timestamp_stride;
      if (!poses.count(ts)) {
        throw std::invalid_argument("augmented: a vector at timestamp " +
                                    std::to_string(p.timestamp_ns) + " names no tool-pose");
      }
      aug[ts][preset].push_back(&f);
    }
    if (!aug.empty()) add_augmented(ds, poses, aug, preset_size);

    for (const Packet& p : ctx.collected(ports_.aim)) {
      const Record& r = p.get<Record>();
      const std::string where = "aim record at timestamp " + std::to_string(p.timestamp_ns);
      auto pose = poses.find(p.timestamp_ns);
      if (pose == poses.end()) throw std::invalid_argument(where + ": it names no tool-pose");
      if (r.column_index("ok") >= 0 && r.number("ok", where) == 0) continue;
      const Eigen::Vector3d tip(r.number("tooltip_x", where), r.number("tooltip_y", where),
                                r.number("tooltip_z", where));
      if (!tip.allFinite() || tip.norm() > 1.0)
        throw std::invalid_argument(where +
                                    ": the tooltip is not finite or more than 1 m from "
                                    "the hand");
      const ToolPose& tp = *pose->second;
      // Kept as the action sees it: the wrist turns a grasp's tilt back for actions (and the
      // dataset, like the executors, knows no tilt), so the aim goes into the untilted frame.
      const Eigen::Matrix3d untilt =
          Eigen::AngleAxisd(-tp.grasp.tilt_deg * 3.14159265358979323846 / 180.0,
                            Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
      ds.aims[{tp.tool->name, tp.grasp.phi_deg, tp.grasp.delta_cm}] = untilt * tip;
    }
    return ds;
  }

  /// A tool-pose's vector of a preset for a trial: the only one, or the trial's (vector k for
  /// trial k, in arrival order) when the tool-pose has one per trial.
  static const FeatureVector* lookup(
      const std::map<std::string, std::vector<const FeatureVector*>>& m, const std::string& preset,
      int64_t trial, const std::string& who) {
    auto it = m.find(preset);
    if (it == m.end() || it->second.empty()) return nullptr;
    const auto& list = it->second;
    if (list.size() == 1) return list.front();
    if (trial < 0 || static_cast<size_t>(trial) >= list.size()) {
      throw std::invalid_argument("features: " + who + " has " + std::to_string(list.size()) +
                                  " '" + preset + "' vectors, one per trial, but no vector " +
                                  std::to_string(trial));
    }
    return list[static_cast<size_t>(trial)];
  }

  static void check_size(std::map<std::string, size_t>& sizes, const std::string& preset,
                         const FeatureVector& f, const char* port) {
    for (float x : f.values) {
      if (!std::isfinite(x)) {
        throw std::invalid_argument(std::string(port) + ": a '" + preset +
                                    "' vector has a non-finite value");
      }
    }
    auto [it, fresh] = sizes.emplace(preset, f.values.size());
    if (!fresh && it->second != f.values.size()) {
      throw std::invalid_argument(std::string(port) + ": '" + preset + "' vectors of " +
                                  std::to_string(f.values.size()) + " and " +
                                  std::to_string(it->second) + " values");
    }
  }

  /// Every tool-pose with augmentation must have the same number of samples for each preset.
  static void add_augmented(
      AffordanceDataset& ds, const std::map<int64_t, const ToolPose*>& poses,
      const std::map<int64_t, std::map<std::string, std::vector<const FeatureVector*>>>& aug,
      const std::map<std::string, size_t>& preset_size) {
    Eigen::Index rows = 0;
    for (const auto& [ts, by_preset] : aug) {
      size_t n = 0;
      for (const auto& [preset, list] : by_preset) {
        if (n != 0 && list.size() != n) {
          throw std::invalid_argument("augmented: tool-pose " + std::to_string(ts) +
                                      " has different sample counts per preset");
        }
        n = list.size();
      }
      if (by_preset.size() != preset_size.size()) {
        throw std::invalid_argument("augmented: tool-pose " + std::to_string(ts) +
                                    " lacks augmented vectors of some presets");
      }
      rows += static_cast<Eigen::Index>(n);
    }
    for (const auto& [preset, n] : preset_size) {
      ds.augmented_features[preset].resize(rows, static_cast<Eigen::Index>(n));
    }
    Eigen::Index r = 0;
    for (const auto& [ts, by_preset] : aug) {
      const ToolPose& tp = *poses.at(ts);
      const size_t n = by_preset.begin()->second.size();
      for (size_t s = 0; s < n; ++s, ++r) {
        ds.augmented.push_back(TrialInfo{tp.tool->name, tp.tool->family, tp.grasp.phi_deg,
                                         tp.grasp.delta_cm, static_cast<int64_t>(s)});
        for (const auto& [preset, list] : by_preset) {
          const FeatureVector& f = *list[s];
          for (size_t j = 0; j < f.values.size(); ++j) {
            ds.augmented_features[preset](r, static_cast<Eigen::Index>(j)) =
                static_cast<double>(f.values[j]);
          }
        }
      }
    }
  }

  Params p_;
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(AssembleDataset);

/// Action selection in the simulator: the requested drag (or pull) with the named tool held in
/// the request's grasp, object placement from the request's seed. An infeasible action has
/// effect 0, as in the gathered trials.
learning::ActionExecutor simulator_executor(const AffordanceDataset& ds) {
  const std::string action = ds.action;
  if (action != "drag" && action != "pull") {
    throw std::invalid_argument("executor sim: action '" + action +
                                "' is not one the simulator executes (drag, pull)");
  }
  // Aimed as the gathering aimed them: with the tooltip the robot perceived, when the dataset
  // has it, else the true one.
  return [action, aims = ds.aims](const learning::ActionRequest& req) {
    const std::shared_ptr<const ToolModel> tool = find_tool(req.pose.tool);
    const Grasp g{req.pose.phi_deg, req.pose.delta_cm};
    WorldConfig cfg;
    auto aim = aims.find({req.pose.tool, req.pose.phi_deg, req.pose.delta_cm});
    if (aim != aims.end()) cfg.aim_tooltip_hand = aim->second;
    const ActionResult r = action == "drag" ? drag(*tool, g, req.action_value, req.seed, cfg)
                                            : pull(*tool, g, req.action_value, req.seed, cfg);
    return r.feasible ? r.effect_m : 0.0;
  };
}

const bool kSimExecutorRegistered = [] {
  learning::register_action_executor("sim", simulator_executor);
  return true;
}();

}  // namespace
}  // namespace affordflow::sim
