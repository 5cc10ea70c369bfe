#include <gtest/gtest.h>

#include <cstring>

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

}  // namespace
}  // namespace affordflow::sim
