// Grasp tilt, and the thesis's own tools held the way its simulator held them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "tool_loading.h"

namespace affordflow::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kThesisTools = "../shared/data/thesis-tools";

TEST(Grasp, TiltTurnsTheHandleAboutTheHandZTowardsX) {
  const ToolModel t = make_tool("hoe", 0);
  const Eigen::Vector3d handle_end(0, -0.2, 0);  // a point down the handle, canonical frame
  for (double tilt : {0.0, 45.0, 90.0}) {
    const Eigen::Vector3d p = grasp_transform({0, 0, tilt}) * handle_end;
    const double a = tilt * 3.14159265358979323846 / 180.0;
    EXPECT_NEAR(p.x(), 0.2 * std::sin(a), 1e-12) << tilt;
    EXPECT_NEAR(p.y(), -0.2 * std::cos(a), 1e-12) << tilt;
    EXPECT_NEAR(p.z(), 0.0, 1e-12) << tilt;
  }
  // phi first, then tilt: P = Rz(tilt) * R(-Y, phi).
  const Eigen::Isometry3d P = grasp_transform({90, 0, 30});
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(30 * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-90 * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  EXPECT_LT((P.linear() - expected).norm(), 1e-12);
  // The oriented model follows.
  const PointCloud o = oriented_cloud(t, {0, 0, 45});
  EXPECT_LT(
      (o.points[0].cast<double>() - grasp_transform({0, 0, 45}) * t.cloud.points[0].cast<double>())
          .norm(),
      1e-6);
}

// The wrist turns the tilt back for an action: the tool meets the object exactly as untilted.
TEST(Actions, ATiltedGraspDragsExactlyAsTheUntiltedOne) {
  const ToolModel t = make_tool("rake", 3);
  for (double theta : {0.0, 270.0}) {
    const ActionResult a = drag(t, {0, 0, 0}, theta, 5);
    const ActionResult b = drag(t, {0, 0, 45}, theta, 5);
    ASSERT_TRUE(a.feasible && b.feasible) << a.reason << b.reason;
    EXPECT_EQ(a.effect_m, b.effect_m) << theta;
    EXPECT_EQ(a.rotation_deg, b.rotation_deg) << theta;
  }
}

TEST(ThesisTools, MeshesHeldAsItsSimulatorHeldThemMatchItsCanonicalClouds) {
  if (!fs::is_directory(kThesisTools))
    GTEST_SKIP() << "the thesis's tool set is not at " << kThesisTools
                 << " (a fresh clone without ../shared); CI has it";
  const std::vector<ToolModel> tools = thesis_tool_set(kThesisTools.string(), true);
  ASSERT_EQ(tools.size(), 53u);
  EXPECT_EQ(tools[0].name, "hoe0");
  EXPECT_EQ(tools[10].family, "hook");
  EXPECT_EQ(tools[49].family, "stick");
  EXPECT_EQ(tools[50].family, "flat_top");
  for (const ToolModel& t : tools) {
    const ToolModel cloud = load_tool_file((kThesisTools / "clouds" / (t.name + ".pcd")).string());
    Eigen::Vector3f lo_m = Eigen::Vector3f::Constant(1e9f), hi_m = -lo_m;
    Eigen::Vector3f lo_c = lo_m, hi_c = hi_m;
    for (const auto& p : t.cloud.points) {
      lo_m = lo_m.cwiseMin(p);
      hi_m = hi_m.cwiseMax(p);
    }
    for (const auto& p : cloud.cloud.points) {
      lo_c = lo_c.cwiseMin(p);
      hi_c = hi_c.cwiseMax(p);
    }
    // flaT's mesh is another shape than its cloud (its plate reaches 5 cm above the hand).
    if (t.name == "flaT") continue;
    const float tol = 0.003f;
    EXPECT_LT((lo_m - lo_c).cwiseAbs().maxCoeff(), tol) << t.name;
    EXPECT_LT((hi_m - hi_c).cwiseAbs().maxCoeff(), tol) << t.name;
  }
}

// Held front (phi 0) with the thesis's grasp tilt or none, every one of the 50 tools reaches
// the object and pulls it towards the robot (theta 270), hooks with an upturned tip and
// shovels whose tooltip is on the blade's top edge included.
TEST(ThesisTools, HeldInTheThesisGraspsTheyReachTheObject) {
  if (!fs::is_directory(kThesisTools))
    GTEST_SKIP() << "the thesis's tool set is not at " << kThesisTools
                 << " (a fresh clone without ../shared); CI has it";
  int moved = 0;
  for (const ToolModel& t : thesis_tool_set(kThesisTools.string())) {
    for (double tilt : {0.0, 45.0}) {
      const ActionResult r = drag(t, {0, 0, tilt}, 270, 1);
      EXPECT_TRUE(r.feasible) << t.name << " tilt " << tilt << ": " << r.reason;
      if (r.feasible && r.effect_m > 0.02) ++moved;
    }
  }
  EXPECT_GE(moved, 2 * 45) << "tools that moved the object by more than 2 cm";
}

}  // namespace
}  // namespace affordflow::sim
