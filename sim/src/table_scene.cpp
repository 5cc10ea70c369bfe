#include "affordflow/sim/table_scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "affordflow/sim/world.h"

namespace affordflow::sim {

const char* zone_name(Zone z) {
  switch (z) {
    case Zone::kTake:
      return "take";
    case Zone::kPush:
      return "push";
    case Zone::kToolRight:
      return "tool_right";
    case Zone::kToolLeft:
      return "tool_left";
    case Zone::kOutOfRange:
      break;
  }
  return "out_of_range";
}

Zone TableZones::zone_of(const Eigen::Vector2d& xy) const {
  if (!xy.allFinite() || xy.x() < x_min || xy.x() > x_max || xy.y() < y_min || xy.y() > y_max)
    return Zone::kOutOfRange;
  const bool near = xy.x() > x_split, left = xy.y() < y_split;
  if (near) return left ? Zone::kTake : Zone::kPush;
  return left ? Zone::kToolLeft : Zone::kToolRight;
}

double TableObject::footprint_radius() const {
  return shape == "cylinder" ? 0.5 * size.x() : 0.5 * size.head<2>().norm();
}

Eigen::Matrix3d TableObject::rotation() const {
  return Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
         tilt;
}

Eigen::Vector3d TableObject::centre(double table_z) const {
  return {xy.x(), xy.y(), std::isnan(centre_z) ? table_z + 0.5 * size.z() : centre_z};
}

TriangleMesh TableObject::mesh(double table_z) const {
  TriangleMesh m;
  if (!std::isnan(centre_z) || !tilt.isIdentity(0.0)) {
    // Moved by an action: built at the origin, then placed as the physics left it.
    TableObject at_origin = *this;
    at_origin.xy.setZero();
    at_origin.yaw_deg = 0;
    at_origin.tilt.setIdentity();
    at_origin.centre_z = std::numeric_limits<double>::quiet_NaN();
    m = at_origin.mesh(-0.5 * size.z());
    const Eigen::Matrix3d r = rotation();
    const Eigen::Vector3d c = centre(table_z);
    for (auto& v : m.vertices) v = r * v + c;
    return m;
  }
  if (shape == "cylinder") {
    m.append_cylinder(Eigen::Vector3d(xy.x(), xy.y(), table_z), 0.5 * size.x(), size.z());
    return m;
  }
  if (shape != "box" && shape != "cube")
    throw std::invalid_argument("table object: unknown shape '" + shape + "'");
  Box b;
  b.half = 0.5 * size;
  b.center = Eigen::Vector3d(xy.x(), xy.y(), table_z + 0.5 * size.z());
  b.rotation =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.append_box(b);
  return m;
}

std::vector<TableObject> random_table_scene(uint64_t seed, const TableSceneOptions& o) {
  if (o.min_objects < 0 || o.max_objects < o.min_objects || o.max_objects > 100)
    throw std::invalid_argument("table scene: needs 0 <= min_objects <= max_objects <= 100");
  if (!(o.place_min.array() < o.place_max.array()).all())
    throw std::invalid_argument("table scene: place_min must be below place_max");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = o.min_objects +
                static_cast<int>(rng() % static_cast<uint64_t>(o.max_objects - o.min_objects + 1));
  std::vector<TableObject> out;
  // A crowded table may not hold n apart: give up on the rest after many tries.
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 2000; ++tries) {
    TableObject t;
    const uint64_t kind = rng() % 3;
    if (kind == 0) {
      t.shape = "cube";
      t.size = Eigen::Vector3d::Constant(0.05 + 0.01 * u(rng));
    } else if (kind == 1) {
      t.shape = "box";
      // One draw per statement (a call's argument order is unspecified; the scenes were made
      // with z, y, x).
      const double rz = u(rng);
      const double ry = u(rng);
      const double rx = u(rng);
      t.size = Eigen::Vector3d(0.04 + 0.04 * rx, 0.04 + 0.04 * ry, 0.03 + 0.05 * rz);
    } else {
      t.shape = "cylinder";
      const double d = 0.04 + 0.03 * u(rng);
      t.size = Eigen::Vector3d(d, d, 0.03 + 0.05 * u(rng));
    }
    t.yaw_deg = t.shape == "cylinder" ? 0.0 : 180.0 * u(rng);
    const double ry = u(rng);  // y before x, as the scenes were made
    const double rx = u(rng);
    t.xy = o.place_min + (o.place_max - o.place_min).cwiseProduct(Eigen::Vector2d(rx, ry));
    bool clear = true;
    for (const auto& p : out)
      clear &= (p.xy - t.xy).norm() > p.footprint_radius() + t.footprint_radius() + o.clearance;
    if (clear) out.push_back(t);
  }
  return out;
}

const std::vector<Eigen::Vector3d>& table_gazes() {
  const double z = WorldConfig{}.table_z;
  static const std::vector<Eigen::Vector3d> g = {
      {-0.42, -0.18, z}, {-0.42, 0.0, z}, {-0.42, 0.18, z}};
  return g;
}

}  // namespace affordflow::sim
