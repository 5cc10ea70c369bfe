#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "../hostile_files.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"

namespace affordflow::sim {
namespace {

namespace fs = std::filesystem;

TEST(ToolLibrary, FiftyToolsTenPerFamilyWithCloudsInRange) {
  auto tools = default_library();
  ASSERT_EQ(tools.size(), 50u);
  std::set<std::string> names;
  std::map<std::string, int> per_family;
  for (const auto& t : tools) {
    names.insert(t.name);
    per_family[t.family]++;
    EXPECT_GE(t.cloud.size(), 1500u) << t.name;
    EXPECT_LE(t.cloud.size(), 5000u) << t.name;
    EXPECT_TRUE(t.cloud.has_normals()) << t.name;
    EXPECT_EQ(t.cloud.frame, "tool");
    // Canonical frame: handle base at the origin, tool along -Y, effector towards +X.
    float ymax = -1, ymin = 1;
    for (const auto& p : t.cloud.points) {
      ymax = std::max(ymax, p.y());
      ymin = std::min(ymin, p.y());
    }
    EXPECT_NEAR(ymax, 0.0f, 1e-6) << t.name;
    EXPECT_LT(ymin, -0.2f) << t.name;
    EXPECT_GE(t.tooltip.x(), -1e-9) << t.name;
    EXPECT_LT(t.tooltip.y(), -0.2) << t.name;
    EXPECT_NEAR(t.tooltip.z(), 0.0, 1e-9) << t.name;
    for (const auto& n : t.cloud.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-4) << t.name;
  }
  EXPECT_EQ(names.size(), 50u);
  for (const auto& f : experiment_families()) EXPECT_EQ(per_family[f], 10) << f;
}

TEST(ToolLibrary, GenerationIsDeterministicAndVariantsDiffer) {
  ToolModel a = make_tool("rake", 3), b = make_tool("rake", 3), c = make_tool("rake", 4);
  ASSERT_EQ(a.cloud.points.size(), b.cloud.points.size());
  for (size_t i = 0; i < a.cloud.points.size(); ++i)
    ASSERT_EQ(a.cloud.points[i], b.cloud.points[i]);
  EXPECT_NE(a.shape, c.shape);
  EXPECT_THROW(make_tool("spoon", 0), std::invalid_argument);
  EXPECT_THROW(tool_by_name("rak0"), std::invalid_argument);
  EXPECT_EQ(tool_by_name("star2").family, "star");
}

TEST(ToolLibrary, TooltipRuleAgreesWithTheGeneratorsTooltip) {
  for (const auto& t : default_library()) {
    Eigen::Vector3d rule = tooltip_by_rule(t.cloud);
    EXPECT_LT((rule - t.tooltip).norm(), 0.015)
        << t.name << " rule " << rule.transpose() << " generator " << t.tooltip.transpose();
  }
}

TEST(Grasp, PhiRotatesTheEffectorAboutTheHandleAndDeltaSlidesIt) {
  ToolModel t = make_tool("hoe", 0);
  Eigen::Vector3d front = tooltip_in_hand(t, {0, 0});
  Eigen::Vector3d left = tooltip_in_hand(t, {90, 0});
  Eigen::Vector3d right = tooltip_in_hand(t, {-90, 0});
  EXPECT_NEAR(left.z(), front.x(), 1e-9);    // +90: effector towards +Z
  EXPECT_NEAR(right.z(), -front.x(), 1e-9);  // -90: towards -Z
  EXPECT_NEAR(left.y(), front.y(), 1e-9);
  Eigen::Vector3d slid = tooltip_in_hand(t, {0, 2});
  EXPECT_NEAR(slid.y(), front.y() - 0.02, 1e-9);
  PointCloud o = oriented_cloud(t, {90, 0});
  EXPECT_EQ(o.frame, "hand");
  EXPECT_EQ(o.size(), t.cloud.size());
}

TEST(ToolFiles, ExportAndReloadAndBadFiles) {
  fs::path dir = fs::temp_directory_path() / ("af_sim_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ToolModel t = make_tool("hook", 2);
  for (const char* ext : {".obj", ".ply", ".stl"}) {
    std::string p = (dir / (std::string("hook2") + ext)).string();
    export_tool(t, p);
    ToolModel back = load_tool_file(p);
    EXPECT_TRUE(back.collide_with_mesh) << ext;
    EXPECT_NEAR(back.mesh.area(), t.mesh.area(), 1e-3 * t.mesh.area()) << ext;
    EXPECT_LT((back.tooltip - t.tooltip).norm(), 0.02) << ext;
  }
  std::string pcd = (dir / "hook2.pcd").string();
  export_tool(t, pcd);
  ToolModel cloud = load_tool_file(pcd);
  EXPECT_FALSE(cloud.collide_with_mesh);
  EXPECT_FALSE(cloud.boxes.empty());
  std::ofstream(dir / "empty.obj").close();
  EXPECT_THROW(load_tool_file((dir / "empty.obj").string()), std::runtime_error);
  std::ofstream(dir / "garbage.stl") << "solid x\nthis is not an stl\n";
  EXPECT_THROW(load_tool_file((dir / "garbage.stl").string()), std::runtime_error);
  EXPECT_THROW(load_tool_file((dir / "missing.x").string()), std::runtime_error);
  fs::remove_all(dir);
}

TEST(ToolFiles, TheThesisToolSetLoads) {
  const fs::path root = "../shared/data/thesis-tools";
  if (!fs::exists(root)) GTEST_SKIP() << "no " << root << " here; skipping the thesis tool set";
  int meshes = 0, clouds = 0;
  for (const char* sub : {"meshes", "clouds"}) {
    for (const auto& e : fs::directory_iterator(root / sub)) {
      ToolModel t = load_tool_file(e.path().string());
      EXPECT_GE(t.cloud.size(), 1000u) << e.path();
      (std::string(sub) == "meshes" ? meshes : clouds)++;
    }
  }
  EXPECT_EQ(meshes, 53);
  EXPECT_EQ(clouds, 53);
}

}  // namespace
}  // namespace affordflow::sim

// Hostile tool files (tests/data/hostile/mesh: OBJ, STL, PLY, OFF, X, COLLADA read through
// assimp): each is a clear error naming the file, within a second and 100 MB.
TEST(HostileFiles, MeshFilesAreClearErrors) {
  affordflow::testing::check_hostile_inputs("mesh", [](const std::string& path) -> std::string {
    try {
      (void)affordflow::sim::load_tool_file(path);
      return "";
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  });
}
