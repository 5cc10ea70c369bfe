// The OctoMap scene map against the simulator's truth: object positions from fused head-camera
// frames, an object hidden by the arm, an object taken away, and the nodes over it.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "affordflow/engine/testing.h"
#include "affordflow/sim/camera.h"
#include "affordflow/sim/table_scene.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "affordflow/types/record.h"
#include "scene/scene_map.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;
using scene::ObjectOptions;
using scene::SceneMap;
using scene::SceneObject;

const double kTableZ = sim::WorldConfig{}.table_z;

std::vector<sim::TriangleMesh> meshes_of(const std::vector<sim::TableObject>& objects) {
  std::vector<sim::TriangleMesh> m;
  for (const auto& o : objects) m.push_back(o.mesh(kTableZ));
  return m;
}

const std::vector<Eigen::Vector3d>& gazes() {
  return sim::table_gazes();
}

int pixels_of(const CameraView& view, uint16_t label) {
  int n = 0;
  for (int v = 0; v < view.label.height; ++v)
    for (int u = 0; u < view.label.width; ++u) n += view.label.row<uint16_t>(v)[u] == label;
  return n;
}

/// The found object nearest to `xy`, or nullptr when none lies within `within` metres.
const SceneObject* nearest(const std::vector<SceneObject>& found, const Eigen::Vector2d& xy,
                           double within = 0.03) {
  const SceneObject* best = nullptr;
  double d = within;
  for (const auto& f : found)
    if ((f.xy - xy).norm() < d) {
      d = (f.xy - xy).norm();
      best = &f;
    }
  return best;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// 30 seeded table-cleaning scenes (sim::random_table_scene), each fused from 3 noisy head-camera
// frames: every object is found once, nothing else is, and the positions lie within a centimetre
// of the simulator's truth (median).
TEST(SceneMap, ObjectsAreLocatedWithinACentimetreOfTheTruth) {
  std::vector<double> err_xy, err_height;
  int objects = 0, found = 0, spurious = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const auto truth = sim::random_table_scene(seed);
    const auto meshes = meshes_of(truth);
    SceneMap map;
    for (size_t k = 0; k < gazes().size(); ++k)
      map.insert(sim::render_table_view(meshes, {}, gazes()[k], 100 * seed + k));
    const auto got = map.objects();
    objects += static_cast<int>(truth.size());
    std::vector<bool> used(got.size(), false);
    for (const auto& t : truth) {
      const SceneObject* f = nearest(got, t.xy);
      if (!f) continue;
      ++found;
      used[static_cast<size_t>(f - got.data())] = true;
      err_xy.push_back((f->xy - t.xy).norm());
      err_height.push_back(std::abs((f->top_z - kTableZ) - t.size.z()));  // top voxel centre
    }
    for (size_t i = 0; i < got.size(); ++i)
      if (!used[i]) {
        ++spurious;
        std::printf("scene %d: an object at (%.3f, %.3f), %.1f cm high, %lld voxels is not there\n",
                    static_cast<int>(seed), got[i].xy.x(), got[i].xy.y(),
                    100 * (got[i].top_z - kTableZ), static_cast<long long>(got[i].voxels));
      }
  }
  ASSERT_GE(objects, 90);
  EXPECT_EQ(found, objects);
  EXPECT_EQ(spurious, 0);
  const double median = percentile(err_xy, 0.5), p95 = percentile(err_xy, 0.95);
  std::printf(
      "objects %d found %d spurious %d; xy error median %.1f mm, 95th %.1f mm, max %.1f mm;"
      " height error median %.1f mm\n",
      objects, found, spurious, 1000 * median, 1000 * p95, 1000 * percentile(err_xy, 1.0),
      1000 * percentile(err_height, 0.5));
  EXPECT_LE(median, 0.01);
  EXPECT_LE(p95, 0.02);
  EXPECT_LE(percentile(err_height, 0.5), 0.01);
}

// The arm reaching over the table hides an object from the last frame: the map keeps it where the
// first frame saw it (the rays to the arm end before it), and the arm itself, masked by the
// self-filter, is not taken for an object.
TEST(SceneMap, AnObjectHiddenByTheArmStaysInTheMap) {
  const auto truth = sim::random_table_scene(7);
  ASSERT_GE(truth.size(), 3u);
  const auto meshes = meshes_of(truth);
  const Eigen::Vector3d gaze = gazes()[1];
  const CameraView clear = sim::render_table_view(meshes, {}, gaze, 1);
  // The arm: a forearm-sized box on the line from the camera to object 0, 12 cm above it.
  const Eigen::Vector3d eye = sim::CameraConfig{}.eye;
  const Eigen::Vector3d target(truth[0].xy.x(), truth[0].xy.y(), kTableZ + truth[0].size.z());
  const Eigen::Vector3d dir = (target - eye).normalized();
  sim::Box arm;
  arm.center = target - dir * ((0.12) / std::abs(dir.z()));
  arm.half = Eigen::Vector3d(0.06, 0.06, 0.02);
  arm.rotation =
      Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim::TriangleMesh arm_mesh;
  arm_mesh.append_box(arm);
  const CameraView hidden = sim::render_table_view(meshes, arm_mesh, gaze, 2);
  const uint16_t label0 = sim::table_object_label(0);
  const int seen_before = pixels_of(clear, label0), seen_after = pixels_of(hidden, label0);
  ASSERT_GT(seen_before, 200);
  ASSERT_LT(seen_after, seen_before / 20) << "the arm does not hide object 0";

  SceneMap map;
  map.insert(clear);
  const scene::FuseStats s = map.insert(hidden);
  EXPECT_GT(s.excluded, 100);  // the arm's pixels
  const auto got = map.objects();
  EXPECT_EQ(got.size(), truth.size());
  const SceneObject* f = nearest(got, truth[0].xy);
  ASSERT_NE(f, nullptr) << "the hidden object left the map";
  EXPECT_LT((f->xy - truth[0].xy).norm(), 0.01);

  // The hidden frame alone does not see it: what keeps it is the map.
  SceneMap only_hidden;
  only_hidden.insert(hidden);
  EXPECT_EQ(nearest(only_hidden.objects(), truth[0].xy), nullptr);

  // Without the self-filter the arm becomes an object of its own (it hangs above the table).
  scene::SceneMapOptions unfiltered;
  unfiltered.exclude_labels.clear();
  SceneMap raw(unfiltered);
  raw.insert(clear);
  raw.insert(hidden);
  EXPECT_EQ(raw.objects().size(), truth.size() + 1);
}

// An object taken off the table is cleared by the frames that see the table through where it
// was; the others stay.
TEST(SceneMap, AnObjectTakenAwayIsClearedByLaterFrames) {
  auto truth = sim::random_table_scene(11);
  ASSERT_GE(truth.size(), 3u);
  SceneMap map;
  for (int k = 0; k < 3; ++k)
    map.insert(sim::render_table_view(meshes_of(truth), {}, gazes()[1], 10 + k));
  ASSERT_NE(nearest(map.objects(), truth[0].xy), nullptr);
  const Eigen::Vector2d gone = truth[0].xy;
  truth.erase(truth.begin());
  int frames = 0;
  while (nearest(map.objects(), gone) && frames < 10)
    map.insert(sim::render_table_view(meshes_of(truth), {}, gazes()[1], 20 + frames++));
  std::printf("cleared after %d frames\n", frames);
  EXPECT_LE(frames, 4);
  EXPECT_EQ(map.objects().size(), truth.size());
}

TEST(SceneMap, BadFramesAreRefusedWithTheReason) {
  SceneMap map;
  CameraView v = sim::render_table_view({}, {}, gazes()[1], 1);
  CameraView wrong = v;
  wrong.intrinsics.width = 320;
  EXPECT_THROW(
      {
        try {
          map.insert(wrong);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("does not match the intrinsics"), std::string::npos)
              << e.what();
          throw;
        }
      },
      std::invalid_argument);
  CameraView unlabelled = v;
  unlabelled.label = Image();
  EXPECT_THROW(map.insert(unlabelled), std::invalid_argument);
  scene::SceneMapOptions no_mask;
  no_mask.exclude_labels.clear();
  SceneMap plain(no_mask);
  EXPECT_NO_THROW(plain.insert(unlabelled));
  EXPECT_TRUE(plain.objects().empty());  // an empty table
  CameraView nan_pose = v;
  nan_pose.T_robot_camera.translation().x() = std::nan("");
  EXPECT_THROW(map.insert(nan_pose), std::invalid_argument);
  scene::SceneMapOptions bad;
  bad.resolution = 0;
  EXPECT_THROW(SceneMap{bad}, std::invalid_argument);
}

// The nodes: octomap_fuse keeps one map over its frames and saves it as a .bt that OctoMap reads
// back; octomap_objects finds in its output what the library finds.
TEST(SceneNodes, FuseAndFindObjectsInAGraphNode) {
  std::random_device rd;
  const fs::path run = fs::temp_directory_path() / ("affordflow_scene_" + std::to_string(rd()));
  fs::create_directories(run);
  NodeEnvironment env;
  env.name = "fuse";
  env.run_dir = run.string();
  env.graph_dir = ".";
  NodeHarness fuse("octomap_fuse", {{"save", std::string("map.bt")}}, env);
  ASSERT_TRUE(fuse.open().ok());
  const auto truth = sim::random_table_scene(3);
  SceneMap reference;
  for (size_t k = 0; k < gazes().size(); ++k) {
    const CameraView view = sim::render_table_view(meshes_of(truth), {}, gazes()[k], 5 + k);
    reference.insert(view);
    Status s = fuse.fire({{"view", make_packet<CameraView>(view, static_cast<int64_t>(k))}},
                         static_cast<int64_t>(k));
    ASSERT_TRUE(s.ok()) << s.message();
  }
  ASSERT_TRUE(fuse.finish().ok());
  const auto& clouds = fuse.outputs("occupied");
  ASSERT_EQ(clouds.size(), 3u);
  EXPECT_EQ(clouds.back().get<PointCloud>().points.size(), reference.occupied().points.size());
  EXPECT_EQ(fuse.outputs("stats").back().get<Record>().number("frame"), 2);

  octomap::OcTree read_back(0.1);
  ASSERT_TRUE(read_back.readBinary((run / "map.bt").string()));
  EXPECT_DOUBLE_EQ(read_back.getResolution(), 0.01);
  size_t occupied_leaves = 0;
  read_back.expand();
  for (auto it = read_back.begin_leafs(); it != read_back.end_leafs(); ++it)
    occupied_leaves += read_back.isNodeOccupied(*it);
  EXPECT_EQ(occupied_leaves, reference.occupied().points.size());

  NodeHarness objects("octomap_objects");
  ASSERT_TRUE(objects.open().ok());
  ASSERT_TRUE(objects.fire({{"occupied", clouds.back()}}, 2).ok());
  const auto expected = reference.objects();
  const auto& recs = objects.outputs("objects");
  ASSERT_EQ(recs.size(), expected.size());
  ASSERT_EQ(recs.size(), truth.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    const Record& r = recs[i].get<Record>();
    EXPECT_EQ(r.number("object"), static_cast<double>(i));
    EXPECT_EQ(r.number("x_m"), expected[i].xy.x());
    EXPECT_EQ(r.number("y_m"), expected[i].xy.y());
  }

  // A frame the map cannot read names the node and the frame.
  CameraView broken = sim::render_table_view({}, {}, gazes()[0], 1);
  broken.depth.width = 10;
  const Status s = fuse.fire({{"view", make_packet<CameraView>(broken, 9)}}, 9);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("node 'fuse', frame at timestamp 9: scene map: the depth image"),
            std::string::npos)
      << s.message();
  EXPECT_THROW(NodeHarness("octomap_fuse", {{"save", std::string("map.txt")}}),
               std::invalid_argument);

  // per_group: the frames of another group (timestamp / 16) start a new map.
  NodeHarness grouped("octomap_fuse", {{"per_group", true}}, env);
  ASSERT_TRUE(grouped.open().ok());
  const auto other = sim::random_table_scene(4);
  const CameraView first = sim::render_table_view(meshes_of(truth), {}, gazes()[1], 1);
  const CameraView second = sim::render_table_view(meshes_of(other), {}, gazes()[1], 2);
  ASSERT_TRUE(grouped.fire({{"view", make_packet<CameraView>(first, 0)}}, 0).ok());
  ASSERT_TRUE(grouped.fire({{"view", make_packet<CameraView>(second, 16)}}, 16).ok());
  SceneMap alone;
  alone.insert(second);
  EXPECT_EQ(grouped.outputs("occupied").back().get<PointCloud>().points.size(),
            alone.occupied().points.size());
  std::error_code ec;
  fs::remove_all(run, ec);
}

}  // namespace
}  // namespace affordflow
