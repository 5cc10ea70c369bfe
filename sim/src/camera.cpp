// Depth rendering with Embree 3. Rays are cast only inside the image rectangle where the tool and
// hand can project (the rest sees only the table plane, intersected analytically), so a 640x480
// frame costs a few milliseconds on one core.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {

namespace {

constexpr double kCameraPi = 3.14159265358979323846;

struct Device {
  RTCDevice device;
  Device() : device(rtcNewDevice("threads=1")) {
    if (!device) throw std::runtime_error("Embree: cannot create a device");
  }
  ~Device() { rtcReleaseDevice(device); }
};

RTCDevice device() {
  thread_local Device d;
  return d.device;
}

void add_mesh(RTCScene scene, const std::vector<Eigen::Vector3f>& v,
              const std::vector<Eigen::Vector3i>& t, unsigned id) {
  RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size()));
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = v[i][k];
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), t.size()));
  for (size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(t[i][k]);
  rtcCommitGeometry(g);
  rtcAttachGeometryByID(scene, g, id);
  rtcReleaseGeometry(g);
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kCameraPi / 180.0, axis).toRotationMatrix();
}

}  // namespace

const std::vector<Eigen::Vector2d>& exploration_views() {
  static const std::vector<Eigen::Vector2d> v = {{0, 0}, {-40, -20}, {30, -20}, {0, -20}, {0, 30}};
  return v;
}

Eigen::Isometry3d camera_pose(const CameraConfig& cfg) {
  return camera_looking_at(cfg.eye, cfg.hand + Eigen::Vector3d(0, 0, -cfg.look_below_hand));
}

Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d y = (-up + up.dot(z) * z).normalized();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = y.cross(z);
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

Eigen::Isometry3d exploration_hand_pose(const CameraConfig& cfg, int k) {
  if (k < 0 || k >= static_cast<int>(exploration_views().size()))
    throw std::invalid_argument("view " + std::to_string(k) + " does not exist (0.." +
                                std::to_string(exploration_views().size() - 1) + ")");
  // Base: hand Z towards the camera (the effector plane X-Y faces it), handle (-Y) down.
  const Eigen::Vector3d z = (cfg.eye - cfg.hand).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d y = (up - up.dot(z) * z).normalized();
  Eigen::Matrix3d base;
  base.col(0) = y.cross(z);
  base.col(1) = y;
  base.col(2) = z;
  const Eigen::Vector2d w = exploration_views()[k];
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = base * rot(Eigen::Vector3d::UnitY(), w.x()) * rot(Eigen::Vector3d::UnitX(), w.y());
  t.translation() = cfg.hand;
  return t;
}

Image depth_to_mm16(const Image& d) {
  Image out(d.width, d.height, PixelFormat::kDepth16Mm);
  out.frame = d.frame;
  for (int y = 0; y < d.height; ++y) {
    const float* src = d.row<float>(y);
    uint16_t* dst = out.row<uint16_t>(y);
    for (int x = 0; x < d.width; ++x) {
      float m = src[x];
      dst[x] = (std::isfinite(m) && m > 0)
                   ? static_cast<uint16_t>(std::min(65535.0f, std::round(m * 1000.0f)))
                   : 0;
    }
  }
  return out;
}

View render_view(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                 const CameraConfig& cfg) {
  View view;
  render_view_into(tool, g, k, seed, cfg, view);
  return view;
}

namespace {
/// Resizes an image, reusing its buffer (no clearing: the renderer writes every pixel).
void shape(Image& im, int w, int h, PixelFormat f) {
  im.width = w;
  im.height = h;
  im.format = f;
  im.frame = "camera";
  im.data.resize(static_cast<size_t>(w) * h * bytes_per_pixel(f));
}

/// A mesh of the scene in camera coordinates; its label is its Embree geometry id.
struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices;
  const std::vector<Eigen::Vector3i>* triangles = nullptr;
  unsigned label = 0;
};

/// Renders the table plane and `meshes` (camera coordinates) through `in` (the full image or a
/// crop of it) into `view`, with the noise model drawn from `seed`.
void render_scene(const std::vector<SceneMesh>& meshes, const Eigen::Isometry3d& T_cam_robot,
                  const CameraIntrinsics& in, uint64_t seed, const CameraConfig& cfg, View& view) {
  RTCScene scene = rtcNewScene(device());
  for (const auto& m : meshes) add_mesh(scene, m.vertices, *m.triangles, m.label);
  rtcCommitScene(scene);

  view.intrinsics = in;
  const int W = in.width, H = in.height;
  shape(view.depth, W, H, PixelFormat::kDepth32F);
  shape(view.label, W, H, PixelFormat::kLabel16);
  shape(view.color, W, H, PixelFormat::kRgb8);
  thread_local std::vector<float> shade;
  shade.resize(static_cast<size_t>(W) * H);

  // Region where the meshes can appear: their vertices' projection, padded.
  int u0 = W, v0 = H, u1 = -1, v1 = -1;
  for (const auto& m : meshes) {
    for (const auto& p : m.vertices) {
      if (p.z() <= 1e-3f) {
        u0 = v0 = 0;
        u1 = W - 1;
        v1 = H - 1;
        continue;
      }
      const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
      u0 = std::min(u0, static_cast<int>(std::floor(u)) - 2);
      v0 = std::min(v0, static_cast<int>(std::floor(v)) - 2);
      u1 = std::max(u1, static_cast<int>(std::ceil(u)) + 2);
      v1 = std::max(v1, static_cast<int>(std::ceil(v)) + 2);
    }
  }
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, W - 1);
  v1 = std::min(v1, H - 1);

  // Table plane z = table_z in R, in camera coordinates: n . p = d.
  const WorldConfig world;
  const Eigen::Vector3d n_table = T_cam_robot.linear() * Eigen::Vector3d::UnitZ();
  const double d_table = n_table.dot(T_cam_robot * Eigen::Vector3d(0, 0, world.table_z));
  const Eigen::Vector3d light = Eigen::Vector3d(-0.3, -0.6, -0.75).normalized();  // camera frame

  // Pass 1: the table plane everywhere (analytic).
  std::vector<double> ray_x(W), ray_y(H);
  for (int u = 0; u < W; ++u) ray_x[u] = (u - in.cx) / in.fx;
  for (int v = 0; v < H; ++v) ray_y[v] = (v - in.cy) / in.fy;
  for (int v = 0; v < H; ++v) {
    float* depth = view.depth.row<float>(v);
    uint16_t* label = view.label.row<uint16_t>(v);
    for (int u = 0; u < W; ++u) {
      const double denom = n_table.x() * ray_x[u] + n_table.y() * ray_y[v] + n_table.z();
      const double t = std::abs(denom) > 1e-9 ? d_table / denom : -1.0;
      const bool table = t > 0.01 && t < 10;
      depth[u] = table ? static_cast<float>(t) : 0.f;
      label[u] = table ? 3 : 0;
      shade[static_cast<size_t>(v) * W + u] = table ? 0.8f : 1.f;
    }
  }
  // Pass 2: packets of 8 rays (one row segment) inside the tool/hand rectangle.
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rh;
  for (int v = v0; v <= v1; ++v) {
    float* depth = view.depth.row<float>(v);
    uint16_t* label = view.label.row<uint16_t>(v);
    for (int ub = u0; ub <= u1; ub += 8) {
      for (int i = 0; i < 8; ++i) {
        const int u = ub + i;
        valid[i] = u <= u1 ? -1 : 0;
        rh.ray.org_x[i] = rh.ray.org_y[i] = rh.ray.org_z[i] = 0.f;
        rh.ray.dir_x[i] = static_cast<float>(ray_x[std::min(u, W - 1)]);
        rh.ray.dir_y[i] = static_cast<float>(ray_y[v]);
        rh.ray.dir_z[i] = 1.f;
        rh.ray.tnear[i] = 0.01f;
        rh.ray.tfar[i] = 10.f;
        rh.ray.mask[i] = 0xFFFFFFFFu;
        rh.ray.flags[i] = 0;
        rh.ray.time[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid, scene, &context, &rh);
      for (int i = 0; i < 8; ++i) {
        const int u = ub + i;
        if (!valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        const double t = rh.ray.tfar[i];              // the ray has z = 1, so t is the depth
        if (label[u] == 3 && depth[u] < t) continue;  // the table is in front
        const Eigen::Vector3d dir(ray_x[u], ray_y[v], 1.0);
        Eigen::Vector3d ng(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        ng.normalize();
        const double c = std::abs(ng.dot(dir)) / dir.norm();
        depth[u] = (c < cfg.grazing_cos && cfg.noise) ? 0.f : static_cast<float>(t);
        label[u] = static_cast<uint16_t>(rh.hit.geomID[i]);
        shade[static_cast<size_t>(v) * W + u] =
            static_cast<float>(0.25 + 0.75 * std::abs(ng.dot(light)));
      }
    }
  }
  rtcReleaseScene(scene);

  if (cfg.noise) {
    // Per-pixel counter-based noise (a hash of seed and pixel): independent of evaluation order.
    const double fb = in.fx * cfg.baseline_m;
    thread_local std::vector<uint8_t> clean_bytes;
    clean_bytes = view.depth.data;
    const auto* clean = reinterpret_cast<const float*>(clean_bytes.data());
    auto mix = [](uint64_t z) {
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      return z ^ (z >> 31);
    };
    const uint64_t key = mix(seed + 0x9e3779b97f4a7c15ull);
    const auto fbf = static_cast<float>(fb);
    const auto sigma = static_cast<float>(cfg.disparity_sigma_px);
    const auto step = static_cast<float>(cfg.disparity_step_px);
    const float inv_step = 1.0f / step;
    for (int v = 0; v < H; ++v) {
      float* depth = view.depth.row<float>(v);
      for (int u = 0; u < W; ++u) {
        const float z = depth[u];
        if (z <= 0) continue;
        const uint64_t h = mix(key ^ (static_cast<uint64_t>(v) * W + u));
        const uint64_t h2 = mix(h);
        const double drop = static_cast<double>(h2 >> 40) * 0x1.0p-24;
        const double edge_draw = static_cast<double>((h2 >> 16) & 0xFFFFFF) * 0x1.0p-24;
        // Approximately normal: the centred sum of four 16-bit uniforms, scaled to unit variance.
        const double e = (static_cast<double>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) +
                                              ((h >> 32) & 0xFFFF) + (h >> 48)) /
                              65536.0 -
                          2.0) *
                         1.7320508075688772;
        const size_t i = static_cast<size_t>(v) * W + u;
        const bool at_edge = (u > 0 && std::abs(clean[i - 1] - z) > 0.01f) ||
                             (u + 1 < W && std::abs(clean[i + 1] - z) > 0.01f) ||
                             (v > 0 && std::abs(clean[i - W] - z) > 0.01f) ||
                             (v + 1 < H && std::abs(clean[i + W] - z) > 0.01f);
        if (drop < cfg.dropout || (at_edge && edge_draw < cfg.edge_dropout)) {
          depth[u] = 0;
          continue;
        }
        float disparity = fbf / z + sigma * static_cast<float>(e);
        disparity = std::nearbyint(disparity * inv_step) * step;
        depth[u] = disparity > 0 ? fbf / disparity : 0.f;
      }
    }
  }

  // Colours: tool by family hue, hand skin, table grey; shaded.
  if (!cfg.color) {
    shape(view.color, 0, 0, PixelFormat::kRgb8);
    return;
  }
  for (int v = 0; v < H; ++v) {
    const uint16_t* label = view.label.row<uint16_t>(v);
    uint8_t* rgb = view.color.row<uint8_t>(v);
    for (int u = 0; u < W; ++u) {
      static const uint8_t palette[5][3] = {
          {20, 20, 28}, {200, 120, 40}, {225, 185, 160}, {150, 150, 150}, {60, 110, 200}};
      const float s = shade[static_cast<size_t>(v) * W + u];
      const auto& colour = palette[std::min<int>(label[u], 4)];  // every object's label >= 4
      for (int c = 0; c < 3; ++c) rgb[3 * u + c] = static_cast<uint8_t>(colour[c] * s);
    }
  }
}

}  // namespace

void render_view_into(const ToolModel& tool, const Grasp& g, int k, uint64_t seed,
                      const CameraConfig& cfg, View& view) {
  view.T_robot_hand = exploration_hand_pose(cfg, k);
  if (!cfg.wrist_offset.isIdentity(0.0))
    view.T_robot_hand.linear() = view.T_robot_hand.linear() * cfg.wrist_offset;
  view.T_robot_camera = camera_pose(cfg);
  const Eigen::Isometry3d T_cam_robot = view.T_robot_camera.inverse();
  const Eigen::Isometry3d T_cam_tool = T_cam_robot * view.T_robot_hand * grasp_transform(g);
  const Eigen::Isometry3d T_cam_hand = T_cam_robot * view.T_robot_hand;

  // Scene in camera coordinates: tool (label 1), hand (label 2).
  std::vector<SceneMesh> meshes(2);
  for (const auto& v : tool.mesh.vertices)
    meshes[0].vertices.push_back((T_cam_tool * v).cast<float>());
  if (meshes[0].vertices.empty()) throw std::invalid_argument(tool.name + ": no render geometry");
  meshes[0].triangles = &tool.mesh.triangles;
  meshes[0].label = 1;
  TriangleMesh hand;
  Box palm;
  palm.center = Eigen::Vector3d(0, 0.035, 0);  // the palm sits above the handle base
  palm.half = Eigen::Vector3d(0.03, 0.035, 0.02);
  hand.append_box(palm);
  for (const auto& v : hand.vertices) meshes[1].vertices.push_back((T_cam_hand * v).cast<float>());
  meshes[1].triangles = &hand.triangles;
  meshes[1].label = 2;
  render_scene(meshes, T_cam_robot, cfg.intrinsics, seed, cfg, view);
}

bool render_object_view(const Box& object, uint64_t seed, const CameraConfig& cfg, View& view,
                        int margin_px) {
  view.T_robot_camera = camera_looking_at(cfg.eye, cfg.table_gaze);
  view.T_robot_hand = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_cam_robot = view.T_robot_camera.inverse();
  TriangleMesh mesh;
  mesh.append_box(object);
  std::vector<SceneMesh> meshes(1);
  for (const auto& v : mesh.vertices) meshes[0].vertices.push_back((T_cam_robot * v).cast<float>());
  meshes[0].triangles = &mesh.triangles;
  meshes[0].label = 4;
  // The window of the full image around the object's projection: the pixels outside it see
  // only the table, so rendering the window gives the same measurement for a fraction of the
  // cost. An object whose projection leaves the image is not seen whole.
  const CameraIntrinsics& full = cfg.intrinsics;
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (const auto& p : meshes[0].vertices) {
    if (p.z() <= 0.05f) return false;
    const double u = full.fx * p.x() / p.z() + full.cx, v = full.fy * p.y() / p.z() + full.cy;
    u0 = std::min(u0, u);
    v0 = std::min(v0, v);
    u1 = std::max(u1, u);
    v1 = std::max(v1, v);
  }
  if (u0 < 0 || v0 < 0 || u1 > full.width - 1 || v1 > full.height - 1) return false;
  const int cu0 = std::max(0, static_cast<int>(std::floor(u0)) - margin_px);
  const int cv0 = std::max(0, static_cast<int>(std::floor(v0)) - margin_px);
  const int cu1 = std::min(full.width - 1, static_cast<int>(std::ceil(u1)) + margin_px);
  const int cv1 = std::min(full.height - 1, static_cast<int>(std::ceil(v1)) + margin_px);
  CameraIntrinsics crop = full;
  crop.width = cu1 - cu0 + 1;
  crop.height = cv1 - cv0 + 1;
  crop.cx = full.cx - cu0;
  crop.cy = full.cy - cv0;
  render_scene(meshes, T_cam_robot, crop, seed, cfg, view);
  return true;
}

View render_table_view(const std::vector<TriangleMesh>& objects, const TriangleMesh& body,
                       const Eigen::Vector3d& gaze, uint64_t seed, const CameraConfig& cfg) {
  if (objects.size() > 60000)
    throw std::invalid_argument("render_table_view: more than 60000 objects");
  View view;
  view.T_robot_camera = camera_looking_at(cfg.eye, gaze);
  view.T_robot_hand = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_cam_robot = view.T_robot_camera.inverse();
  std::vector<SceneMesh> meshes;
  auto add = [&](const TriangleMesh& m, unsigned label) {
    if (m.triangles.empty()) return;
    SceneMesh sm;
    for (const auto& v : m.vertices) sm.vertices.push_back((T_cam_robot * v).cast<float>());
    sm.triangles = &m.triangles;
    sm.label = label;
    meshes.push_back(std::move(sm));
  };
  add(body, 2);
  for (size_t i = 0; i < objects.size(); ++i) add(objects[i], table_object_label(i));
  render_scene(meshes, T_cam_robot, cfg.intrinsics, seed, cfg, view);
  return view;
}

namespace {

/// The view's depth points more than `min_height` above the table plane, in R.
std::vector<Eigen::Vector3d> points_above_table(const View& view, double table_z,
                                                double min_height) {
  const CameraIntrinsics& in = view.intrinsics;
  if (view.depth.format != PixelFormat::kDepth32F || view.depth.width != in.width ||
      view.depth.height != in.height)
    throw std::invalid_argument(
        "locate_object: the view's depth is not a float depth image of "
        "its intrinsics' size");
  std::vector<Eigen::Vector3d> above;
  for (int v = 0; v < in.height; ++v) {
    const float* depth = view.depth.row<float>(v);
    for (int u = 0; u < in.width; ++u) {
      const double z = depth[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = view.T_robot_camera * Eigen::Vector3d((u - in.cx) / in.fx * z,
                                                                      (v - in.cy) / in.fy * z, z);
      if (p.z() > table_z + min_height) above.push_back(p);
    }
  }
  return above;
}

/// The centroid of the points' top layer (within 6 mm of their 95th height percentile).
ObjectSighting top_layer(const std::vector<Eigen::Vector3d>& above) {
  ObjectSighting s;
  s.points = static_cast<int>(above.size());
  if (above.size() < 20) return s;
  // The top face: points within a few millimetres of the highest (its 95th percentile, robust
  // to outliers); the side faces the camera sees would pull a centroid of every point towards
  // the camera.
  std::vector<double> zs;
  zs.reserve(above.size());
  for (const auto& p : above) zs.push_back(p.z());
  const size_t k = (zs.size() * 95) / 100;
  std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(k), zs.end());
  const double top = zs[k];
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& p : above)
    if (p.z() >= top - 0.006) {
      sum += p.head<2>();
      ++n;
    }
  if (n < 10) return s;
  s.seen = true;
  s.xy = sum / n;
  s.top_z = top;
  return s;
}

}  // namespace

ObjectSighting locate_object(const View& view, double table_z, double min_height) {
  return top_layer(points_above_table(view, table_z, min_height));
}

ObjectSighting locate_box(const View& view, double table_z, const Eigen::Vector3d& half) {
  std::vector<Eigen::Vector3d> pts = points_above_table(view, table_z, 0.01);
  ObjectSighting s = top_layer(pts);
  if (!s.seen) return s;
  // At most 400 of the points for the fit (a fixed stride: deterministic).
  if (pts.size() > 400) {
    std::vector<Eigen::Vector3d> kept;
    const double stride = static_cast<double>(pts.size()) / 400.0;
    for (int i = 0; i < 400; ++i) kept.push_back(pts[static_cast<size_t>(i * stride)]);
    pts.swap(kept);
  }
  const double cz = table_z + half.z();
  // Huber cost of the points' signed distances to the surface of a box at (x, y, yaw).
  auto cost = [&](const Eigen::Vector3d& q) {
    const double c = std::cos(q.z()), sn = std::sin(q.z());
    double sum = 0;
    for (const auto& p : pts) {
      const double dx = p.x() - q.x(), dy = p.y() - q.y();
      const Eigen::Vector3d l(c * dx + sn * dy, -sn * dx + c * dy, p.z() - cz);
      const Eigen::Vector3d o = l.cwiseAbs() - half;
      const double d = o.maxCoeff() > 0 ? o.cwiseMax(0.0).norm() : o.maxCoeff();
      const double a = std::abs(d), k = 0.003;
      sum += a < k ? 0.5 * d * d : k * (a - 0.5 * k);
    }
    return sum;
  };
  // Coordinate descent with shrinking steps from two yaws (a cube's yaw repeats every 90 deg):
  // a few hundred cost evaluations, well-behaved on the piecewise-smooth cost.
  Eigen::Vector3d best(s.xy.x(), s.xy.y(), 0);
  double best_cost = 1e300;
  for (double yaw0 : {0.0, 3.14159265358979323846 / 4}) {
    Eigen::Vector3d q(s.xy.x(), s.xy.y(), yaw0);
    double f = cost(q);
    Eigen::Vector3d step(0.004, 0.004, 0.2);
    for (int round = 0; round < 40 && step.x() > 5e-5; ++round) {
      bool moved = false;
      for (int k = 0; k < 3; ++k)
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d t = q;
          t[k] += sign * step[k];
          const double ft = cost(t);
          if (ft < f) {
            f = ft;
            q = t;
            moved = true;
            break;
          }
        }
      if (!moved) step *= 0.5;
    }
    if (f < best_cost) {
      best_cost = f;
      best = q;
    }
  }
  // The fit pins an axis only where a side face across it is seen; along an axis with none
  // (the camera nearly in that face's plane), the top face can slide by the few millimetres its
  // edges leave free. There the centroid of the top face's own points (nearer the fitted top
  // than any side), a uniform sample of it, gives the centre instead.
  const double c = std::cos(best.z()), sn = std::sin(best.z());
  auto local = [&](const Eigen::Vector3d& p) {
    const double dx = p.x() - best.x(), dy = p.y() - best.y();
    return Eigen::Vector3d(c * dx + sn * dy, -sn * dx + c * dy, p.z() - cz);
  };
  const Eigen::Vector3d eye = local(view.T_robot_camera.translation());
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d l = local(p);
    const Eigen::Vector3d gap = half - l.cwiseAbs();
    if (l.z() > 0 && gap.z() < gap.x() && gap.z() < gap.y()) {
      sum += l.head<2>();
      ++n;
    }
  }
  Eigen::Vector2d off = Eigen::Vector2d::Zero();
  for (int k = 0; k < 2 && n >= 10; ++k)
    if ((std::abs(eye[k]) - half[k]) / eye.norm() < 0.15) off[k] = sum[k] / n;
  const Eigen::Vector2d centre =
      best.head<2>() + Eigen::Vector2d(c * off.x() - sn * off.y(), sn * off.x() + c * off.y());
  s.xy = centre;
  s.yaw_deg = std::remainder(best.z() * 180.0 / 3.14159265358979323846, 90.0);
  return s;
}

ObjectSighting observe_object(const Box& object, double table_z, uint64_t seed,
                              const CameraConfig& cfg) {
  thread_local View view;
  if (!render_object_view(object, seed, cfg, view)) return {};
  return locate_box(view, table_z, object.half);
}

}  // namespace affordflow::sim
