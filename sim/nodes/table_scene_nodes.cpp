// sim_table_views / scene_map_report: seeded table-cleaning scenes as the head camera sees them,
// and the scene map's objects against the simulator's truth (table_scene.h, docs/scene.md).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/record.h"
#include "report_node.h"

namespace affordflow::sim {
namespace {

struct TableViewsParams {
  int64_t scenes = 50;
  int64_t seed = 1;
  int64_t min_objects = 3;
  int64_t max_objects = 6;
  std::vector<double> gazes = {-0.42, -0.18, -0.155, -0.42, 0.0, -0.155, -0.42, 0.18, -0.155};

  template <class V>
  void visit(V& v) {
    v("scenes", scenes, "number of scenes", range(1, 100000));
    v("seed", seed, "scene i is random_table_scene(derive(seed, i)); the noise is seeded too",
      at_least(0));
    v("min_objects", min_objects, "fewest objects per scene", range(0, 100));
    v("max_objects", max_objects, "most objects per scene", range(0, 100));
    v("gazes", gazes,
      "where the head looks, [x, y, z] per frame in the robot frame, metres (default: the "
      "table's left, middle and right)",
      list_size(3, 3 * (kViewsPerToolPose - 1)));
  }
  std::string validate() const {
    if (min_objects > max_objects) return "min_objects must not exceed max_objects";
    if (gazes.size() % 3) return "gazes must hold [x, y, z] triples";
    return "";
  }
};

std::shared_ptr<const std::vector<std::string>> truth_columns() {
  static const auto c = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"scene", "object", "shape", "zone", "x_m", "y_m", "yaw_deg",
                               "size_x_m", "size_y_m", "height_m"});
  return c;
}

class TableViews : public Node {
 public:
  static constexpr const char* kType = "sim_table_views";
  using Params = TableViewsParams;
  struct Ports {
    OutputPort<CameraView> view;
    OutputPort<Record> truth;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "Seeded table-cleaning scenes (random_table_scene: 3-6 cubes, boxes and cylinders over "
        "the workspace zones and beyond) and the head camera's depth frames of each, one per "
        "gaze, with the same noise model as every view. The frames of scene i have timestamps "
        "i * 16 + k (CameraView's group rule); the truth, one record per object, has "
        "timestamp i * 16.");
    return {d.output<CameraView>("view", "head-camera frame (depth, labels, pose)"),
            d.output<Record>("truth",
                             "scene, object, shape, zone, x_m, y_m, yaw_deg, "
                             "size_x_m, size_y_m, height_m")};
  }
  TableViews(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || next_ >= p_.scenes) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    const int64_t i = next_++;
    const uint64_t scene_seed =
        derive_seed(static_cast<uint64_t>(p_.seed), "table_scene/" + std::to_string(i));
    TableSceneOptions o;
    o.min_objects = static_cast<int>(p_.min_objects);
    o.max_objects = static_cast<int>(p_.max_objects);
    const auto objects = random_table_scene(scene_seed, o);
    const double table_z = WorldConfig{}.table_z;
    std::vector<TriangleMesh> meshes;
    for (const auto& ob : objects) meshes.push_back(ob.mesh(table_z));
    const TableZones zones;
    for (size_t k = 0; k < objects.size(); ++k) {
      const auto& ob = objects[k];
      auto rec = std::make_shared<Record>();
      rec->columns = truth_columns();
      rec->values = {i,           static_cast<int64_t>(k),
                     ob.shape,    std::string(zone_name(zones.zone_of(ob.xy))),
                     ob.xy.x(),   ob.xy.y(),
                     ob.yaw_deg,  ob.size.x(),
                     ob.size.y(), ob.size.z()};
      ctx.emit(ports_.truth, std::shared_ptr<const Record>(std::move(rec)), view_timestamp(i, 0));
    }
    for (size_t k = 0; 3 * k < p_.gazes.size(); ++k) {
      const Eigen::Vector3d gaze(p_.gazes[3 * k], p_.gazes[3 * k + 1], p_.gazes[3 * k + 2]);
      auto view = std::make_shared<CameraView>(render_table_view(
          meshes, {}, gaze, derive_seed(scene_seed, "view/" + std::to_string(k))));
      ctx.emit(ports_.view, std::move(view), view_timestamp(i, static_cast<int>(k)));
    }
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  int64_t next_ = 0;
};

struct SceneReportParams {
  double match_m = 0.03;
  std::string json = "scene_map.json";
  std::string table = "scene_map.md";

  template <class V>
  void visit(V& v) {
    v("match_m", match_m, "a found object within this distance of a true one is that object",
      range(0.001, 1.0));
    v("json", json, "summary file in the run directory", non_empty().written());
    v("table", table, "Markdown table in the run directory (\"\" = none)", written_path());
  }
};

class SceneMapReport : public ReportNode {
 public:
  static constexpr const char* kType = "scene_map_report";
  using Params = SceneReportParams;
  struct Ports {
    InputPort<Record> truth;
    InputPort<Record> objects;
    InputPort<Record> frames;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("sim").doc(
        "The scene map's objects against the simulator's truth, at the end of the streams: for "
        "each scene (timestamps i * 16 + k) the objects of its last frame are matched to the "
        "true ones (nearest first, within match_m); reports the objects found, the spurious "
        "ones, and the position and height errors (median, 95th percentile, maximum), overall "
        "and per zone. Writes `json` and `table`.");
    return {d.input<Record>("truth", "sim_table_views.truth").make_collect(),
            d.input<Record>("objects", "octomap_objects.objects").make_collect(),
            d.input<Record>("frames",
                            "octomap_fuse.stats: one per frame, so a frame whose map "
                            "holds no object counts")
                .make_collect()};
  }
  SceneMapReport(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    resolve_paths(env, p_.json, p_.table, "");
    return Status::Ok();
  }

 private:
  struct Found {
    Eigen::Vector2d xy;
    double height;
  };

  Status evaluate(ProcessContext& ctx) override {
    std::map<int64_t, int64_t> last_frame;  // scene -> timestamp of its last frame
    for (const Packet& p : ctx.collected(ports_.frames)) {
      const int64_t scene = tool_pose_of_timestamp(p.timestamp_ns);
      last_frame[scene] =
          std::max(last_frame.count(scene) ? last_frame[scene] : p.timestamp_ns, p.timestamp_ns);
    }
    std::map<int64_t, std::vector<Found>> found;
    for (const Packet& p : ctx.collected(ports_.objects)) {
      const int64_t scene = tool_pose_of_timestamp(p.timestamp_ns);
      if (!last_frame.count(scene) || last_frame[scene] != p.timestamp_ns) continue;
      const Record& r = p.get<Record>();
      found[scene].push_back({{r.number("x_m", "objects"), r.number("y_m", "objects")},
                              r.number("height_m", "objects")});
    }
    struct Truth {
      Eigen::Vector2d xy;
      double height;
      std::string zone;
    };
    std::map<int64_t, std::vector<Truth>> truth;
    for (const Packet& p : ctx.collected(ports_.truth)) {
      const Record& r = p.get<Record>();
      truth[static_cast<int64_t>(r.number("scene", "truth"))].push_back(
          {{r.number("x_m", "truth"), r.number("y_m", "truth")},
           r.number("height_m", "truth"),
           r.text("zone", "truth")});
    }
    std::vector<double> err, err_h;
    std::map<std::string, std::vector<double>> err_zone;
    std::map<std::string, std::pair<int, int>> zone_found;  // zone -> (found, objects)
    int objects = 0, matched = 0, spurious = 0;
    for (const auto& [scene, ts] : truth) {
      std::vector<Found> f = found[scene];
      std::vector<bool> used(f.size(), false);
      // Nearest pairs first, so two close objects do not steal each other's match.
      std::vector<std::tuple<double, size_t, size_t>> pairs;
      for (size_t a = 0; a < ts.size(); ++a)
        for (size_t b = 0; b < f.size(); ++b) {
          const double d = (ts[a].xy - f[b].xy).norm();
          if (d <= p_.match_m) pairs.emplace_back(d, a, b);
        }
      std::sort(pairs.begin(), pairs.end());
      std::vector<bool> done(ts.size(), false);
      for (const auto& [d, a, b] : pairs) {
        if (done[a] || used[b]) continue;
        done[a] = used[b] = true;
        err.push_back(d);
        err_h.push_back(std::abs(f[b].height - ts[a].height));
        err_zone[ts[a].zone].push_back(d);
      }
      for (size_t a = 0; a < ts.size(); ++a) {
        ++objects;
        ++zone_found[ts[a].zone].second;
        if (done[a]) {
          ++matched;
          ++zone_found[ts[a].zone].first;
        }
      }
      spurious += static_cast<int>(std::count(used.begin(), used.end(), false));
    }
    for (const auto& [scene, f] : found)
      if (!truth.count(scene)) spurious += static_cast<int>(f.size());

    nlohmann::json j{{"scenes", truth.size()},
                     {"objects", objects},
                     {"found", matched},
                     {"spurious", spurious},
                     {"position_error_mm",
                      {{"median", 1000 * quantile(err, 0.5)},
                       {"p95", 1000 * quantile(err, 0.95)},
                       {"max", 1000 * quantile(err, 1.0)}}},
                     {"height_error_mm", {{"median", 1000 * quantile(err_h, 0.5)}}}};
    std::string md =
        "# The scene map against the simulator's truth\n\n" + std::to_string(truth.size()) +
        " scenes, " + std::to_string(objects) + " objects: " + std::to_string(matched) +
        " found, " + std::to_string(spurious) + " spurious. Position error median " +
        fixed(1000 * quantile(err, 0.5), 1) + " mm, 95th percentile " +
        fixed(1000 * quantile(err, 0.95), 1) + " mm, maximum " +
        fixed(1000 * quantile(err, 1.0), 1) + " mm; height error median " +
        fixed(1000 * quantile(err_h, 0.5), 1) +
        " mm.\n\n| zone | objects | found | position error median mm |\n|---|---:|---:|---:|\n";
    for (const auto& [zone, c] : zone_found) {
      j["zones"][zone] = {{"objects", c.second},
                          {"found", c.first},
                          {"position_error_median_mm", 1000 * quantile(err_zone[zone], 0.5)}};
      md += "| " + zone + " | " + std::to_string(c.second) + " | " + std::to_string(c.first) +
            " | " + fixed(1000 * quantile(err_zone[zone], 0.5), 1) + " |\n";
    }
    if (Status s = write_text(json_, j.dump(2) + "\n"); !s.ok()) return s;
    if (!table_.empty())
      if (Status s = write_text(table_, md); !s.ok()) return s;
    return Status::Ok();
  }

  Params p_;
  Ports ports_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(TableViews);
AFFORDFLOW_REGISTER_NODE(SceneMapReport);

}  // namespace affordflow::sim
