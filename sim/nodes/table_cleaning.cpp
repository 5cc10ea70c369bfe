#include "table_cleaning.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/table_actions.h"
#include "features/augment.h"
#include "features/omsegi.h"
#include "perception/incorporation.h"
#include "perception/tool_frame.h"
#include "recognition_training.h"
#include "scene/scene_map.h"

namespace affordflow::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector2d planar_direction(double theta_deg) {
  const double t = theta_deg * kPi / 180.0;
  return {-std::sin(t), std::cos(t)};  // drag()'s: 0 -> +Y, 90 -> -X, 180 -> -Y, 270 -> +X
}

std::string phi_key(double phi) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", phi);
  return b;
}

}  // namespace

const char* policy_name(CleaningPolicy p) {
  switch (p) {
    case CleaningPolicy::kSelection:
      return "selection";
    case CleaningPolicy::kHandover:
      return "handover";
    case CleaningPolicy::kRandomAction:
      return "random_action";
    case CleaningPolicy::kOracle:
      break;
  }
  return "oracle";
}

bool parse_policy(const std::string& name, CleaningPolicy* out) {
  for (CleaningPolicy p : {CleaningPolicy::kSelection, CleaningPolicy::kHandover,
                           CleaningPolicy::kRandomAction, CleaningPolicy::kOracle}) {
    if (name == policy_name(p)) {
      *out = p;
      return true;
    }
  }
  return false;
}

double cleaning_cost(const TableZones& z, const Eigen::Vector2d& xy, double drag_length) {
  // Half a drag length of margin: a landing just inside the near zone is worth as much as one
  // deeper in, one just short of it is worth a drag less. Inside the near zones, a landing
  // within 5 cm of the split costs up to half an action more: the robot sees objects to a few
  // millimetres and its drags scatter by centimetres.
  const double far = (z.x_split - xy.x()) / drag_length + 0.5;
  auto shallow = [](double depth) { return 0.5 * std::max(0.0, 1.0 - depth / 0.05); };
  switch (z.zone_of(xy)) {
    case Zone::kTake:
      return 1 + shallow(std::min(xy.x() - z.x_split, z.y_split - xy.y()));
    case Zone::kPush:
      return 2 + shallow(xy.x() - z.x_split);
    case Zone::kToolLeft:
      return 2 + far;
    case Zone::kToolRight:
      return 3 + far;
    case Zone::kOutOfRange:
      break;
  }
  return 10;
}

bool near_workspace_edge(const TableZones& z, const Eigen::Vector2d& xy, double margin) {
  return xy.x() < z.x_min + margin || xy.x() > z.x_max - margin || xy.y() < z.y_min + margin ||
         xy.y() > z.y_max - margin;
}

// ---------------------------------------------------------------------------------------------
// What the robot knows about tools.

ToolKnowledge::ToolKnowledge(std::vector<ToolModel> rack,
                             std::shared_ptr<const learning::AffordanceModel> model,
                             const CleaningOptions& options, int training_views, int threads)
    : rack_(std::move(rack)), model_(std::move(model)), options_(options) {
  if (rack_.empty()) throw std::invalid_argument("the tool rack is empty");
  if (!model_) throw std::invalid_argument("no affordance model");
  const learning::ModelInfo& info = model_->info();
  if (info.action != "drag")
    throw std::invalid_argument("the model predicts the effects of '" + info.action +
                                "', the behaviour drags objects: use a drag model");
  if (const learning::MultiModel* mm = model_->multi_model();
      mm && mm->variant() == learning::MultiModelVariant::kCanonical)
    throw std::invalid_argument(
        "the model is a canonical multi-model, which needs the grasp; "
        "use an oriented model (e.g. the main experiment's BALAN)");
  OmsEgiSpec spec;
  if (!omsegi_preset(info.preset, &spec))
    throw std::invalid_argument("the model reads features '" + info.preset +
                                "', not an oriented OMS-EGI preset (BALAN, EGI, OCCUP)");
  for (double d : options_.directions) {
    Eigen::Index col = -1;
    for (size_t k = 0; k < info.action_values.size(); ++k)
      if (std::abs(std::remainder(info.action_values[k] - d, 360.0)) < 1e-6)
        col = static_cast<Eigen::Index>(k);
    if (col < 0)
      throw std::invalid_argument("the model predicts no drag in direction " + phi_key(d) +
                                  " deg; its directions are its action values");
    columns_.push_back(col);
  }
  RecognizerTraining training;
  training.views = training_views;
  training.seed = options_.seed;
  training.threads = threads;
  RecognitionParams params;
  params.pose.max_views = 5;
  recognizer_ = make_recognizer(rack_, training, params);
}

std::shared_ptr<const ToolPrediction> ToolKnowledge::predict_oriented(
    const PointCloud& oriented, const std::string& key) const {
  auto out = std::make_shared<ToolPrediction>();
  OmsEgiSpec spec;
  omsegi_preset(model_->info().preset, &spec);
  const PreparedCloud c = prepare_cloud(oriented, "hand", NormalOptions{});
  if (!c.error.empty()) {
    out->reason = "its oriented model gives no features: " + c.error;
    return out;
  }
  const std::string descriptor = omsegi_descriptor(spec, OmsEgiVariant::kOriented);
  const size_t dim = omsegi_length(spec);
  if (std::string e = model_->check_input(descriptor, dim); !e.empty()) {
    out->reason = "the model refuses the features: " + e;
    return out;
  }
  // The mean prediction over turned copies, as perceive_and_predict: a feature a degree's turn
  // changes does not decide alone.
  std::vector<Eigen::Matrix3f> turns;
  if (options_.turns <= 1 || options_.turn_deg <= 0) {
    turns.push_back(Eigen::Matrix3f::Identity());
  } else {
    turns = jitter_rotations({options_.turns, options_.turn_deg, options_.seed},
                             derive_seed(options_.seed, "turns/" + key));
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(turns.size()), static_cast<Eigen::Index>(dim));
  PreparedCloud rotated;
  std::vector<float> values;
  for (size_t t = 0; t < turns.size(); ++t) {
    rotate_vectors(c.points, turns[t], rotated.points);
    rotate_vectors(c.normals, turns[t], rotated.normals);
    omsegi_histograms(rotated.points, rotated.normals, spec, values);
    for (size_t k = 0; k < dim; ++k)
      x(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(k)) = values[k];
  }
  try {
    const Eigen::RowVectorXd mean = model_->predict(x).colwise().mean();
    for (Eigen::Index col : columns_) out->effects.push_back(mean(col));
  } catch (const std::exception& e) {
    out->reason = std::string("the model refuses the features: ") + e.what();
    return out;
  }
  for (double e : out->effects) {
    if (!std::isfinite(e)) {
      out->reason = "the model predicts a non-finite effect";
      out->effects.clear();
      return out;
    }
  }
  out->usable = true;
  return out;
}

std::shared_ptr<const ToolPrediction> ToolKnowledge::known(size_t tool, const Grasp& g) const {
  const ToolModel& t = rack_.at(tool);
  const std::string key = "known/" + t.name + "/" + phi_key(g.phi_deg) + "/" + phi_key(g.delta_cm);
  {
    std::lock_guard lock(mutex_);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  }
  auto p = std::const_pointer_cast<ToolPrediction>(predict_oriented(oriented_cloud(t, g), key));
  p->tooltip = tooltip_in_hand(t, g);
  p->recognised = t.name;
  std::lock_guard lock(mutex_);
  return cache_.emplace(key, std::move(p)).first->second;
}

std::shared_ptr<const ToolPrediction> ToolKnowledge::perceived(size_t tool, const Grasp& g) const {
  const ToolModel& t = rack_.at(tool);
  const std::string key =
      "perceived/" + t.name + "/" + phi_key(g.phi_deg) + "/" + phi_key(g.delta_cm);
  {
    std::lock_guard lock(mutex_);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  }
  CameraConfig camera;
  camera.color = false;
  std::vector<View> views;
  for (int k = 0; k < 5; ++k)
    views.push_back(render_view(
        t, g, k, derive_seed(options_.seed, key + "/view/" + std::to_string(k)), camera));
  std::vector<const CameraView*> ptrs;
  for (const View& v : views) ptrs.push_back(&v);
  const Recognition r = recognizer_->recognize(ptrs);
  std::shared_ptr<ToolPrediction> p;
  if (!r.known) {
    // Not one of the rack's models as far as the robot can tell: it reconstructs the tool from
    // the views instead (as perceive_and_predict does) and finds its tooltip from the shape.
    const std::string why = "not recognised (" + (r.error.empty() ? r.reason : r.error) + ")";
    const Reconstruction rec = reconstruct(ptrs, ReconstructParams{});
    const ToolFrame frame = rec.error.empty() ? estimate_tool_frame(rec.model) : ToolFrame{};
    if (!rec.error.empty() || !frame.ok) {
      p = std::make_shared<ToolPrediction>();
      p->reason = why + " and not reconstructed: " + (rec.error.empty() ? frame.error : rec.error);
    } else {
      p = std::const_pointer_cast<ToolPrediction>(predict_oriented(rec.model, key));
      p->tooltip = frame.tooltip;
      p->recognised = "reconstructed";
      if (!p->usable) p->reason = why + "; reconstructed, " + p->reason;
    }
  } else {
    p = std::const_pointer_cast<ToolPrediction>(predict_oriented(r.pose.oriented, key));
    p->tooltip = r.pose.tooltip;
    p->recognised = r.name;
  }
  std::lock_guard lock(mutex_);
  return cache_.emplace(key, std::move(p)).first->second;
}

// ---------------------------------------------------------------------------------------------
// One episode.

namespace {

int zone_priority(Zone z) {
  switch (z) {
    case Zone::kTake:
      return 0;
    case Zone::kPush:
      return 1;
    case Zone::kToolRight:
      return 2;
    case Zone::kToolLeft:
      return 3;
    case Zone::kOutOfRange:
      break;
  }
  return 4;
}

/// The arm reaching from the shoulder to `hand` (R), as the head camera sees it right after an
/// action: a 7 cm thick bar and the hand, over the table.
TriangleMesh arm_mesh(const Eigen::Vector3d& hand) {
  TriangleMesh m;
  const Eigen::Vector3d shoulder(-0.02, 0.20, 0.10);
  const Eigen::Vector3d d = hand - shoulder;
  Box bar;
  bar.center = 0.5 * (hand + shoulder);
  bar.half = Eigen::Vector3d(0.5 * d.norm(), 0.035, 0.035);
  bar.rotation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), d.normalized())
                     .toRotationMatrix();
  m.append_box(bar);
  Box palm;
  palm.center = hand;
  palm.half = Eigen::Vector3d(0.045, 0.045, 0.03);
  m.append_box(palm);
  return m;
}

struct Decision {
  bool act = false;
  size_t tool = 0;
  Grasp grasp;
  size_t direction = 0;
  double gain = 0;
  std::string reason;
  bool have_result = false;  // the oracle simulated it already
  TableActionResult result;
};

class Episode {
 public:
  Episode(const std::vector<TableObject>& scene, CleaningPolicy policy, int index, uint64_t seed,
          const ToolKnowledge& knowledge, const CleaningOptions& options)
      : o_(options),
        k_(knowledge),
        seed_(seed),
        rng_(derive_seed(seed, "handover")),
        map_(map_options()) {
    r_.policy = policy;
    r_.episode = index;
    r_.start = scene;
    objects_ = scene;
    on_table_.assign(scene.size(), true);
    r_.outcome.assign(scene.size(), "");
  }

  /// The scene map keeps what is hidden (no ray reaches it) and follows what moved within one
  /// observation: OctoMap's clamping at 0.8 and 0.2 lets two frames that see through a voxel
  /// clear it, and two that see something in it fill it, however long it was the other way.
  static scene::SceneMapOptions map_options() {
    scene::SceneMapOptions m;
    m.clamping_max = 0.8;
    m.clamping_min = 0.2;
    return m;
  }

  EpisodeResult run() {
    const int budget = o_.steps_per_object * static_cast<int>(objects_.size()) + 2;
    observe();
    int step = 0;
    for (;; ++step) {
      const int target = choose_target();
      if (target < 0) break;
      if (step >= budget) {
        r_.budget_exhausted = true;
        break;
      }
      do_step(step, seen_[static_cast<size_t>(target)]);
    }
    for (size_t i = 0; i < objects_.size(); ++i) {
      if (!r_.outcome[i].empty()) continue;
      bool helped = false;
      for (const auto& h : help_spots_) helped |= (h - objects_[i].xy).norm() < 0.05;
      r_.outcome[i] = helped ? "help" : r_.budget_exhausted ? "budget" : "unseen";
    }
    return std::move(r_);
  }

 private:
  // -- perception --------------------------------------------------------------------------
  /// Fuses the head camera's frames of the table into the map: the standard gazes, and first,
  /// after an action, one at where it happened (the arm still over the table in it, so what the
  /// arm hides there is kept from before).
  void observe(const std::optional<Eigen::Vector2d>& site = std::nullopt) {
    std::vector<TriangleMesh> meshes;
    std::vector<size_t> index;
    for (size_t i = 0; i < objects_.size(); ++i) {
      if (!on_table_[i]) continue;
      meshes.push_back(objects_[i].mesh(o_.world.table_z));
      index.push_back(i);
    }
    CameraConfig camera;
    camera.color = false;
    std::vector<Eigen::Vector3d> gazes;
    if (site) gazes.emplace_back(site->x(), site->y(), o_.world.table_z);
    gazes.insert(gazes.end(), o_.gazes.begin(), o_.gazes.end());
    for (size_t g = 0; g < gazes.size(); ++g) {
      const TriangleMesh body = (g == 0 && arm_) ? *arm_ : TriangleMesh{};
      const uint64_t noise = derive_seed(
          seed_, "observe/" + std::to_string(r_.observations) + "/" + std::to_string(g));
      map_.insert(render_table_view(meshes, body, gazes[g], noise, camera));
    }
    arm_.reset();
    ++r_.observations;
    scene::ObjectOptions oo;
    oo.table_z = o_.world.table_z;
    seen_ = map_.objects(oo);
    for (size_t i : index) {
      double best = 1e9;
      for (const auto& s : seen_) best = std::min(best, (s.xy - objects_[i].xy).norm());
      if (best < 0.03)
        r_.map_errors_m.push_back(best);
      else
        ++r_.map_missed;
    }
  }

  bool near_spot(const std::vector<Eigen::Vector2d>& spots, const Eigen::Vector2d& xy) const {
    for (const auto& s : spots)
      if ((s - xy).norm() < 0.03) return true;
    return false;
  }

  /// The seen object to act on: by zone priority, then nearest the robot; -1 when none is left.
  int choose_target() const {
    int best = -1;
    std::pair<int, double> key{99, 0};
    for (size_t i = 0; i < seen_.size(); ++i) {
      if (near_spot(help_spots_, seen_[i].xy)) continue;
      const std::pair<int, double> k{zone_priority(o_.zones.zone_of(seen_[i].xy)),
                                     -seen_[i].xy.x()};
      if (best < 0 || k < key) {
        best = static_cast<int>(i);
        key = k;
      }
    }
    return best;
  }

  /// The true object (index into objects_) where the robot sees `s`, or -1.
  int object_at(const scene::SceneObject& s) const {
    int best = -1;
    double best_d = 1e9;
    for (size_t i = 0; i < objects_.size(); ++i) {
      if (!on_table_[i]) continue;
      const double d = (objects_[i].xy - s.xy).norm();
      if (d < objects_[i].footprint_radius() + 0.02 && d < best_d) {
        best = static_cast<int>(i);
        best_d = d;
      }
    }
    return best;
  }

  // -- the step ----------------------------------------------------------------------------
  CleaningStep new_step(int step, const scene::SceneObject& s, const std::string& action) const {
    CleaningStep st;
    st.step = step;
    st.action = action;
    st.seen_xy = s.xy;
    st.zone = zone_name(o_.zones.zone_of(s.xy));
    return st;
  }

  void log(CleaningStep st) {
    for (size_t i = 0; i < objects_.size(); ++i)
      st.positions.push_back(on_table_[i] ? objects_[i].xy : Eigen::Vector2d(kNaN, kNaN));
    st.objects = objects_;
    const int step = st.step;
    r_.steps.push_back(std::move(st));
    if (pending_help_) {  // the step's failure made the robot give up on that spot
      CleaningStep h = std::move(*pending_help_);
      pending_help_.reset();
      h.step = step;
      h.positions = r_.steps.back().positions;
      h.objects = r_.steps.back().objects;
      r_.steps.push_back(std::move(h));
    }
  }

  void help(int step, const scene::SceneObject& s, const std::string& why) {
    CleaningStep st = new_step(step, s, "help");
    st.reason = why;
    help_spots_.push_back(s.xy);
    ++r_.help_requests;
    log(std::move(st));
  }

  void do_step(int step, const scene::SceneObject& s) {
    const Zone zone = o_.zones.zone_of(s.xy);
    switch (zone) {
      case Zone::kOutOfRange:
        help(step, s, "out of range: neither the hand nor a tool reaches it");
        return;
      case Zone::kTake:
        take(step, s);
        return;
      case Zone::kPush:
        push(step, s);
        return;
      case Zone::kToolLeft:
      case Zone::kToolRight:
        tool_action(step, s);
        return;
    }
  }

  void take(int step, const scene::SceneObject& s) {
    CleaningStep st = new_step(step, s, "take");
    st.tool = "hand";
    st.path_from = st.path_to = s.xy;
    ++r_.actions;
    arm_ = arm_mesh(Eigen::Vector3d(s.xy.x(), s.xy.y(), o_.world.table_z + 0.10));
    const int i = object_at(s);
    if (i < 0 || (objects_[static_cast<size_t>(i)].xy - s.xy).norm() >
                     objects_[static_cast<size_t>(i)].footprint_radius() + 0.015) {
      st.failed = true;
      st.reason = "the hand closed on nothing: no object where the map has one";
      fail_at(s.xy);
    } else {
      st.object = i;
      st.reason = "in the take zone: grasp it and drop it into the box";
      on_table_[static_cast<size_t>(i)] = false;
      // The object is in the hand, then in the box: the robot takes it out of its map.
      const Eigen::Vector3d half(0.5 * s.size.x() + 0.01, 0.5 * s.size.y() + 0.01, 0.0);
      map_.clear(Eigen::AlignedBox3d(
          Eigen::Vector3d(s.xy.x() - half.x(), s.xy.y() - half.y(), o_.world.table_z + 0.012),
          Eigen::Vector3d(s.xy.x() + half.x(), s.xy.y() + half.y(), s.top_z + 0.02)));
      r_.outcome[static_cast<size_t>(i)] = "cleared";
    }
    log(std::move(st));
    observe(s.xy);
  }

  void push(int step, const scene::SceneObject& s) {
    CleaningStep st = new_step(step, s, "push");
    st.tool = "hand";
    st.theta_deg = 180;
    const double half = 0.5 * std::max(s.size.x(), s.size.y());
    const double length = std::clamp(s.xy.y() - o_.zones.y_split + 0.04 + half, 0.05, 0.30);
    st.reason = "in the push zone: push it left with the hand, " +
                std::to_string(static_cast<int>(std::lround(length * 100))) + " cm";
    execute(st, s, hand_pusher(), Grasp{}, tip_start(s, 180.0), 180.0, length, o_.world);
    log(std::move(st));
    observe(s.xy);
  }

  // -- tools -------------------------------------------------------------------------------
  /// Where the tooltip goes down to drag the object seen as `s` along theta: behind it by its
  /// seen extent along the direction and 2 cm.
  Eigen::Vector2d tip_start(const scene::SceneObject& s, double theta) const {
    const Eigen::Vector2d d = planar_direction(theta);
    const double behind =
        0.5 * (std::abs(d.x()) * s.size.x() + std::abs(d.y()) * s.size.y()) + 0.02;
    return s.xy - d * behind;
  }

  /// The best direction for prediction `p` of tool-pose (tool, g) on the object seen as `s`:
  /// (index, gain); gain -inf when no direction is allowed (excluded here, or out of the arm's
  /// reach with the tooltip where the robot believes it).
  std::pair<size_t, double> best_direction(const ToolPrediction& p, const scene::SceneObject& s,
                                           size_t tool, const Grasp& g) const {
    std::pair<size_t, double> best{0, -std::numeric_limits<double>::infinity()};
    if (!p.usable) return best;
    const double here = cleaning_cost(o_.zones, s.xy, o_.drag_length);
    for (size_t j = 0; j < o_.directions.size(); ++j) {
      const double theta = o_.directions[j];
      if (excluded(s.xy, tool, g.phi_deg, j)) continue;
      if (!drag_reach_problem(g, p.tooltip, tip_start(s, theta), theta, o_.drag_length, o_.world)
               .empty())
        continue;
      // A predicted effect of a few millimetres is the model's noise, not a drag worth making.
      if (!(p.effects[j] >= o_.min_effect)) continue;
      const double e = std::min(p.effects[j], o_.drag_length);
      const Eigen::Vector2d landing = s.xy + e * planar_direction(theta);
      // Drags scatter by centimetres: one meant to end near the workspace's edge may leave it.
      if (near_workspace_edge(o_.zones, landing, o_.edge_margin)) continue;
      const double gain = here - cleaning_cost(o_.zones, landing, o_.drag_length);
      if (gain > best.second) best = {j, gain};
    }
    return best;
  }

  bool excluded(const Eigen::Vector2d& xy, size_t tool, double phi, size_t dir) const {
    for (const auto& e : exclusions_)
      if (e.tool == tool && e.phi == phi && e.dir == dir && (e.xy - xy).norm() < 0.03) return true;
    return false;
  }

  void request(int step, const scene::SceneObject& s, size_t tool, double phi,
               const std::string& why) {
    CleaningStep st = new_step(step, s, "tool_request");
    st.tool = k_.tool(tool).name;
    st.phi_deg = phi;
    st.reason = why;
    ++r_.tool_requests;
    held_ = true;
    held_tool_ = tool;
    held_grasp_ = Grasp{phi, 0.0, 0.0};
    held_pred_ = r_.policy == CleaningPolicy::kOracle ? k_.known(tool, held_grasp_)
                                                      : k_.perceived(tool, held_grasp_);
    if (!held_pred_->usable) st.reason += "; handed, it is useless: " + held_pred_->reason;
    log(std::move(st));
  }

  std::pair<size_t, double> random_tool_pose() {
    const size_t n = k_.size() * o_.phis.size();
    const size_t pick = static_cast<size_t>(rng_() % n);
    return {pick / o_.phis.size(), o_.phis[pick % o_.phis.size()]};
  }

  void tool_action(int step, const scene::SceneObject& s) {
    Decision d;
    switch (r_.policy) {
      case CleaningPolicy::kSelection:
        d = decide_selection(step, s);
        break;
      case CleaningPolicy::kHandover:
        d = decide_handover(step, s);
        break;
      case CleaningPolicy::kRandomAction:
        d = decide_random(step, s);
        break;
      case CleaningPolicy::kOracle:
        d = decide_oracle(step, s);
        break;
    }
    if (!d.act) {
      help(step, s, d.reason);
      return;
    }
    CleaningStep st = new_step(step, s, "drag");
    st.tool = k_.tool(d.tool).name;
    st.phi_deg = d.grasp.phi_deg;
    st.theta_deg = o_.directions[d.direction];
    st.predicted_gain = d.gain;
    st.reason = d.reason;
    WorldConfig cfg = o_.world;
    if (r_.policy != CleaningPolicy::kOracle) cfg.aim_tooltip_hand = held_pred_->tooltip;
    const double theta = o_.directions[d.direction];
    if (d.have_result) {
      st.path_from = tip_start(s, theta);
      st.path_to = st.path_from + o_.drag_length * planar_direction(theta);
      record(st, s, d.result);
    } else
      execute(st, s, k_.tool(d.tool), d.grasp, tip_start(s, theta), theta, o_.drag_length, cfg);
    if (st.failed) exclusions_.push_back({s.xy, d.tool, d.grasp.phi_deg, d.direction});
    log(std::move(st));
    observe(s.xy);
  }

  Decision act_with_held(const scene::SceneObject& s, const std::string& why) const {
    Decision d;
    if (!held_pred_->usable) {
      d.reason = "the held tool is useless: " + held_pred_->reason;
      return d;
    }
    const auto [dir, gain] = best_direction(*held_pred_, s, held_tool_, held_grasp_);
    d.act = gain >= o_.min_gain;
    d.tool = held_tool_;
    d.grasp = held_grasp_;
    d.direction = dir;
    d.gain = gain;
    d.reason = why + ": predicted effect " +
               std::to_string(static_cast<int>(std::lround(100 * held_pred_->effects[dir]))) +
               " cm, gain " + std::to_string(gain).substr(0, 4);
    return d;
  }

  /// Tool selection's score of a tool-pose with prediction `p`: its gain on the target (-inf
  /// below min_gain) plus half the gains it promises on the other objects that need a tool, so
  /// the robot asks for a tool it can keep for the rest of the table.
  double selection_score(const ToolPrediction& p, const scene::SceneObject& target, size_t tool,
                         const Grasp& g) const {
    const double gain = best_direction(p, target, tool, g).second;
    if (!(gain >= o_.min_gain)) return -std::numeric_limits<double>::infinity();
    double others = 0;
    for (const scene::SceneObject& o : seen_) {
      if ((o.xy - target.xy).norm() < 1e-9 || near_spot(help_spots_, o.xy)) continue;
      const Zone z = o_.zones.zone_of(o.xy);
      if (z != Zone::kToolLeft && z != Zone::kToolRight) continue;
      others += std::max(0.0, best_direction(p, o, tool, g).second);
    }
    return gain + 0.5 * others;
  }

  Decision decide_selection(int step, const scene::SceneObject& s) {
    struct Candidate {
      size_t tool;
      double phi;
      double score;
    };
    std::vector<Candidate> rack;
    for (size_t t = 0; t < k_.size(); ++t)
      for (double phi : o_.phis) {
        const Grasp g{phi, 0, 0};
        rack.push_back({t, phi, selection_score(*k_.known(t, g), s, t, g)});
      }
    std::stable_sort(rack.begin(), rack.end(),
                     [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    if (held_) {
      Decision d = act_with_held(s, "the held tool will do");
      const double held = selection_score(*held_pred_, s, held_tool_, held_grasp_);
      if (d.act && (rack.empty() || held + o_.switch_margin >= rack.front().score)) return d;
    }
    int requests = 0;
    for (const Candidate& c : rack) {
      if (requests >= o_.tool_requests_per_target || !std::isfinite(c.score)) break;
      if (held_ && c.tool == held_tool_ && c.phi == held_grasp_.phi_deg) continue;
      request(step, s, c.tool, c.phi,
              "tool selection: the rack's best tool-pose for it and the rest of the table "
              "(score " +
                  std::to_string(c.score).substr(0, 4) + ")");
      ++requests;
      Decision d = act_with_held(s, "selected " + k_.tool(c.tool).name);
      if (d.act) return d;
    }
    Decision none;
    none.reason = requests == 0 ? "no tool-pose of the rack is predicted to bring it closer"
                                : "no tool handed is predicted to bring it closer";
    if (requests == 0) {
      if (auto p = k_.known(0, Grasp{o_.phis.front(), 0, 0}); !p->usable)
        none.reason += " (" + p->reason + ")";
    }
    return none;
  }

  Decision decide_handover(int step, const scene::SceneObject& s) {
    if (held_) {
      Decision d = act_with_held(s, "the held tool will do");
      if (d.act) return d;
    }
    for (int requests = 0; requests < o_.tool_requests_per_target; ++requests) {
      const auto [tool, phi] = random_tool_pose();
      request(
          step, s, tool, phi,
          held_ ? "the held tool is predicted useless for it: another, please" : "a tool, please");
      Decision d = act_with_held(s, "handed " + k_.tool(tool).name);
      if (d.act) return d;
    }
    Decision none;
    none.reason = "none of the tools handed is predicted to bring it closer";
    return none;
  }

  Decision decide_random(int step, const scene::SceneObject& s) {
    if (!held_) {
      const auto [tool, phi] = random_tool_pose();
      request(step, s, tool, phi, "a tool, please");
    }
    Decision d;
    std::vector<size_t> reachable;
    for (size_t j = 0; j < o_.directions.size(); ++j) {
      const double theta = o_.directions[j];
      if (drag_reach_problem(held_grasp_, held_pred_->tooltip, tip_start(s, theta), theta,
                             o_.drag_length, o_.world)
              .empty())
        reachable.push_back(j);
    }
    if (reachable.empty()) {
      d.reason = "no drag with the handed tool is within the arm's reach";
      return d;
    }
    d.act = true;
    d.tool = held_tool_;
    d.grasp = held_grasp_;
    d.direction = reachable[static_cast<size_t>(rng_() % reachable.size())];
    d.reason = "a random feasible direction with the handed tool";
    return d;
  }

  Decision decide_oracle(int step, const scene::SceneObject& s) {
    Decision none;
    const int i = object_at(s);
    if (i < 0) {
      none.reason = "the oracle finds no object where the map has one";
      return none;
    }
    size_t target = 0;
    const std::vector<TableObject> on = on_table(static_cast<size_t>(i), &target);
    const uint64_t seed = action_seed(step);
    const double here =
        cleaning_cost(o_.zones, objects_[static_cast<size_t>(i)].xy, o_.drag_length);
    // Every candidate drag of the held tool-pose and of the rack's, simulated at once (on
    // simulator servers, in parallel), then scored in that order.
    struct Candidate {
      size_t tool;
      double phi;
      size_t direction;
      bool held;
    };
    std::vector<Candidate> candidates;
    std::vector<TableDrag> drags;
    auto add = [&](size_t tool, double phi, bool held) {
      for (size_t j = 0; j < o_.directions.size(); ++j) {
        candidates.push_back({tool, phi, j, held});
        drags.push_back({&k_.tool(tool), k_.tool(tool).name, Grasp{phi, 0, 0}, on, target,
                         tip_start(s, o_.directions[j]), o_.directions[j], o_.drag_length, seed,
                         o_.world});
      }
    };
    if (held_) add(held_tool_, held_grasp_.phi_deg, true);
    for (size_t t = 0; t < k_.size(); ++t)
      for (double phi : o_.phis) add(t, phi, false);
    std::vector<TableActionResult> results = run(drags);
    Decision held, rack;
    for (size_t c = 0; c < candidates.size(); ++c) {
      TableActionResult& r = results[c];
      if (!r.target.feasible) continue;
      const double gain =
          here - cleaning_cost(o_.zones, r.target.object_end.head<2>(), o_.drag_length);
      Decision& best = candidates[c].held ? held : rack;
      if (!best.act || gain > best.gain) {
        best.act = true;
        best.tool = candidates[c].tool;
        best.grasp = Grasp{candidates[c].phi, 0, 0};
        best.direction = candidates[c].direction;
        best.gain = gain;
        best.have_result = true;
        best.result = std::move(r);
      }
    }
    if (held.act && held.gain >= o_.min_gain && held.gain + o_.switch_margin >= rack.gain) {
      held.reason =
          "the held tool will do: simulated gain " + std::to_string(held.gain).substr(0, 4);
      return held;
    }
    if (!rack.act || rack.gain < o_.min_gain) {
      none.reason = "no tool-pose of the rack brings it closer (simulated)";
      return none;
    }
    request(step, s, rack.tool, rack.grasp.phi_deg, "the oracle's best tool-pose (simulated)");
    rack.reason = "simulated gain " + std::to_string(rack.gain).substr(0, 4);
    return rack;
  }

  // -- executing ---------------------------------------------------------------------------
  /// The objects still on the table (what the physics simulates) and where object `i` is
  /// among them.
  std::vector<TableObject> on_table(size_t i, size_t* target) const {
    std::vector<TableObject> on;
    for (size_t j = 0; j < objects_.size(); ++j) {
      if (!on_table_[j]) continue;
      if (j == i) *target = on.size();
      on.push_back(objects_[j]);
    }
    return on;
  }

  /// The drags in this process, or by the options' runner (simulator servers).
  std::vector<TableActionResult> run(const std::vector<TableDrag>& drags) const {
    if (o_.run_drags) return o_.run_drags(drags);
    std::vector<TableActionResult> out;
    out.reserve(drags.size());
    for (const TableDrag& d : drags)
      out.push_back(drag_on_table(*d.tool, d.grasp, d.objects, d.target, d.start, d.theta_deg,
                                  d.length_m, d.seed, d.cfg));
    return out;
  }

  uint64_t action_seed(int step) const {
    return derive_seed(seed_, "action/" + std::to_string(step));
  }

  void execute(CleaningStep& st, const scene::SceneObject& s, const ToolModel& tool, const Grasp& g,
               const Eigen::Vector2d& start, double theta, double length, const WorldConfig& cfg) {
    const int i = object_at(s);
    if (i < 0) {
      ++r_.actions;
      st.failed = true;
      st.reason += "; nothing there: no object where the map has one";
      fail_at(s.xy);
      return;
    }
    size_t target = 0;
    const std::vector<TableObject> on = on_table(static_cast<size_t>(i), &target);
    record(st, s,
           run({{&tool, tool.name, g, on, target, start, theta, length, action_seed(st.step), cfg}})
               .front());
  }

  /// Applies an action's result to the scene and the step.
  void record(CleaningStep& st, const scene::SceneObject& s, const TableActionResult& r) {
    ++r_.actions;
    const int i = object_at(s);
    st.object = i;
    const Eigen::Vector2d d = planar_direction(st.theta_deg);
    arm_ = arm_mesh(
        Eigen::Vector3d(s.xy.x() + 0.15 * d.x(), s.xy.y() + 0.15 * d.y(), o_.world.table_z + 0.12));
    if (!r.target.feasible) {
      st.failed = true;
      st.reason += "; infeasible: " + r.target.reason;
      fail_at(s.xy);
      return;
    }
    size_t k = 0;
    for (size_t j = 0; j < objects_.size(); ++j) {
      if (!on_table_[j]) continue;
      objects_[j] = r.after[k++];
      if (objects_[j].centre(o_.world.table_z).z() < o_.world.table_z - 0.03) {
        on_table_[j] = false;  // off the table's edge
        r_.outcome[j] = "fell";
      }
    }
    st.effect_m = r.target.effect_m;
    if (r.target.effect_m < 0.01) {
      st.failed = true;
      st.reason += "; it did not move";
      fail_at(s.xy);
    }
  }

  void fail_at(const Eigen::Vector2d& xy) {
    ++r_.failed_actions;
    int n = 1;
    for (const auto& f : failures_) n += (f - xy).norm() < 0.03;
    failures_.push_back(xy);
    if (n >= o_.failures_per_spot) {
      help_spots_.push_back(xy);
      ++r_.help_requests;
      CleaningStep st;
      st.action = "help";
      st.seen_xy = xy;
      st.zone = zone_name(o_.zones.zone_of(xy));
      st.reason = std::to_string(n) + " actions here moved nothing";
      pending_help_ = st;
    }
  }

  struct Exclusion {
    Eigen::Vector2d xy;
    size_t tool;
    double phi;
    size_t dir;
  };

  const CleaningOptions& o_;
  const ToolKnowledge& k_;
  uint64_t seed_;
  std::mt19937_64 rng_;
  EpisodeResult r_;
  std::vector<TableObject> objects_;
  std::vector<bool> on_table_;
  scene::SceneMap map_;
  std::vector<scene::SceneObject> seen_;
  std::vector<Eigen::Vector2d> help_spots_, failures_;
  std::vector<Exclusion> exclusions_;
  std::optional<TriangleMesh> arm_;
  std::optional<CleaningStep> pending_help_;
  bool held_ = false;
  size_t held_tool_ = 0;
  Grasp held_grasp_;
  std::shared_ptr<const ToolPrediction> held_pred_;
};

}  // namespace

EpisodeResult run_cleaning_episode(const std::vector<TableObject>& scene, CleaningPolicy policy,
                                   int episode, uint64_t episode_seed,
                                   const ToolKnowledge& knowledge, const CleaningOptions& options) {
  return Episode(scene, policy, episode, episode_seed, knowledge, options).run();
}

}  // namespace affordflow::sim
