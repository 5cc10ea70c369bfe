// ODE world and actions. The tool is one kinematic body (infinite mass, driven by setting its
// velocity every step so contacts see the true relative motion) carrying the tool's boxes; the
// cube is a dynamic box; the table a static box. dWorldQuickStep reorders constraints with ODE's
// one global random generator, so each simulation keeps its own generator state and steps under
// a process-wide lock (restoring its state first): results are bit-identical whatever thread
// runs them and whatever runs beside them. Each world also gets its own threading
// implementation (ODE's default one is shared and not thread-safe). Contact penetration is
// corrected at a bounded speed, and the hand stops descending as soon as the tool touches the cube
// (a guarded move): a rigid tool can never press the cube into the table, the cause of the
// "jumping" objects the thesis reports.
#include <ode/ode.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr unsigned kToolBits = 1, kTableBits = 2, kCubeBits = 4;
constexpr int kMaxContactsPerPair = 4;

/// Guards ODE's global random generator around each quick step. The critical section is a few
/// microseconds, so a spin lock (yielding after a while) beats a mutex's sleeps and wake-ups.
class StepLock {
 public:
  void lock() {
    for (int spins = 0; flag_.test_and_set(std::memory_order_acquire); ++spins)
      if (spins > 64) std::this_thread::yield();
  }
  void unlock() { flag_.clear(std::memory_order_release); }

 private:
  std::atomic_flag flag_ = ATOMIC_FLAG_INIT;
};

StepLock& ode_step_lock() {
  static StepLock l;
  return l;
}

void ensure_ode() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

struct Phase {
  Eigen::Vector3d delta;  // hand displacement over the phase
  double duration;
  bool guarded;  // stop as soon as the tool touches the cube
};

/// One dynamic object of a world: an upright box or Z-aligned cylinder (size: sides or
/// diameter, diameter, height) at `centre` turned by `rotation`.
struct BodySpec {
  std::string shape = "box";
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double mass = 0.1;
};

BodySpec cube_body(const WorldConfig& cfg, const Eigen::Vector2d& xy) {
  BodySpec b;
  b.size = Eigen::Vector3d::Constant(cfg.cube_size);
  b.centre = {xy.x(), xy.y(), cfg.table_z + cfg.cube_size / 2};
  b.mass = cfg.cube_mass;
  return b;
}

class Simulation {
 public:
  /// `bodies` are the dynamic objects (created in order, so a one-cube world is the same world
  /// as before multi-object scenes existed); `target` is the one the action is about.
  Simulation(const WorldConfig& cfg, const ToolModel* tool, const Eigen::Matrix3d& tool_rotation,
             const Eigen::Vector3d& hand_start, const std::vector<BodySpec>& bodies,
             size_t target = 0)
      : cfg_(cfg) {
    ensure_ode();
    world_ = dWorldCreate();
    dWorldSetGravity(world_, 0, 0, -9.81);
    dWorldSetERP(world_, 0.2);
    dWorldSetCFM(world_, 1e-6);
    dWorldSetContactMaxCorrectingVel(world_, 0.1);
    dWorldSetContactSurfaceLayer(world_, 0.0005);
    dWorldSetAutoDisableFlag(world_, 0);
    dWorldSetAngularDamping(world_, 0.002);
    dWorldSetQuickStepNumIterations(world_, 40);
    threading_ = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                         threading_);
    space_ = dSimpleSpaceCreate(nullptr);
    contacts_ = dJointGroupCreate(0);

    table_ = dCreateBox(space_, 1.6, 1.6, 0.1);
    dGeomSetPosition(table_, -0.4, 0.0, cfg.table_z - 0.05);
    dGeomSetCategoryBits(table_, kTableBits);
    dGeomSetCollideBits(table_, kCubeBits);

    for (const BodySpec& spec : bodies) add_body(spec);
    cube_ = bodies_.at(target);

    if (tool) {
      tool_ = dBodyCreate(world_);
      dBodySetKinematic(tool_);
      dBodySetPosition(tool_, hand_start.x(), hand_start.y(), hand_start.z());
      dMatrix3 r;
      to_ode(tool_rotation, r);
      dBodySetRotation(tool_, r);
      add_tool_geometry(*tool);
    }
  }

  Simulation(const WorldConfig& cfg, const ToolModel* tool, const Eigen::Matrix3d& tool_rotation,
             const Eigen::Vector3d& hand_start, const Eigen::Vector2d& cube_xy)
      : Simulation(cfg, tool, tool_rotation, hand_start, {cube_body(cfg, cube_xy)}) {}

  ~Simulation() {
    if (mesh_data_) dGeomTriMeshDataDestroy(mesh_data_);
    dJointGroupDestroy(contacts_);
    dSpaceDestroy(space_);
    dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
    dWorldDestroy(world_);
    dThreadingFreeImplementation(threading_);
  }

  Eigen::Vector3d cube_position() const {
    const dReal* p = dBodyGetPosition(cube_);
    return {p[0], p[1], p[2]};
  }
  double cube_yaw() const {
    const dReal* r = dBodyGetRotation(cube_);  // row-major 3x4
    return std::atan2(r[4], r[0]);
  }
  double cube_speed() const {
    const dReal* v = dBodyGetLinearVel(cube_);
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  size_t bodies() const { return bodies_.size(); }
  Eigen::Vector3d body_position(size_t i) const {
    const dReal* p = dBodyGetPosition(bodies_[i]);
    return {p[0], p[1], p[2]};
  }
  Eigen::Matrix3d body_rotation(size_t i) const {
    const dReal* r = dBodyGetRotation(bodies_[i]);
    Eigen::Matrix3d m;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m(a, b) = r[a * 4 + b];
    return m;
  }
  /// Every object at rest (slower than the thresholds).
  bool calm() const {
    for (dBodyID b : bodies_) {
      const dReal* v = dBodyGetLinearVel(b);
      const dReal* w = dBodyGetAngularVel(b);
      if (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) >= 0.002 ||
          std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) >= 0.02)
        return false;
    }
    return true;
  }
  Eigen::Vector3d hand_position() const {
    const dReal* p = dBodyGetPosition(tool_);
    return {p[0], p[1], p[2]};
  }

  /// One step; the kinematic hand moves towards `hand_target` within the step.
  void step(const Eigen::Vector3d* hand_target, ActionResult& r) {
    if (tool_) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (hand_target) v = (*hand_target - hand_position()) / cfg_.dt;
      dBodySetLinearVel(tool_, v.x(), v.y(), v.z());
      dBodySetAngularVel(tool_, 0, 0, 0);
    }
    tool_contacts_ = 0;
    if (mesh_data_) {
      // Debian's ODE is built without concurrent trimesh collision (its trimesh-trimesh and
      // trimesh-box colliders share state): two simulations colliding meshes at once crashed
      // in fetchMeshTriangle, so tools from mesh files collide under the step lock too.
      std::lock_guard lock(ode_step_lock());
      dSpaceCollide(space_, this, &Simulation::near_callback);
    } else {
      dSpaceCollide(space_, this, &Simulation::near_callback);
    }
    {
      std::lock_guard lock(ode_step_lock());
      dRandSetSeed(rand_state_);
      dWorldQuickStep(world_, cfg_.dt);
      rand_state_ = dRandGetSeed();
    }
    dJointGroupEmpty(contacts_);
    r.steps++;
    r.sim_time_s += cfg_.dt;
    if (tool_contacts_ > 0) r.touched = true;
    r.min_object_z = std::min(r.min_object_z, cube_position().z());
    r.max_object_speed = std::max(r.max_object_speed, cube_speed());
  }

  int tool_contacts() const { return tool_contacts_; }

 private:
  static void to_ode(const Eigen::Matrix3d& m, dMatrix3 r) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r[i * 4 + j] = m(i, j);
      r[i * 4 + 3] = 0;
    }
  }

  void add_body(const BodySpec& spec) {
    dBodyID body = dBodyCreate(world_);
    dMass m;
    dGeomID g;
    if (spec.shape == "cylinder") {
      const double radius = 0.5 * spec.size.x();
      dMassSetCylinderTotal(&m, spec.mass, 3, radius, spec.size.z());
      g = dCreateCylinder(space_, radius, spec.size.z());  // ODE's cylinders lie along local Z
    } else {
      dMassSetBoxTotal(&m, spec.mass, spec.size.x(), spec.size.y(), spec.size.z());
      g = dCreateBox(space_, spec.size.x(), spec.size.y(), spec.size.z());
    }
    dBodySetMass(body, &m);
    dBodySetPosition(body, spec.centre.x(), spec.centre.y(), spec.centre.z());
    if (!spec.rotation.isIdentity(0.0)) {
      dMatrix3 r;
      to_ode(spec.rotation, r);
      dBodySetRotation(body, r);
    }
    dGeomSetBody(g, body);
    dGeomSetCategoryBits(g, kCubeBits);
    dGeomSetCollideBits(g, kToolBits | kTableBits | kCubeBits);
    bodies_.push_back(body);
  }

  void add_tool_geometry(const ToolModel& tool) {
    auto setup = [&](dGeomID g) {
      dGeomSetBody(g, tool_);
      dGeomSetCategoryBits(g, kToolBits);
      dGeomSetCollideBits(g, kCubeBits);
    };
    if (tool.collide_with_mesh) {
      vertices_.clear();
      indices_.clear();
      for (const auto& v : tool.mesh.vertices)
        vertices_.insert(vertices_.end(), {v.x(), v.y(), v.z()});
      for (const auto& t : tool.mesh.triangles) indices_.insert(indices_.end(), {t[0], t[1], t[2]});
      mesh_data_ = dGeomTriMeshDataCreate();
      dGeomTriMeshDataBuildDouble(mesh_data_, vertices_.data(), 3 * sizeof(double),
                                  static_cast<int>(tool.mesh.vertices.size()), indices_.data(),
                                  static_cast<int>(indices_.size()), 3 * sizeof(int));
      dGeomID g = dCreateTriMesh(space_, mesh_data_, nullptr, nullptr, nullptr);
      setup(g);
      return;
    }
    for (const Box& b : tool.boxes) {
      dGeomID g = dCreateBox(space_, 2 * b.half.x(), 2 * b.half.y(), 2 * b.half.z());
      setup(g);
      dGeomSetOffsetPosition(g, b.center.x(), b.center.y(), b.center.z());
      dMatrix3 r;
      to_ode(b.rotation, r);
      dGeomSetOffsetRotation(g, r);
    }
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    auto* self = static_cast<Simulation*>(data);
    const unsigned ca = dGeomGetCategoryBits(a), cb = dGeomGetCategoryBits(b);
    if (!((ca & dGeomGetCollideBits(b)) || (cb & dGeomGetCollideBits(a)))) return;
    const bool with_tool = ((ca | cb) & kToolBits) != 0;
    dContact c[kMaxContactsPerPair];
    int n = dCollide(a, b, kMaxContactsPerPair, &c[0].geom, sizeof(dContact));
    for (int i = 0; i < n; ++i) {
      c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      c[i].surface.mu = with_tool ? self->cfg_.friction_tool : self->cfg_.friction_table;
      c[i].surface.soft_erp = 0.5;
      c[i].surface.soft_cfm = 1e-5;
      dJointID j = dJointCreateContact(self->world_, self->contacts_, &c[i]);
      dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
    }
    if (with_tool) self->tool_contacts_ += n;
  }

  const WorldConfig& cfg_;
  dWorldID world_;
  dSpaceID space_;
  dJointGroupID contacts_;
  dGeomID table_;
  std::vector<dBodyID> bodies_;
  dBodyID cube_ = nullptr, tool_ = nullptr;
  dTriMeshDataID mesh_data_ = nullptr;
  std::vector<double> vertices_;
  std::vector<int> indices_;
  int tool_contacts_ = 0;
  dThreadingImplementationID threading_ = nullptr;
  unsigned long rand_state_ = 1;  // this simulation's share of ODE's random generator
};

struct ToolPlacement {
  Eigen::Matrix3d rotation;  // tool geometry (canonical frame) in R
  Eigen::Vector3d tip;       // aimed tooltip offset from the hand, in R (the true one by default)
  double lowest;             // lowest geometry point relative to the hand, z in R
  double lowest_near_tip;    // lowest surface point within kAimRadius (planar) of the tooltip
};

// The part of the tool that meets the object is what lies under the aimed tooltip: within this
// planar distance of it (a hook whose tip turns up, a blade whose tooltip is on its top edge).
constexpr double kAimRadius = 0.03;

ToolPlacement place(const ToolModel& tool, const Grasp& g, const WorldConfig& cfg) {
  const Eigen::Matrix3d r_hand = hand_orientation_for_actions();
  // The hand has no arm to limit it: for an action the wrist turns back by the grasp's tilt, so
  // the handle points down at the table as at tilt 0 and the tool meets the object the same
  // way. The tilt changes where the tool is in the hand frame (what the robot sees and learns
  // from), not the effect: an action with a tilted grasp gives the untilted one's result.
  Grasp untilted = g;
  untilted.tilt_deg = 0.0;
  const Eigen::Isometry3d t_hand_tool = grasp_transform(untilted);
  ToolPlacement p;
  p.rotation = r_hand * t_hand_tool.linear();
  p.tip = r_hand * (t_hand_tool * tool.tooltip);
  if (cfg.aim_tooltip_hand) {
    // The belief is in the hand frame of the tilted grasp; the wrist undoes the tilt.
    const Eigen::Matrix3d untilt =
        Eigen::AngleAxisd(-g.tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.tip = r_hand * (untilt * *cfg.aim_tooltip_hand);
  }
  p.lowest = 1e9;
  auto consider = [&](const Eigen::Vector3d& q) {
    p.lowest = std::min(p.lowest, (r_hand * (t_hand_tool * q)).z());
  };
  if (!tool.boxes.empty() && !tool.collide_with_mesh) {
    for (const auto& b : tool.boxes)
      for (const auto& c : b.corners()) consider(c);
  } else {
    for (const auto& v : tool.mesh.vertices) consider(v);
  }
  p.lowest_near_tip = p.tip.z();
  for (const auto& q : tool.cloud.points) {
    const Eigen::Vector3d w = r_hand * (t_hand_tool * q.cast<double>());
    if ((w - p.tip).head<2>().norm() <= kAimRadius)
      p.lowest_near_tip = std::min(p.lowest_near_tip, w.z());
  }
  return p;
}

/// "" when the hand can go from `hand_low` along `motion`, else why not.
std::string reach_problem(const Eigen::Vector3d& hand_low, const Eigen::Vector3d& motion,
                          const WorldConfig& cfg) {
  for (const Eigen::Vector3d& h : {hand_low, Eigen::Vector3d(hand_low + motion)}) {
    if (h.head<2>().norm() > cfg.reach || h.x() > -0.05)
      return "out of reach: the hand would go to (" + std::to_string(h.x()).substr(0, 6) + ", " +
             std::to_string(h.y()).substr(0, 6) + ") m";
  }
  return "";
}

/// The height a body spans: its vertical extent as it lies.
double vertical_extent(const BodySpec& b) {
  const Eigen::Vector3d up = b.rotation.row(2).transpose().cwiseAbs();  // body axes' |z|
  if (b.shape == "cylinder")
    return up.z() * b.size.z() + std::sqrt(std::max(0.0, 1.0 - up.z() * up.z())) * b.size.x();
  return up.dot(b.size);
}

/// Runs: hand starts `lift` above the lowered start pose, descends (guarded), follows `path`,
/// lifts, then waits for every object to settle. `tip_start` is where the tooltip goes down;
/// `bodies[target]` is the object the action is about (the result's object); `after`, when
/// given, receives every body as it rests afterwards (unchanged when infeasible).
ActionResult act(const ToolModel& tool, const Grasp& g, const Eigen::Vector2d& tip_start,
                 const Eigen::Vector3d& motion, double motion_s,
                 const std::vector<BodySpec>& bodies, size_t target, const WorldConfig& cfg,
                 std::vector<BodySpec>* after = nullptr) {
  ActionResult r;
  if (after) *after = bodies;
  const ToolPlacement pl = place(tool, g, cfg);
  const double hand_z_low = cfg.table_z + cfg.clearance - pl.lowest;
  const Eigen::Vector3d hand_low(tip_start.x() - pl.tip.x(), tip_start.y() - pl.tip.y(),
                                 hand_z_low);
  // Lowered until its lowest point rests just above the table, the tool meets the object with
  // what lies under the tooltip; when all of that stays above most of the object's height, the
  // action would pass over it.
  const double reach_height = hand_z_low + pl.lowest_near_tip - cfg.table_z;
  r.object_start = bodies.at(target).centre;
  r.object_end = r.object_start;
  r.min_object_z = r.object_start.z();
  if (reach_height > 0.8 * vertical_extent(bodies[target])) {
    r.feasible = false;
    r.reason = "with this grasp the tool under the tooltip stays " +
               std::to_string(reach_height * 100).substr(0, 4) +
               " cm above the table (another part of the tool is lowest): it cannot reach the "
               "object";
    return r;
  }
  if (std::string why = reach_problem(hand_low, motion, cfg); !why.empty()) {
    r.feasible = false;
    r.reason = why;
    return r;
  }
  const Eigen::Vector3d up(0, 0, cfg.lift);
  Simulation sim(cfg, &tool, pl.rotation, hand_low + up, bodies, target);
  const std::vector<Phase> phases = {{-up, 0.4, true}, {motion, motion_s, false}, {up, 0.3, false}};
  // The hand is compliant upwards: when the tool presses an object into the table (its centre
  // sinks below where it rested while touched), the hand yields by that much, as an
  // impedance-controlled arm would, instead of squeezing the object through the table.
  auto sink = [&] {
    double s = -1e9;
    for (size_t i = 0; i < bodies.size(); ++i)
      s = std::max(s, bodies[i].centre.z() - sim.body_position(i).z());
    return s;
  };
  double yield_z = 0;
  for (const Phase& ph : phases) {
    const Eigen::Vector3d from = sim.hand_position();
    const double yield_at_start = yield_z;
    const int n = std::max(1, static_cast<int>(std::lround(ph.duration / cfg.dt)));
    for (int i = 1; i <= n; ++i) {
      Eigen::Vector3d target_pos = from + ph.delta * min_jerk(static_cast<double>(i) / n);
      target_pos.z() += yield_z - yield_at_start;
      sim.step(&target_pos, r);
      const double s = sink();
      if (sim.tool_contacts() > 0 && s > 0.0003) yield_z += s;
      if (ph.guarded && sim.tool_contacts() > 0) break;
    }
  }
  // Settle: the hand holds still until every object rests (or 1.5 s).
  int calm = 0;
  const Eigen::Vector3d hold = sim.hand_position();
  for (int i = 0; i < static_cast<int>(1.5 / cfg.dt) && calm < 25; ++i) {
    sim.step(&hold, r);
    calm = sim.calm() ? calm + 1 : 0;
  }
  r.object_end = sim.cube_position();
  r.dx_m = r.object_end.x() - r.object_start.x();
  r.dy_m = r.object_end.y() - r.object_start.y();
  r.effect_m = std::hypot(r.dx_m, r.dy_m);
  r.direction_deg = std::atan2(r.dy_m, r.dx_m) * 180.0 / kPi;
  double yaw = sim.cube_yaw() * 180.0 / kPi;
  r.rotation_deg = std::remainder(yaw, 360.0);
  if (after) {
    for (size_t i = 0; i < bodies.size(); ++i) {
      (*after)[i].centre = sim.body_position(i);
      (*after)[i].rotation = sim.body_rotation(i);
    }
  }
  return r;
}

ActionResult act(const ToolModel& tool, const Grasp& g, const Eigen::Vector2d& tip_start,
                 const Eigen::Vector3d& motion, double motion_s, const Eigen::Vector2d& cube_xy,
                 const WorldConfig& cfg) {
  return act(tool, g, tip_start, motion, motion_s, {cube_body(cfg, cube_xy)}, 0, cfg);
}

Eigen::Vector2d planar(double theta_deg) {
  const double t = theta_deg * kPi / 180.0;
  return {-std::sin(t), std::cos(t)};  // 0 -> +Y, 90 -> -X, 180 -> -Y, 270 -> +X
}

}  // namespace

Eigen::Matrix3d hand_orientation_for_actions() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(1, 0, 0);   // hand X -> robot +X
  r.col(1) = Eigen::Vector3d(0, 0, 1);   // hand Y -> robot +Z
  r.col(2) = Eigen::Vector3d(0, -1, 0);  // hand Z -> robot -Y
  return r;
}

uint64_t derive_seed(uint64_t base, const std::string& key) {
  uint64_t h = 1469598103934665603ull;
  for (char c : key) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  uint64_t z = base + 0x9e3779b97f4a7c15ull * (h | 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Eigen::Vector2d object_start_for_seed(const WorldConfig& cfg, uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Uniform in [-1, 1) from 53 random bits: the same on every standard library.
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  const double jx = u(), jy = u();
  return cfg.object_mean + cfg.object_jitter * Eigen::Vector2d(jx, jy);
}

Eigen::Vector3d actuation_noise_for_seed(const WorldConfig& cfg, uint64_t seed) {
  if (cfg.placement_noise <= 0.0 && cfg.direction_noise_deg <= 0.0) return Eigen::Vector3d::Zero();
  std::mt19937_64 rng(derive_seed(seed, "actuation"));
  // Standard normals by Box-Muller from 53-bit uniforms: the same on every standard library.
  auto u = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  auto normal_pair = [&] {
    const double r = std::sqrt(-2.0 * std::log(u()));
    const double a = 2.0 * M_PI * u();
    return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  };
  const Eigen::Vector2d p = normal_pair();
  const Eigen::Vector2d q = normal_pair();
  return {cfg.placement_noise * p.x(), cfg.placement_noise * p.y(),
          cfg.direction_noise_deg * q.x()};
}

namespace {
/// A planar motion of `length` in direction `d` rotated by `noise_deg`.
Eigen::Vector3d noisy_motion(const Eigen::Vector2d& d, double length, double noise_deg) {
  const double a = noise_deg * M_PI / 180.0;
  const Eigen::Vector2d r(std::cos(a) * d.x() - std::sin(a) * d.y(),
                          std::sin(a) * d.x() + std::cos(a) * d.y());
  return {r.x() * length, r.y() * length, 0.0};
}
}  // namespace

ActionResult drag(const ToolModel& tool, const Grasp& g, double theta_deg, uint64_t seed,
                  const WorldConfig& cfg, double length_m) {
  const Eigen::Vector2d cube = object_start_for_seed(cfg, seed);
  const Eigen::Vector3d noise = actuation_noise_for_seed(cfg, seed);
  const Eigen::Vector2d d = planar(theta_deg);
  const Eigen::Vector2d tip = cube - d * (cfg.cube_size / 2 + 0.02) + noise.head<2>();
  return act(tool, g, tip, noisy_motion(d, length_m, noise.z()), 8.0 * length_m, cube, cfg);
}

ActionResult pull(const ToolModel& tool, const Grasp& g, double alpha_cm, uint64_t seed,
                  const WorldConfig& cfg) {
  const Eigen::Vector2d cube = object_start_for_seed(cfg, seed);
  const Eigen::Vector3d noise = actuation_noise_for_seed(cfg, seed);
  const Eigen::Vector2d tip =
      Eigen::Vector2d(cube.x() - (cfg.cube_size / 2 + 0.03), cube.y() + alpha_cm / 100.0) +
      noise.head<2>();
  return act(tool, g, tip, noisy_motion({1.0, 0.0}, 0.20, noise.z()), 1.6, cube, cfg);
}

ActionResult push(const ToolModel& tool, const Grasp& g, double alpha_cm, uint64_t seed,
                  const WorldConfig& cfg, double length_m) {
  const Eigen::Vector2d cube = object_start_for_seed(cfg, seed);
  const Eigen::Vector3d noise = actuation_noise_for_seed(cfg, seed);
  const Eigen::Vector2d tip =
      Eigen::Vector2d(cube.x() + (cfg.cube_size / 2 + 0.02), cube.y() + alpha_cm / 100.0) +
      noise.head<2>();
  return act(tool, g, tip, noisy_motion({-1.0, 0.0}, length_m, noise.z()), 8.0 * length_m, cube,
             cfg);
}

ActionResult slide(const ToolModel& tool, const Grasp& g, int side, uint64_t seed,
                   const WorldConfig& cfg, double length_m) {
  return drag(tool, g, side >= 0 ? 0.0 : 180.0, seed, cfg, length_m);
}

ActionResult idle(double seconds, uint64_t seed, const WorldConfig& cfg) {
  ActionResult r;
  const Eigen::Vector2d cube = object_start_for_seed(cfg, seed);
  Simulation sim(cfg, nullptr, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), cube);
  r.object_start = sim.cube_position();
  r.min_object_z = r.object_start.z();
  const int n = static_cast<int>(std::lround(seconds / cfg.dt));
  for (int i = 0; i < n; ++i) sim.step(nullptr, r);
  r.object_end = sim.cube_position();
  r.dx_m = r.object_end.x() - r.object_start.x();
  r.dy_m = r.object_end.y() - r.object_start.y();
  r.effect_m = (r.object_end - r.object_start).norm();
  return r;
}

namespace {

BodySpec body_of(const TableObject& o, double table_z) {
  BodySpec b;
  b.shape = o.shape == "cylinder" ? "cylinder" : "box";
  b.size = o.size;
  b.centre = o.centre(table_z);
  b.rotation = o.rotation();
  const double volume =
      o.shape == "cylinder" ? kPi * 0.25 * o.size.x() * o.size.x() * o.size.z() : o.size.prod();
  b.mass = kObjectDensity * volume;
  return b;
}

}  // namespace

TableActionResult drag_on_table(const ToolModel& tool, const Grasp& g,
                                const std::vector<TableObject>& objects, size_t target,
                                const Eigen::Vector2d& tip_start, double theta_deg, double length_m,
                                uint64_t seed, const WorldConfig& cfg) {
  if (target >= objects.size())
    throw std::invalid_argument("drag_on_table: target " + std::to_string(target) + " of " +
                                std::to_string(objects.size()) + " objects");
  if (!tip_start.allFinite() || !std::isfinite(theta_deg) || !(length_m > 0 && length_m < 1))
    throw std::invalid_argument(
        "drag_on_table: non-finite start or direction, or a length "
        "outside (0, 1) m");
  std::vector<BodySpec> bodies;
  for (const TableObject& o : objects) bodies.push_back(body_of(o, cfg.table_z));
  const Eigen::Vector3d noise = actuation_noise_for_seed(cfg, seed);
  const Eigen::Vector2d d = planar(theta_deg);
  TableActionResult out;
  std::vector<BodySpec> after;
  out.target = act(tool, g, tip_start + noise.head<2>(), noisy_motion(d, length_m, noise.z()),
                   8.0 * length_m, bodies, target, cfg, &after);
  out.after = objects;
  for (size_t i = 0; i < objects.size(); ++i) {
    const Eigen::Matrix3d& r = after[i].rotation;
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    TableObject& o = out.after[i];
    o.xy = after[i].centre.head<2>();
    o.yaw_deg = yaw * 180.0 / kPi;
    o.tilt = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
    o.centre_z = after[i].centre.z();
  }
  return out;
}

std::string drag_reach_problem(const Grasp& g, const Eigen::Vector3d& tooltip_hand,
                               const Eigen::Vector2d& tip_start, double theta_deg, double length_m,
                               const WorldConfig& cfg) {
  const Eigen::Matrix3d untilt =
      Eigen::AngleAxisd(-g.tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d tip = hand_orientation_for_actions() * (untilt * tooltip_hand);
  const Eigen::Vector3d hand_low(tip_start.x() - tip.x(), tip_start.y() - tip.y(), 0.0);
  const Eigen::Vector2d d = planar(theta_deg);
  return reach_problem(hand_low, Eigen::Vector3d(d.x(), d.y(), 0.0) * length_m, cfg);
}

void append_table_object(const TableObject& o, std::vector<double>& out) {
  out.push_back(o.shape == "cube" ? 0 : o.shape == "box" ? 1 : 2);
  out.insert(out.end(), {o.size.x(), o.size.y(), o.size.z(), o.xy.x(), o.xy.y(), o.yaw_deg});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.push_back(o.tilt(r, c));
  out.push_back(o.centre_z);
}

TableObject table_object_from(const double* v) {
  TableObject o;
  if (v[0] != 0 && v[0] != 1 && v[0] != 2)
    throw std::invalid_argument(
        "table object: shape code must be 0 (cube), 1 (box) or 2 (cylinder)");
  o.shape = v[0] == 0 ? "cube" : v[0] == 1 ? "box" : "cylinder";
  o.size = {v[1], v[2], v[3]};
  o.xy = {v[4], v[5]};
  o.yaw_deg = v[6];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) o.tilt(r, c) = v[7 + 3 * r + c];
  o.centre_z = v[16];
  if (!(o.size.array() > 0).all() || !(o.size.array() < 1).all())
    throw std::invalid_argument("table object: sizes must be within (0, 1) m");
  if (!o.xy.allFinite() || o.xy.cwiseAbs().maxCoeff() > 10 || !std::isfinite(o.yaw_deg) ||
      !o.tilt.allFinite() || o.tilt.cwiseAbs().maxCoeff() > 1.0 + 1e-9 ||
      (!std::isnan(o.centre_z) && (!std::isfinite(o.centre_z) || std::abs(o.centre_z) > 10)))
    throw std::invalid_argument("table object: non-finite or implausible pose");
  return o;
}

const ToolModel& hand_pusher() {
  static const ToolModel hand = [] {
    ToolModel t;
    t.name = "hand";
    t.family = "hand";
    t.source = "procedural";
    // The open hand held upright as a paddle: 8 cm along the robot's X, 6 cm tall, 2 cm thick
    // in the direction it pushes (canonical frame: the handle axis is -Y, the hand's fingers).
    Box palm;
    palm.center = Eigen::Vector3d(0.0, -0.05, 0.0);
    palm.half = Eigen::Vector3d(0.04, 0.03, 0.01);
    t.boxes = {palm};
    t.mesh.append_box(palm);
    t.tooltip = Eigen::Vector3d(0.0, -0.08, 0.0);
    resample_cloud(t, 400, 1);
    return t;
  }();
  return hand;
}

}  // namespace affordflow::sim
