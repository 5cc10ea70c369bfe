#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {
namespace {

TEST(Camera, TheToolIsInViewAndItsDepthMatchesTheGeometry) {
  ToolModel t = make_tool("hoe", 2);
  CameraConfig cfg;
  cfg.noise = false;
  for (int k = 0; k < static_cast<int>(exploration_views().size()); ++k) {
    View v = render_view(t, {0, 0}, k, 1, cfg);
    ASSERT_EQ(v.depth.width, 640);
    ASSERT_EQ(v.depth.height, 480);
    int tool_pixels = 0;
    double worst = 0;
    const Eigen::Isometry3d T_tool_cam =
        (v.T_robot_hand * grasp_transform({0, 0})).inverse() * v.T_robot_camera;
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x) {
        if (v.label.row<uint16_t>(y)[x] != 1) continue;
        ++tool_pixels;
        const float z = v.depth.row<float>(y)[x];
        ASSERT_GT(z, 0.1f);
        // Back-project: the point must lie on the tool's surface (inside a slightly grown box).
        Eigen::Vector3d pc((x - v.intrinsics.cx) / v.intrinsics.fx * z,
                           (y - v.intrinsics.cy) / v.intrinsics.fy * z, z);
        Eigen::Vector3d pt = T_tool_cam * pc;
        double d = 1e9;
        for (const auto& b : t.boxes) {
          Eigen::Vector3d local = b.rotation.transpose() * (pt - b.center);
          d = std::min(d, (local.cwiseAbs() - b.half).cwiseMax(0.0).norm());
        }
        worst = std::max(worst, d);
      }
    EXPECT_GT(tool_pixels, 800) << "view " << k;
    EXPECT_LT(worst, 0.001) << "view " << k;
  }
}

TEST(Camera, NoiseAndHolesAreSeededAndBounded) {
  ToolModel t = make_tool("rake", 1);
  View a = render_view(t, {90, 0}, 0, 5), b = render_view(t, {90, 0}, 0, 5),
       c = render_view(t, {90, 0}, 0, 6);
  EXPECT_EQ(a.depth.data, b.depth.data);
  EXPECT_NE(a.depth.data, c.depth.data);
  CameraConfig clean_cfg;
  clean_cfg.noise = false;
  View clean = render_view(t, {90, 0}, 0, 5, clean_cfg);
  int holes = 0, tool = 0;
  double max_err = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      if (clean.label.row<uint16_t>(y)[x] != 1) continue;
      ++tool;
      float z = a.depth.row<float>(y)[x], z0 = clean.depth.row<float>(y)[x];
      if (z == 0) {
        ++holes;
        continue;
      }
      max_err = std::max(max_err, static_cast<double>(std::abs(z - z0)));
    }
  EXPECT_GT(holes, 0);
  EXPECT_LT(holes, tool / 2);
  EXPECT_LT(max_err, 0.02);
}

Box cube_at(double x, double y, double yaw_deg) {
  const WorldConfig world;
  Box b;
  b.half = Eigen::Vector3d::Constant(world.cube_size / 2);
  b.center = Eigen::Vector3d(x, y, world.table_z + world.cube_size / 2);
  b.rotation = Eigen::AngleAxisd(yaw_deg * 3.14159265358979323846 / 180.0, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return b;
}

TEST(Camera, TheObjectViewIsAWindowOfTheFullImage) {
  CameraConfig cfg;
  cfg.noise = false;
  View window, full;
  ASSERT_TRUE(render_object_view(cube_at(-0.45, 0.15, 20), 1, cfg, window));
  ASSERT_TRUE(render_object_view(cube_at(-0.45, 0.15, 20), 1, cfg, full, 100000));
  ASSERT_EQ(full.depth.width, 640);
  ASSERT_EQ(full.depth.height, 480);
  ASSERT_LT(window.depth.width, 160);
  const int du = static_cast<int>(std::lround(cfg.intrinsics.cx - window.intrinsics.cx));
  const int dv = static_cast<int>(std::lround(cfg.intrinsics.cy - window.intrinsics.cy));
  int object = 0;
  for (int v = 0; v < window.depth.height; ++v)
    for (int u = 0; u < window.depth.width; ++u) {
      ASSERT_EQ(window.depth.row<float>(v)[u], full.depth.row<float>(v + dv)[u + du]);
      ASSERT_EQ(window.label.row<uint16_t>(v)[u], full.label.row<uint16_t>(v + dv)[u + du]);
      object += window.label.row<uint16_t>(v)[u] == 4;
    }
  int object_full = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) object_full += full.label.row<uint16_t>(v)[u] == 4;
  EXPECT_GT(object, 500);
  EXPECT_EQ(object, object_full);  // the window holds the whole object
}

TEST(Camera, TheObjectIsLocatedWithinMillimetresOfTheTruth) {
  // Positions and yaws over the region the drags move the cube in, against the simulator's
  // truth, with the depth noise and holes on.
  const WorldConfig world;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-0.65, -0.28), uy(-0.15, 0.30), uyaw(-45, 45);
  std::vector<double> errors;
  for (int i = 0; i < 300; ++i) {
    const double x = ux(rng), y = uy(rng);
    const ObjectSighting s = observe_object(cube_at(x, y, uyaw(rng)), world.table_z, 100 + i);
    ASSERT_TRUE(s.seen) << x << " " << y;
    EXPECT_NEAR(s.top_z, world.table_z + world.cube_size, 0.006);
    errors.push_back((s.xy - Eigen::Vector2d(x, y)).norm());
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.001);
  EXPECT_LT(errors.back(), 0.004);
  std::printf("object position error: median %.2f mm, max %.2f mm\n",
              errors[errors.size() / 2] * 1000, errors.back() * 1000);
  const ObjectSighting a = observe_object(cube_at(-0.4, 0.1, 0), world.table_z, 5),
                       b = observe_object(cube_at(-0.4, 0.1, 0), world.table_z, 5);
  EXPECT_EQ(a.xy, b.xy);  // seeded
}

TEST(Camera, AnObjectOutsideTheImageIsNotSeen) {
  const WorldConfig world;
  EXPECT_FALSE(observe_object(cube_at(-0.4, 0.9, 0), world.table_z, 1).seen);  // far right
  EXPECT_FALSE(observe_object(cube_at(0.3, 0.0, 0), world.table_z, 1).seen);   // behind the eye
  EXPECT_TRUE(observe_object(cube_at(-0.4, 0.1, 0), world.table_z, 1).seen);
}

}  // namespace
}  // namespace affordflow::sim
