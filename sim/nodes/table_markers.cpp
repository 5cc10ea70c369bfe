#include "table_markers.h"

#include <cmath>
#include <string>

namespace affordflow::sim {

namespace {

Marker marker(const std::string& ns, int32_t id, int32_t type) {
  Marker m;
  m.ns = ns;
  m.id = id;
  m.type = type;
  return m;
}

Eigen::Vector4f zone_colour(Zone z) {
  switch (z) {
    case Zone::kTake:
      return {0.47f, 0.78f, 0.47f, 0.5f};
    case Zone::kPush:
      return {0.90f, 0.78f, 0.47f, 0.5f};
    case Zone::kToolRight:
      return {0.47f, 0.67f, 0.90f, 0.5f};
    case Zone::kToolLeft:
      return {0.78f, 0.55f, 0.82f, 0.5f};
    case Zone::kOutOfRange:
      break;
  }
  return {0.67f, 0.67f, 0.67f, 0.5f};
}

}  // namespace

MarkerArray table_scene_markers(const EpisodeResult& r, int step, const TableZones& z,
                                double table_z) {
  MarkerArray out;
  out.frame = "robot";
  if (step < 0) {
    Marker clear = marker("", 0, Marker::kCube);
    clear.action = Marker::kDeleteAll;
    out.markers.push_back(clear);
    // The zones, as flat tiles on the table.
    struct Tile {
      Zone zone;
      double x0, x1, y0, y1;
    };
    const Tile tiles[] = {{Zone::kTake, z.x_split, z.x_max, z.y_min, z.y_split},
                          {Zone::kPush, z.x_split, z.x_max, z.y_split, z.y_max},
                          {Zone::kToolRight, z.x_min, z.x_split, z.y_split, z.y_max},
                          {Zone::kToolLeft, z.x_min, z.x_split, z.y_min, z.y_split}};
    for (const Tile& t : tiles) {
      Marker m = marker("zones", static_cast<int32_t>(t.zone), Marker::kCube);
      m.position = {0.5 * (t.x0 + t.x1), 0.5 * (t.y0 + t.y1), table_z + 0.001};
      m.scale = {t.x1 - t.x0, t.y1 - t.y0, 0.002};
      m.color = zone_colour(t.zone);
      out.markers.push_back(m);
    }
    Marker box = marker("drop_box", 0, Marker::kCube);
    box.position = {z.drop_box_xy.x(), z.drop_box_xy.y(), table_z + 0.5 * z.drop_box_size.z()};
    box.scale = z.drop_box_size;
    box.color = {0.55f, 0.35f, 0.24f, 0.6f};
    out.markers.push_back(box);
  }
  const CleaningStep* st = step >= 0 && step < static_cast<int>(r.steps.size())
                               ? &r.steps[static_cast<size_t>(step)]
                               : nullptr;
  const std::vector<TableObject>& objects = st ? st->objects : r.start;
  for (size_t i = 0; i < objects.size(); ++i) {
    const TableObject& o = objects[i];
    Marker m = marker("objects", static_cast<int32_t>(i),
                      o.shape == "cylinder" ? Marker::kCylinder : Marker::kCube);
    if (st && std::isnan(st->positions[i].x())) {
      m.action = Marker::kDelete;  // in the box
    } else {
      m.position = o.centre(table_z);
      m.orientation = Eigen::Quaterniond(o.rotation());
      m.scale = o.size;
      m.color = o.shape == "cylinder" ? Eigen::Vector4f(0.85f, 0.45f, 0.2f, 1.0f)
                : o.shape == "box"    ? Eigen::Vector4f(0.3f, 0.45f, 0.8f, 1.0f)
                                      : Eigen::Vector4f(0.8f, 0.25f, 0.25f, 1.0f);
    }
    out.markers.push_back(m);
  }
  Marker path = marker("action", 0, Marker::kArrow);
  if (st && std::isfinite(st->path_from.x()) && st->path_from != st->path_to) {
    path.points = {{st->path_from.x(), st->path_from.y(), table_z + 0.04},
                   {st->path_to.x(), st->path_to.y(), table_z + 0.04}};
    path.scale = {0.01, 0.02, 0.03};  // shaft and head diameters, head length
    path.color = st->failed ? Eigen::Vector4f(0.9f, 0.1f, 0.1f, 1.0f)
                            : Eigen::Vector4f(0.1f, 0.1f, 0.1f, 1.0f);
  } else {
    path.action = Marker::kDelete;
  }
  out.markers.push_back(path);
  Marker text = marker("status", 0, Marker::kText);
  text.position = {-0.78, -0.1, table_z + 0.25};
  text.scale = {0.03, 0.03, 0.03};
  text.color = {0.1f, 0.1f, 0.1f, 1.0f};
  text.text = std::string(policy_name(r.policy)) + ", episode " + std::to_string(r.episode);
  if (st) {
    text.text += ", step " + std::to_string(st->step) + ": " + st->action;
    if (!st->tool.empty() && st->tool != "hand") text.text += " " + st->tool;
    if (st->failed) text.text += " (failed)";
  }
  out.markers.push_back(text);
  return out;
}

}  // namespace affordflow::sim
