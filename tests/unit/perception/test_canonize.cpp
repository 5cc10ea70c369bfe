// Canonization of tool models given in any frame: library tools moved by known rigid
// transforms, and the thesis's own meshes against its canonical clouds.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "affordflow/sim/tool_model.h"
#include "io/cloud_io.h"
#include "perception/cloud_filters.h"
#include "perception/incorporation.h"
#include "perception/tool_frame.h"

namespace affordflow {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

const char* kThesisTools = "../shared/data/thesis-tools";

/// Rotation angle (degrees) of the residual between the canonical frame and the recovered one,
/// and its part about the handle axis (phi).
struct Residual {
  double angle_deg, phi_deg;
};
Residual residual(const Eigen::Isometry3d& recovered_then_applied) {
  const Eigen::Matrix3d R = recovered_then_applied.linear();
  return {Eigen::AngleAxisd(R).angle() * kRadToDeg, grasp_angles(recovered_then_applied).phi_deg};
}

Eigen::Isometry3d random_pose(std::mt19937_64& rng, double max_shift_m) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-max_shift_m, max_shift_m);
  Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  t.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return t;
}

// Every library tool with an effector, in five random frames (any rotation, shifts up to 30 cm,
// so the model's origin says nothing about the handle's side): the frame comes back within
// 5 degrees about the handle and the tooltip within 5 mm of the one the tooltip rule finds on
// the canonical model.
TEST(Canonize, RotatedAndShiftedLibraryToolsComeBack) {
  std::mt19937_64 rng(7);
  int cases = 0;
  for (const std::string& family : sim::experiment_families()) {
    for (int index : {0, 4, 9}) {
      const sim::ToolModel tool = sim::make_tool(family, index);
      const Eigen::Vector3d rule_tip = sim::tooltip_by_rule(tool.cloud);
      for (int k = 0; k < 5; ++k) {
        // Sticks have two alike ends: their handle side comes from the origin, so their moves
        // keep the origin nearest the handle's end (a shift of at most 2 cm).
        const bool stick = family == "stick";
        const Eigen::Isometry3d applied = random_pose(rng, stick ? 0.02 : 0.30);
        const PointCloud moved = transform_cloud(tool.cloud, applied, "scan");
        const Canonization c = canonize_model(moved);
        ASSERT_TRUE(c.ok) << tool.name << ": " << c.error;
        EXPECT_EQ(c.handle_side, stick ? HandleSide::Origin : HandleSide::Shape) << tool.name;
        const Residual r = residual(c.to_canonical * applied);
        // A stick's square bar is the same after a quarter turn about its axis: phi modulo 90.
        const double phi = stick ? std::remainder(r.phi_deg, 90.0) : r.phi_deg;
        EXPECT_LT(std::abs(phi), 5.0) << tool.name << " case " << k << ": total " << r.angle_deg;
        // Against the thesis's tooltip rule on the true canonical cloud, the rule canonization
        // applies: the generator's own tooltip sits mid-thickness of a blade up to 13 mm thick,
        // where no surface point is, so it would charge the rule's choice to the frame.
        EXPECT_LT((c.tooltip - rule_tip).norm(), 0.005)
            << tool.name << " case " << k << ": tooltip " << c.tooltip.transpose() << " vs "
            << rule_tip.transpose();
        // The handle comes back along -Y from the origin.
        const Eigen::Vector3d han =
            c.to_canonical.linear() * applied.linear() * Eigen::Vector3d::UnitY();
        EXPECT_GT(han.y(), std::cos(5.0 / kRadToDeg)) << tool.name;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 5 * 3 * 5);
}

TEST(Canonize, TooFewPointsIsAnError) {
  PointCloud few;
  for (int i = 0; i < 20; ++i) few.points.emplace_back(0.f, -0.01f * i, 0.f);
  const Canonization c = canonize_model(few);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("20 finite points"), std::string::npos) << c.error;
}

/// The thesis simulator's mesh files hold a tool with the handle along the file's -Z and the
/// effector towards +Y (as assimp reads them); its canonical clouds are the same tool in the
/// canonical hand frame: x = file y, y = file z, z = file x (methods.md 6, checked on the
/// bounding boxes of all 53 tools).
Eigen::Isometry3d thesis_file_to_canonical() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return t;
}

// The thesis's meshes (as its simulator's files hold them) canonize, load in pose estimation,
// and agree with the thesis's canonical clouds of the same tools: the two canonical frames
// place the tooltip within 1 cm of each other.
TEST(Canonize, ThesisMeshesAgreeWithTheThesisClouds) {
  namespace fs = std::filesystem;
  const fs::path dir(kThesisTools);
  if (!fs::is_directory(dir / "meshes") || !fs::is_directory(dir / "clouds"))
    GTEST_SKIP() << "the thesis's tool set is not at " << kThesisTools
                 << " (a fresh clone without ../shared); CI has it";
  int compared = 0;
  double worst = 0, worst_rule = 0;
  std::string worst_name, worst_rule_name;
  for (const auto& entry : fs::directory_iterator(dir / "meshes")) {
    if (entry.path().extension() != ".x") continue;
    const std::string name = entry.path().stem().string();
    const fs::path cloud_file = dir / "clouds" / (name + ".pcd");
    if (!fs::exists(cloud_file)) continue;
    const sim::ToolModel mesh = sim::load_tool_file(entry.path().string());
    const Canonization cm = canonize_model(mesh.cloud);
    ASSERT_TRUE(cm.ok) << name << ": " << cm.error;
    CloudReadResult cr = read_cloud_file(cloud_file.string(), true);
    ASSERT_TRUE(cr.error.empty()) << cr.error;
    const Canonization cc = canonize_model(cr.cloud);
    ASSERT_TRUE(cc.ok) << name << ": " << cc.error;
    const PointCloud canonical = transform_cloud(mesh.cloud, cm.to_canonical, "tool");
    EXPECT_NO_THROW(PoseEstimator{canonical}) << name << ": pose estimation refuses the model";
    // The cloud's tooltip, a point of the tool, carried into the mesh's canonical frame.
    const Eigen::Vector3d in_mesh_frame = cm.to_canonical * thesis_file_to_canonical().inverse() *
                                          cc.to_canonical.inverse() * cc.tooltip;
    // A stick's square bar is the same after a quarter turn about its axis, and the thesis's
    // shovel blades are flat, front and back alike (x within +-1 cm), after a half turn: either
    // frame is right, so their frames are compared modulo that turn.
    const int turns = name.rfind("sti", 0) == 0 ? 4 : name.rfind("sho", 0) == 0 ? 2 : 1;
    const auto apart = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      double d = (a - b).norm();
      for (int k = 1; k < turns; ++k)
        d = std::min(
            d, (Eigen::AngleAxisd(k * 360.0 / turns / kRadToDeg, Eigen::Vector3d::UnitY()) * a - b)
                   .norm());
      return d;
    };
    const double d = apart(in_mesh_frame, cc.tooltip);
    // The thesis's cloud is in the thesis's canonical frame already: canonizing it must give
    // that frame back (the tooltip where it was), not merely agree with the mesh.
    const Eigen::Vector3d in_thesis_frame = cc.to_canonical.inverse() * cc.tooltip;
    // The tooltip rule on each canonical surface (the mesh's is sampled, the cloud is the
    // thesis's): on thin blades candidates tie within a millimetre of score, so this differs
    // more and is reported, not checked.
    const double rule = (cm.tooltip - cc.tooltip).norm();
    // A flat top and a star have no effector direction (their frame is a matter of symmetry).
    if (name != "flaT" && name != "star") {
      if (rule > worst_rule) {
        worst_rule = rule;
        worst_rule_name = name;
      }
      if (d > worst) {
        worst = d;
        worst_name = name;
      }
      EXPECT_LT(apart(in_thesis_frame, cc.tooltip), 0.01)
          << name << ": the thesis's canonical frame puts the tooltip at "
          << in_thesis_frame.transpose() << ", the recovered one at " << cc.tooltip.transpose();
      EXPECT_LT(d, 0.01) << name << ": the cloud's tooltip lands " << in_mesh_frame.transpose()
                         << " in the mesh's canonical frame, " << cc.tooltip.transpose()
                         << " in the cloud's";
    }
    ++compared;
  }
  EXPECT_GE(compared, 50);
  std::printf(
      "thesis tools: %d meshes canonized; on the 50 experiment tools the frames differ by at most "
      "%.1f mm at the tooltip "
      "(%s); the tooltip rule's choices by at most %.1f mm (%s)\n",
      compared, worst * 1000, worst_name.c_str(), worst_rule * 1000, worst_rule_name.c_str());
}

}  // namespace
}  // namespace affordflow
