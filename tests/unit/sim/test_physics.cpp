#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <cstring>
#include <thread>

#include "affordflow/sim/world.h"

namespace affordflow::sim {
namespace {

TEST(Physics, ACubeLeftAloneStaysPut) {
  ActionResult r = idle(10.0, 7);
  EXPECT_LT(r.effect_m, 0.001) << "drift " << r.effect_m;
  EXPECT_NEAR(r.sim_time_s, 10.0, 1e-6);
}

TEST(Physics, AToolThatNeverTouchesTheCubeHasNoEffect) {
  // A pull 15 cm to the side of the cube passes it by.
  ActionResult r = pull(make_tool("stick", 0), {0, 0}, 15.0, 3);
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_FALSE(r.touched);
  EXPECT_LT(r.effect_m, 1e-4);
}

TEST(Physics, ARakeHeldFrontPulledTowardsTheRobotMovesTheCube) {
  for (int i = 0; i < 10; ++i) {
    ActionResult r = drag(make_tool("rake", i), {0, 0}, 270.0, 11);
    ASSERT_TRUE(r.feasible) << r.reason;
    EXPECT_GT(r.effect_m, 0.10) << "rake" << i;
    EXPECT_GT(r.dx_m, 0.08) << "rake" << i << ": towards the robot is +X";
  }
}

TEST(Physics, NoActionMovesTheCubeImpossiblyOrSinksIt) {
  const WorldConfig cfg;
  for (const auto& family : experiment_families()) {
    for (int variant : {0, 7}) {
      ToolModel t = make_tool(family, variant);
      for (double phi : {-90.0, 0.0, 90.0}) {
        for (int k = 0; k < 8; ++k) {
          ActionResult r = drag(t, {phi, 0}, 45.0 * k, 100 + k, cfg);
          if (!r.feasible) continue;
          EXPECT_LE(r.effect_m, 0.25) << t.name << " phi " << phi << " theta " << 45 * k;
          EXPECT_GE(r.min_object_z, cfg.table_z + cfg.cube_size / 2 - 0.002)
              << t.name << " phi " << phi << " theta " << 45 * k;
          EXPECT_GE(r.object_end.z(), cfg.table_z) << t.name;
          EXPECT_LT(r.max_object_speed, 1.0) << t.name << ": launched";
        }
      }
    }
  }
}

bool same(const ActionResult& a, const ActionResult& b) {
  return a.feasible == b.feasible && std::memcmp(&a.effect_m, &b.effect_m, sizeof(double)) == 0 &&
         a.object_end == b.object_end && a.steps == b.steps && a.rotation_deg == b.rotation_deg;
}

TEST(Determinism, SameSeedSameBitsInAnyThread) {
  ToolModel t = make_tool("hook", 4);
  ActionResult a = drag(t, {90, 0}, 225, 42);
  ActionResult b = drag(t, {90, 0}, 225, 42);
  EXPECT_TRUE(same(a, b));
  std::vector<ActionResult> in_threads(8);
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] { in_threads[i] = drag(t, {90, 0}, 225, 42); });
  for (auto& th : threads) th.join();
  for (const auto& r : in_threads) EXPECT_TRUE(same(a, r));
  ActionResult other = drag(t, {90, 0}, 225, 43);
  EXPECT_NE(other.object_start, a.object_start);
}

TEST(Determinism, AToolFromAMeshFileActsTheSameInAnyThread) {
  // A mesh tool collides as a triangle mesh; Debian's ODE crashed when two simulations collided
  // meshes at once (multi_model with the thesis's tools), so this runs 8 at once.
  // Its own directory: the OBJ exporter writes a .mtl beside the .obj.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("affordflow_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "rake3.obj";
  export_tool(make_tool("rake", 3), file.string());
  const ToolModel t = load_tool_file(file.string());
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(t.mesh.triangles.empty());
  const ActionResult a = drag(t, {0, 0}, 270, 7);
  EXPECT_TRUE(a.touched);
  std::vector<ActionResult> in_threads(8);
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] { in_threads[i] = drag(t, {0, 0}, 270, 7); });
  for (auto& th : threads) th.join();
  for (const auto& r : in_threads) EXPECT_TRUE(same(a, r));
}

TEST(Actions, ObjectStartIsRandomisedWithinTheDocumentedBox) {
  WorldConfig cfg;
  for (uint64_t s = 0; s < 200; ++s) {
    Eigen::Vector2d p = object_start_for_seed(cfg, s);
    EXPECT_LE(std::abs(p.x() + 0.40), 0.04);
    EXPECT_LE(std::abs(p.y() - 0.10), 0.04);
  }
}

}  // namespace
}  // namespace affordflow::sim
