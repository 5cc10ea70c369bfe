// Procedural tool generator. Every tool is a handle (a square bar along -Y from the origin)
// plus an effector built from boxes at its far end; the parameters of variant i come from a
// Kronecker sequence so the 10 variants of a family spread evenly over the documented ranges,
// which for the experiments' five families are the spreads of the thesis's own tools.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>

#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) {
  return d * kPi / 180.0;
}

/// Fractional part of 0.5 + i * alpha_k (alpha_k = sqrt of the k-th prime): in [0, 1).
double spread(int i, int k) {
  static const double primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29};
  double a = std::sqrt(primes[k % 10]);
  double v = 0.5 + i * a;
  return v - std::floor(v);
}
double lerp(double lo, double hi, double t) {
  return lo + (hi - lo) * t;
}

Box box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double rot_z_deg = 0,
        const Eigen::Vector3d& pivot = Eigen::Vector3d::Zero()) {
  Box b;
  Eigen::Matrix3d r =
      Eigen::AngleAxisd(deg(rot_z_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.rotation = r;
  b.center = pivot + r * (center - pivot);
  b.half = half;
  return b;
}

struct Builder {
  ToolModel t;
  double L = 0.26, r = 0.008;

  void handle(double length, double half_width) {
    L = length;
    r = half_width;
    t.shape["handle_length_m"] = L;
    t.shape["handle_half_width_m"] = r;
    t.boxes.push_back(box({0, -L / 2, 0}, {r, L / 2, r}));
  }
};

void sample_cloud(ToolModel& t, uint64_t seed, int points = 0) {
  double area = 0;
  for (const auto& b : t.boxes) area += b.area();
  const int n =
      points > 0 ? points : std::clamp(static_cast<int>(std::lround(area * 90000.0)), 1500, 5000);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pick(0.0, area);
  t.cloud = PointCloud{};
  t.cloud.frame = "tool";
  int guard = 0;
  while (static_cast<int>(t.cloud.points.size()) < n && guard++ < n * 50) {
    double a = pick(rng);
    size_t bi = 0;
    for (; bi + 1 < t.boxes.size(); ++bi) {
      if (a < t.boxes[bi].area()) break;
      a -= t.boxes[bi].area();
    }
    const Box& b = t.boxes[bi];
    // Choose a face by area: faces +-x (area y*z), +-y (x*z), +-z (x*y).
    const double ax = b.half.y() * b.half.z(), ay = b.half.x() * b.half.z(),
                 az = b.half.x() * b.half.y();
    double f = std::uniform_real_distribution<double>(0, 2 * (ax + ay + az))(rng);
    int axis = f < 2 * ax ? 0 : (f < 2 * (ax + ay) ? 1 : 2);
    double sign = u(rng) < 0 ? -1.0 : 1.0;
    // One draw per statement: the order of a call's arguments is unspecified, and clang and GCC
    // differ (the same seed gave another cloud). z, y, x is the order the library's clouds
    // were made in.
    const double rz = u(rng);
    const double ry = u(rng);
    const double rx = u(rng);
    Eigen::Vector3d local(rx * b.half.x(), ry * b.half.y(), rz * b.half.z());
    local[axis] = sign * b.half[axis];
    Eigen::Vector3d normal_local = Eigen::Vector3d::Zero();
    normal_local[axis] = sign;
    Eigen::Vector3d p = b.center + b.rotation * local;
    bool inside_other = false;
    for (size_t k = 0; k < t.boxes.size() && !inside_other; ++k)
      if (k != bi && t.boxes[k].contains(p, -0.0005)) inside_other = true;
    if (inside_other) continue;
    t.cloud.points.push_back(p.cast<float>());
    t.cloud.normals.push_back((b.rotation * normal_local).cast<float>());
  }
}

ToolModel finish(Builder& bld, const std::string& family, int index, Eigen::Vector3d tip) {
  ToolModel& t = bld.t;
  t.family = family;
  t.name = family + std::to_string(index);
  t.source = "procedural";
  t.tooltip = tip;
  for (const auto& b : t.boxes) t.mesh.append_box(b);
  uint64_t seed = 1469598103934665603ull;
  for (char c : t.name) seed = (seed ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  sample_cloud(t, seed);
  return t;
}

}  // namespace

std::array<Eigen::Vector3d, 8> Box::corners() const {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    c[i] = center + rotation * s.cwiseProduct(half);
  }
  return c;
}

bool Box::contains(const Eigen::Vector3d& p, double margin) const {
  Eigen::Vector3d local = rotation.transpose() * (p - center);
  return (local.cwiseAbs() - half).maxCoeff() <= margin;
}

void TriangleMesh::append_box(const Box& b) {
  const int base = static_cast<int>(vertices.size());
  for (const auto& c : b.corners()) vertices.push_back(c);
  // Corner i has bit 0 = +x, bit 1 = +y, bit 2 = +z. Faces wound counter-clockwise outside.
  static const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

void TriangleMesh::append_cylinder(const Eigen::Vector3d& base, double radius, double height,
                                   int segments) {
  if (segments < 3 || !(radius > 0) || !(height > 0))
    throw std::invalid_argument("append_cylinder: needs radius > 0, height > 0, segments >= 3");
  const int first = static_cast<int>(vertices.size());
  // Ring vertices: bottom i at first + 2i, top at first + 2i + 1; then the two disc centres.
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    const Eigen::Vector3d r(radius * std::cos(a), radius * std::sin(a), 0.0);
    vertices.push_back(base + r);
    vertices.push_back(base + r + Eigen::Vector3d(0, 0, height));
  }
  const int bottom = static_cast<int>(vertices.size());
  vertices.push_back(base);
  vertices.push_back(base + Eigen::Vector3d(0, 0, height));
  const int top = bottom + 1;
  for (int i = 0; i < segments; ++i) {
    const int b0 = first + 2 * i, t0 = b0 + 1;
    const int b1 = first + 2 * ((i + 1) % segments), t1 = b1 + 1;
    triangles.emplace_back(b0, b1, t1);
    triangles.emplace_back(b0, t1, t0);
    triangles.emplace_back(bottom, b1, b0);
    triangles.emplace_back(top, t0, t1);
  }
}

void TriangleMesh::append(const TriangleMesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

double TriangleMesh::area() const {
  double a = 0;
  for (const auto& t : triangles)
    a += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return a;
}

const std::vector<std::string>& experiment_families() {
  static const std::vector<std::string> f = {"rake", "hoe", "hook", "shovel", "stick"};
  return f;
}

const std::vector<std::string>& all_families() {
  static const std::vector<std::string> f = {"rake",  "hoe",      "hook", "shovel",
                                             "stick", "flat_top", "star"};
  return f;
}

/// A square bar of half width `w` from `a` to `b` (its local Y along b - a), for curved parts.
Box segment_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double w) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  const Eigen::Vector3d y = d / len;
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - y * y.x()).normalized();
  Box bx;
  bx.center = 0.5 * (a + b);
  bx.half = {w, len / 2 + 0.0005, w};  // overlapping a little, so the joints have no gaps
  bx.rotation.col(0) = x;
  bx.rotation.col(1) = y;
  bx.rotation.col(2) = x.cross(y);
  return bx;
}

ToolModel make_tool(const std::string& family, int index) {
  Builder b;
  auto s = [&](int k) { return spread(index, k); };
  const double thick = 0.005;  // flat_top's plate and star's arms
  // The five families of the experiments vary as much as the thesis's own tools do: their
  // ranges are the spreads measured on the thesis's models (docs/simulator.md#tools). Each has
  // a grip, a thicker bar where the hand holds it, over a thinner shaft, as the thesis's tools.
  double grip = 0;
  auto add_grip = [&](double shaft_half_width) {
    grip = lerp(0.06, 0.12, s(6));
    const double gw = std::max(0.010, shaft_half_width);
    b.t.shape["grip_length_m"] = grip;
    b.t.boxes.push_back(box({0, -grip / 2, 0}, {gw, grip / 2, gw}));
  };
  if (family == "stick") {
    const double L = lerp(0.227, 0.256, s(0)), r = lerp(0.0033, 0.0053, s(1));
    add_grip(r);
    b.L = L;
    b.r = r;
    b.t.shape["handle_length_m"] = L;
    b.t.shape["handle_half_width_m"] = r;
    // Some sticks are wavy (the thesis's has four of ten): a sine of 1 or 1.5 periods in a plane
    // through the handle axis, zero at both ends, its last lobe towards -X so the tip stays the
    // effector's end.
    double amp = lerp(-0.010, 0.011, s(2));
    if (amp < 0.002) amp = 0;
    b.t.shape["wave_amplitude_m"] = amp;
    if (amp > 0) {
      const double periods = 0.5 * std::round(2 * lerp(1.0, 1.5, s(3)));
      const double plane = deg(lerp(0.0, 90.0, s(4)));
      b.t.shape["wave_periods"] = periods;
      b.t.shape["wave_plane_deg"] = plane * 180.0 / kPi;
      const double y0 = -std::max(grip, 0.06);  // straight where the hand holds it
      b.t.boxes.push_back(box({0, y0 / 2, 0}, {r, -y0 / 2, r}));
      constexpr int n = 36;
      Eigen::Vector3d prev;
      for (int j = 0; j <= n; ++j) {
        const double t = static_cast<double>(j) / n;
        const double d = -amp * std::sin(2 * kPi * periods * (1 - t));
        const Eigen::Vector3d p(d * std::cos(plane), y0 + (-L - y0) * t, d * std::sin(plane));
        if (j > 0) b.t.boxes.push_back(segment_box(prev, p, r));
        prev = p;
      }
    } else {
      b.t.boxes.push_back(box({0, -L / 2, 0}, {r, L / 2, r}));
    }
    return finish(b, family, index, {0, -L, 0});
  }
  if (family == "hoe") {
    const double r = lerp(0.0064, 0.0107, s(1));
    add_grip(r);
    b.handle(0.232, r);  // the thesis's hoes are all of one length
    const double depth = lerp(0.072, 0.111, s(2)), width = lerp(0.016, 0.092, s(3));
    const double angle = lerp(-2.0, 5.0, s(4)), blade = lerp(0.003, 0.013, s(5));
    b.t.shape["blade_depth_m"] = depth;
    b.t.shape["blade_width_m"] = width;
    b.t.shape["blade_angle_deg"] = angle;
    b.t.shape["blade_bladeness_m"] = blade;
    const Eigen::Vector3d pivot(0, -b.L, 0);
    b.t.boxes.push_back(box({depth / 2 - b.r / 2, -b.L - blade / 2, 0},
                            {depth / 2 + b.r / 2, blade / 2, width / 2}, angle, pivot));
    Eigen::Vector3d tip = pivot + Eigen::AngleAxisd(deg(angle), Eigen::Vector3d::UnitZ()) *
                                      Eigen::Vector3d(depth, -blade / 2, 0);
    return finish(b, family, index, tip);
  }
  if (family == "rake") {
    const double r = lerp(0.0035, 0.0115, s(1));
    add_grip(r);
    // A web above the head on some (the thesis's has four of ten) moves the head down.
    double web = lerp(-0.06, 0.06, s(7));
    if (web < 0.015) web = 0;
    b.handle(lerp(0.205, 0.242, s(0)) + web, r);
    const double width = lerp(0.074, 0.166, s(2)), tine = lerp(0.030, 0.052, s(3));
    // A solid plate (three of the thesis's ten) or 5..8 tines; one in ten droops 25 degrees.
    const double t4 = s(4);
    const int tines = t4 < 0.3 ? 1 : 5 + static_cast<int>(std::floor((t4 - 0.3) / 0.7 * 4));
    const double droop = s(8) >= 0.88 ? 25.0 : 0.0;
    const double bar_depth = 0.016, bar_h = 0.010;
    b.t.shape["head_width_m"] = width;
    b.t.shape["tine_length_m"] = tine;
    b.t.shape["tines"] = tines;
    b.t.shape["web_length_m"] = web;
    b.t.shape["droop_deg"] = droop;
    b.t.boxes.push_back(
        box({bar_depth / 2 - b.r, -b.L - bar_h / 2, 0}, {bar_depth / 2, bar_h / 2, width / 2}));
    if (web > 0)
      b.t.boxes.push_back(box({0, -b.L + web / 2, 0}, {std::min(b.r, 0.003), web / 2, width / 4}));
    const double front = bar_depth - b.r;
    const Eigen::Vector3d pivot(front, -b.L - bar_h / 2, 0);
    if (tines == 1) {
      b.t.boxes.push_back(box({front + tine / 2, -b.L - bar_h / 2, 0}, {tine / 2, 0.003, width / 2},
                              -droop, pivot));
    } else {
      for (int k = 0; k < tines; ++k) {
        const double z = -width / 2 + 0.003 + k * (width - 0.006) / (tines - 1);
        b.t.boxes.push_back(
            box({front + tine / 2, -b.L - bar_h / 2, z}, {tine / 2, 0.003, 0.0025}, -droop, pivot));
      }
    }
    const Eigen::Vector3d tip = pivot + Eigen::AngleAxisd(deg(-droop), Eigen::Vector3d::UnitZ()) *
                                            Eigen::Vector3d(tine, 0, 0);
    return finish(b, family, index, tip);
  }
  if (family == "hook") {
    const double r = lerp(0.0040, 0.0097, s(1));
    add_grip(r);
    b.handle(lerp(0.192, 0.278, s(0)), r);
    const double reach = lerp(0.071, 0.121, s(2)), barb = lerp(0.032, 0.129, s(3));
    const double angle = lerp(-3.0, 9.0, s(4)), w = lerp(0.0045, 0.0140, s(5));
    // Some arms also stick out behind the handle (a T more than an L).
    double back = lerp(-0.060, 0.035, s(7));
    if (back < 0.005) back = 0;
    b.t.shape["arm_length_m"] = reach;
    b.t.shape["barb_length_m"] = barb;
    b.t.shape["arm_angle_deg"] = angle;
    b.t.shape["arm_half_width_m"] = w;
    b.t.shape["arm_back_m"] = back;
    const Eigen::Vector3d pivot(0, -b.L, 0);
    b.t.boxes.push_back(
        box({(reach - back) / 2, -b.L - w, 0}, {(reach + back) / 2, w, w}, angle, pivot));
    b.t.boxes.push_back(
        box({reach - w, -b.L - 2 * w + barb / 2, 0}, {w, barb / 2, w}, angle, pivot));
    Eigen::Vector3d tip = pivot + Eigen::AngleAxisd(deg(angle), Eigen::Vector3d::UnitZ()) *
                                      Eigen::Vector3d(reach, -2 * w, 0);
    return finish(b, family, index, tip);
  }
  if (family == "shovel") {
    const double r = lerp(0.0044, 0.0057, s(1));
    add_grip(r);
    b.handle(lerp(0.149, 0.249, s(0)), r);
    // The thesis's long handles carry long blades: both follow s(0).
    const double length = lerp(0.044, 0.132, s(0)), width = lerp(0.063, 0.114, s(3));
    const double lean = lerp(0.0, 6.0, s(4)), scoop = lerp(0.0, 0.018, s(5));
    b.t.shape["blade_length_m"] = length;
    b.t.shape["blade_width_m"] = width;
    b.t.shape["blade_lean_deg"] = lean;
    b.t.shape["blade_scoop_m"] = scoop;
    const Eigen::Vector3d pivot(0, -b.L, 0);
    // Leaning forward: the blade's lower edge moves towards +X (+Z turns -Y towards +X).
    const Eigen::Matrix3d lean_r =
        Eigen::AngleAxisd(deg(lean), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Vector3d tip;
    if (scoop > 0.0005) {
      // A scoop: a centre panel half the blade's width and two wings whose outer edges come
      // forward by `scoop` (towards +X), as six of the thesis's ten shovels.
      const double cw = width / 4, sw = width / 4, hl = std::hypot(scoop, sw) / 2;
      Box centre;
      centre.center = pivot + lean_r * Eigen::Vector3d(0, -length / 2, 0);
      centre.half = {0.002, length / 2, cw};
      centre.rotation = lean_r;
      b.t.boxes.push_back(centre);
      for (double sgn : {1.0, -1.0}) {
        const Eigen::Vector3d c(scoop / 2, -length / 2, sgn * (cw + sw / 2));
        const Eigen::Vector3d zd = Eigen::Vector3d(scoop, 0, sgn * sw) / (2 * hl);
        const Eigen::Vector3d yd = Eigen::Vector3d::UnitY();
        Box wing;
        wing.center = pivot + lean_r * c;
        wing.half = {0.002, length / 2, hl};
        Eigen::Matrix3d m;
        m.col(0) = yd.cross(zd);
        m.col(1) = yd;
        m.col(2) = zd;
        wing.rotation = lean_r * m;
        b.t.boxes.push_back(wing);
      }
      tip = pivot + lean_r * Eigen::Vector3d(0.002 + scoop, -length, 0);
    } else {
      b.t.boxes.push_back(
          box({0, -b.L - length / 2, 0}, {0.002, length / 2, width / 2}, lean, pivot));
      tip = pivot + lean_r * Eigen::Vector3d(0.002, -length, 0);
    }
    return finish(b, family, index, tip);
  }
  if (family == "flat_top") {
    b.handle(lerp(0.22, 0.30, s(0)), lerp(0.006, 0.010, s(1)));
    const double side = lerp(0.03, 0.05, s(2));
    b.t.shape["plate_half_side_m"] = side;
    b.t.boxes.push_back(box({0, -b.L - thick / 2, 0}, {side, thick / 2, side}));
    return finish(b, family, index, {side, -b.L - thick / 2, 0});
  }
  if (family == "star") {
    b.handle(lerp(0.22, 0.30, s(0)), lerp(0.006, 0.010, s(1)));
    const double arm = lerp(0.03, 0.05, s(2));
    const int arms = 4 + static_cast<int>(std::floor(s(3) * 3));  // 4..6
    b.t.shape["arm_length_m"] = arm;
    b.t.shape["arms"] = arms;
    for (int k = 0; k < arms; ++k) {
      double a = 360.0 * k / arms;
      Box bx;
      bx.rotation = Eigen::AngleAxisd(deg(a), Eigen::Vector3d::UnitY()).toRotationMatrix();
      bx.half = {arm / 2, thick / 2, 0.004};
      bx.center =
          bx.rotation * Eigen::Vector3d(arm / 2, 0, 0) + Eigen::Vector3d(0, -b.L - thick / 2, 0);
      b.t.boxes.push_back(bx);
    }
    return finish(b, family, index, {arm, -b.L - thick / 2, 0});
  }
  std::string known;
  for (const auto& f : all_families()) known += (known.empty() ? "" : ", ") + f;
  throw std::invalid_argument("unknown tool family '" + family + "' (known: " + known + ")");
}

void resample_cloud(ToolModel& tool, int points, uint64_t seed) {
  if (tool.boxes.empty())
    throw std::invalid_argument("resample_cloud: tool '" + tool.name + "' has no boxes");
  if (points < 1) throw std::invalid_argument("resample_cloud: points must be at least 1");
  sample_cloud(tool, seed, points);
}

std::vector<ToolModel> default_library() {
  std::vector<ToolModel> tools;
  for (const auto& f : experiment_families())
    for (int i = 0; i < 10; ++i) tools.push_back(make_tool(f, i));
  return tools;
}

ToolModel tool_by_name(const std::string& name) {
  size_t digits = name.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(name[digits - 1]))) --digits;
  std::string family = name.substr(0, digits);
  if (digits < name.size() && name.size() - digits <= 4) {
    for (const auto& f : all_families())
      if (f == family) return make_tool(family, std::stoi(name.substr(digits)));
  }
  throw std::invalid_argument("unknown tool '" + name +
                              "': built-in tools are FAMILYN, e.g. rake0..rake9, hoe0..hoe9, "
                              "hook0..9, shovel0..9, stick0..9, flat_top0.., star0.. (see "
                              "'affordflow sim tools')");
}

namespace {
std::mutex& tool_registry_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::shared_ptr<const ToolModel>>& tool_registry() {
  static std::map<std::string, std::shared_ptr<const ToolModel>> r;
  return r;
}
}  // namespace

void remember_tool(std::shared_ptr<const ToolModel> tool) {
  if (!tool) return;
  std::lock_guard<std::mutex> lock(tool_registry_mutex());
  tool_registry()[tool->name] = std::move(tool);
}

std::shared_ptr<const ToolModel> find_tool(const std::string& name) {
  {
    std::lock_guard<std::mutex> lock(tool_registry_mutex());
    auto it = tool_registry().find(name);
    if (it != tool_registry().end()) return it->second;
  }
  auto tool = std::make_shared<const ToolModel>(tool_by_name(name));  // throws when unknown
  std::lock_guard<std::mutex> lock(tool_registry_mutex());
  return tool_registry().emplace(name, std::move(tool)).first->second;
}

Eigen::Vector3d tooltip_by_rule(const PointCloud& canonical) {
  if (canonical.empty()) throw std::invalid_argument("tooltip_by_rule: empty cloud");
  float ymin = canonical.points[0].y(), ymax = ymin;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : canonical.points) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
    centroid += p.cast<double>();
  }
  centroid /= static_cast<double>(canonical.size());
  const float ymid = 0.5f * (ymin + ymax);
  const Eigen::Vector3f* best = nullptr;
  double best_score = -1e18;
  for (const auto& p : canonical.points) {
    if (p.y() > ymid) continue;
    const double score = 0.8 * (p.x() - centroid.x()) + 0.2 * p.cast<double>().norm();
    if (score > best_score) {
      best_score = score;
      best = &p;
    }
  }
  return {best->x(), best->y(), 0.0};
}

}  // namespace affordflow::sim
