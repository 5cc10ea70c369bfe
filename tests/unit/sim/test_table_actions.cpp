// Actions on a table scene with several objects: every object is simulated (a drag can push a
// neighbour), the one-object case is the experiment's drag, and the robot's kinematic reach
// check agrees with what the simulator refuses.
#include <gtest/gtest.h>

#include <cmath>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/table_actions.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {
namespace {

TableObject object(const std::string& shape, double x, double y, double side = 0.05,
                   double height = 0.05) {
  TableObject o;
  o.shape = shape;
  o.xy = {x, y};
  o.size = {side, side, height};
  return o;
}

Eigen::Vector2d behind(const Eigen::Vector2d& xy, double theta_deg, double by) {
  const double t = theta_deg * M_PI / 180.0;
  return xy - by * Eigen::Vector2d(-std::sin(t), std::cos(t));
}

TEST(TableActions, OneCubeIsTheExperimentsDrag) {
  // The experiment's drag and a one-object table drag of the same cube from the same start: the
  // same physics (the cube's mass differs by the density's rounding only).
  const ToolModel rake = make_tool("rake", 2);
  const WorldConfig cfg;
  for (double theta : {270.0, 180.0}) {
    const uint64_t seed = 5;
    const ActionResult a = drag(rake, {0, 0}, theta, seed, cfg);
    const Eigen::Vector2d start = object_start_for_seed(cfg, seed);
    const TableActionResult b =
        drag_on_table(rake, {0, 0}, {object("cube", start.x(), start.y())}, 0,
                      behind(start, theta, cfg.cube_size / 2 + 0.02), theta, 0.15, seed, cfg);
    ASSERT_TRUE(b.target.feasible) << b.target.reason;
    EXPECT_NEAR(b.target.effect_m, a.effect_m, 1e-4) << theta;
    EXPECT_NEAR(b.after[0].xy.x(), a.object_end.x(), 1e-4);
    EXPECT_NEAR(b.after[0].xy.y(), a.object_end.y(), 1e-4);
  }
}

TEST(TableActions, ADragPushesTheNeighbourInItsWay) {
  // A hoe drags a cube towards the robot into a cylinder standing 7 cm nearer: both move.
  const ToolModel hoe = make_tool("hoe", 0);
  const std::vector<TableObject> scene = {object("cube", -0.50, 0.10),
                                          object("cylinder", -0.43, 0.10, 0.05, 0.06),
                                          object("box", -0.50, -0.20)};
  const TableActionResult r =
      drag_on_table(hoe, {0, 0}, scene, 0, behind(scene[0].xy, 270, 0.045), 270, 0.15, 3);
  ASSERT_TRUE(r.target.feasible) << r.target.reason;
  ASSERT_EQ(r.after.size(), 3u);
  EXPECT_GT(r.after[0].xy.x() - scene[0].xy.x(), 0.08) << "the dragged cube comes closer";
  EXPECT_GT(r.after[1].xy.x() - scene[1].xy.x(), 0.03) << "the cylinder in its way is pushed";
  EXPECT_LT((r.after[2].xy - scene[2].xy).norm(), 0.002) << "the far box is left alone";
  for (const TableObject& o : r.after) {
    EXPECT_GT(o.centre(WorldConfig{}.table_z).z(), WorldConfig{}.table_z) << "above the table";
    EXPECT_TRUE(o.xy.allFinite());
  }
}

TEST(TableActions, TheHandPushesAnObjectLeft) {
  const std::vector<TableObject> scene = {object("box", -0.30, 0.15, 0.06, 0.07)};
  const TableActionResult r =
      drag_on_table(hand_pusher(), {}, scene, 0, behind(scene[0].xy, 180, 0.05), 180, 0.18, 1);
  ASSERT_TRUE(r.target.feasible) << r.target.reason;
  EXPECT_LT(r.after[0].xy.y(), 0.05) << "pushed past the split into the take zone";
  EXPECT_NEAR(r.after[0].xy.x(), scene[0].xy.x(), 0.03);
}

TEST(TableActions, TheSameInputsGiveTheSameBytes) {
  const ToolModel hook = make_tool("hook", 4);
  const std::vector<TableObject> scene = {object("cube", -0.50, 0.0),
                                          object("cylinder", -0.45, -0.02, 0.06, 0.05)};
  const auto a =
      drag_on_table(hook, {90, 0}, scene, 0, behind(scene[0].xy, 225, 0.05), 225, 0.15, 9);
  const auto b =
      drag_on_table(hook, {90, 0}, scene, 0, behind(scene[0].xy, 225, 0.05), 225, 0.15, 9);
  for (size_t i = 0; i < scene.size(); ++i) {
    EXPECT_EQ(a.after[i].xy, b.after[i].xy);
    EXPECT_EQ(a.after[i].tilt, b.after[i].tilt);
  }
}

TEST(TableActions, TheReachCheckAgreesWithTheSimulator) {
  const ToolModel rake = make_tool("rake", 0);
  const WorldConfig cfg;
  int refused = 0;
  for (double x : {-0.70, -0.60, -0.45}) {
    for (double theta : {90.0, 270.0}) {
      const Eigen::Vector2d start = behind({x, 0.1}, theta, 0.045);
      const std::string why =
          drag_reach_problem({0, 0}, tooltip_in_hand(rake, {0, 0}), start, theta, 0.15, cfg);
      WorldConfig quiet = cfg;
      quiet.placement_noise = 0;
      quiet.direction_noise_deg = 0;
      const auto r =
          drag_on_table(rake, {0, 0}, {object("cube", x, 0.1)}, 0, start, theta, 0.15, 1, quiet);
      EXPECT_EQ(why.empty(), r.target.feasible) << x << " " << theta << ": " << why;
      if (!why.empty()) {
        ++refused;
        EXPECT_EQ(r.target.reason, why);
        EXPECT_EQ(r.after[0].xy, Eigen::Vector2d(x, 0.1)) << "nothing moves";
      }
    }
  }
  EXPECT_GT(refused, 0) << "some start beyond the reach";
}

TEST(TableActions, BadArgumentsAreRefused) {
  const ToolModel rake = make_tool("rake", 0);
  const std::vector<TableObject> scene = {object("cube", -0.5, 0.1)};
  EXPECT_THROW(drag_on_table(rake, {}, scene, 1, {-0.55, 0.1}, 270, 0.15, 1),
               std::invalid_argument);
  EXPECT_THROW(drag_on_table(rake, {}, scene, 0, {NAN, 0.1}, 270, 0.15, 1), std::invalid_argument);
  EXPECT_THROW(drag_on_table(rake, {}, scene, 0, {-0.55, 0.1}, 270, 0.0, 1), std::invalid_argument);
}

TEST(TableActions, AKnockedOverObjectIsDrawnWhereItLies) {
  // A tilted box's mesh is the upright one turned about its centre.
  TableObject o = object("box", -0.4, 0.1, 0.04, 0.08);
  o.tilt = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  o.centre_z = -0.155 + 0.02;
  EXPECT_FALSE(o.upright());
  const TriangleMesh m = o.mesh(-0.155);
  double lo = 1e9, hi = -1e9;
  for (const auto& v : m.vertices) {
    lo = std::min(lo, v.z());
    hi = std::max(hi, v.z());
  }
  EXPECT_NEAR(lo, -0.155, 1e-9);
  EXPECT_NEAR(hi, -0.115, 1e-9) << "lying, it is 4 cm tall";
}

}  // namespace
}  // namespace affordflow::sim
