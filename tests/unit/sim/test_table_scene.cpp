// The table-cleaning scene: its zones (the thesis's workspace split), seeded scenes, and the head
// camera's view of them.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/world.h"

namespace affordflow::sim {
namespace {

TEST(TableScene, ZonesSplitTheThesisWorkspace) {
  const TableZones z;
  EXPECT_EQ(z.zone_of({-0.30, -0.20}), Zone::kTake);       // near, left
  EXPECT_EQ(z.zone_of({-0.30, 0.15}), Zone::kPush);        // near, right
  EXPECT_EQ(z.zone_of({-0.50, 0.15}), Zone::kToolRight);   // far, right
  EXPECT_EQ(z.zone_of({-0.50, -0.20}), Zone::kToolLeft);   // far, left
  EXPECT_EQ(z.zone_of({-0.65, 0.0}), Zone::kOutOfRange);   // too far
  EXPECT_EQ(z.zone_of({-0.30, 0.30}), Zone::kOutOfRange);  // too far right
  EXPECT_EQ(z.zone_of({-0.05, 0.0}), Zone::kOutOfRange);   // against the robot
  EXPECT_EQ(z.zone_of({-0.30, -0.45}), Zone::kOutOfRange);
  EXPECT_EQ(z.zone_of({std::nan(""), 0.0}), Zone::kOutOfRange);
  // The splits: x = -0.41 and y = 0.05 belong to the far and the right side.
  EXPECT_EQ(z.zone_of({-0.41, 0.05}), Zone::kToolRight);
  EXPECT_STREQ(zone_name(Zone::kToolLeft), "tool_left");
  EXPECT_STREQ(zone_name(Zone::kOutOfRange), "out_of_range");
  // The drop box lies beside the robot on its left, outside the workspace.
  EXPECT_EQ(z.zone_of(z.drop_box_xy), Zone::kOutOfRange);
  EXPECT_LT(z.drop_box_xy.y(), z.y_min);
}

TEST(TableScene, ScenesAreSeededSpreadOverTheZonesAndApart) {
  const TableSceneOptions o;
  std::map<std::string, int> zones, shapes;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const auto scene = random_table_scene(seed, o);
    ASSERT_GE(scene.size(), 3u) << seed;
    ASSERT_LE(scene.size(), 6u) << seed;
    const auto again = random_table_scene(seed, o);
    ASSERT_EQ(again.size(), scene.size());
    for (size_t i = 0; i < scene.size(); ++i) {
      EXPECT_EQ(again[i].xy, scene[i].xy);
      EXPECT_EQ(again[i].size, scene[i].size);
      ++zones[zone_name(TableZones{}.zone_of(scene[i].xy))];
      ++shapes[scene[i].shape];
      for (size_t j = 0; j < i; ++j)
        EXPECT_GT((scene[i].xy - scene[j].xy).norm(),
                  scene[i].footprint_radius() + scene[j].footprint_radius() + o.clearance);
    }
  }
  for (const char* z : {"take", "push", "tool_right", "tool_left", "out_of_range"})
    EXPECT_GE(zones[z], 10) << z;
  for (const char* s : {"cube", "box", "cylinder"}) EXPECT_GE(shapes[s], 30) << s;
  EXPECT_NE(random_table_scene(1)[0].xy, random_table_scene(2)[0].xy);
  TableSceneOptions bad;
  bad.min_objects = 4;
  bad.max_objects = 3;
  EXPECT_THROW(random_table_scene(1, bad), std::invalid_argument);
}

// Every object of a scene is in view of at least one of the three gazes, most of it.
TEST(TableScene, TheHeadCameraSeesEveryObject) {
  const double table_z = WorldConfig{}.table_z;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const auto scene = random_table_scene(seed);
    std::vector<TriangleMesh> meshes;
    for (const auto& o : scene) meshes.push_back(o.mesh(table_z));
    std::vector<int> best(scene.size(), 0);
    for (const auto& gaze : table_gazes()) {
      const CameraView v = render_table_view(meshes, {}, gaze, seed);
      std::vector<int> n(scene.size(), 0);
      for (int r = 0; r < v.label.height; ++r)
        for (int c = 0; c < v.label.width; ++c) {
          const int l = v.label.row<uint16_t>(r)[c];
          if (l >= 4) ++n[static_cast<size_t>(l - 4)];
        }
      for (size_t i = 0; i < n.size(); ++i) best[i] = std::max(best[i], n[i]);
    }
    for (size_t i = 0; i < scene.size(); ++i)
      EXPECT_GT(best[i], 300) << "seed " << seed << " object " << i << " (" << scene[i].shape
                              << " at " << scene[i].xy.transpose() << ")";
  }
}

}  // namespace
}  // namespace affordflow::sim
