#include "scene/scene_map.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace affordflow::scene {

namespace {

void check_options(const SceneMapOptions& o) {
  if (!(o.resolution >= 0.001 && o.resolution <= 0.5))
    throw std::invalid_argument("scene map: resolution must be within [0.001, 0.5] m");
  if (o.pixel_stride < 1) throw std::invalid_argument("scene map: pixel_stride must be >= 1");
  if (!(o.max_range > 0)) throw std::invalid_argument("scene map: max_range must be > 0");
  if (o.workspace.isEmpty()) throw std::invalid_argument("scene map: the workspace box is empty");
  if (!(o.prob_hit > 0.5 && o.prob_hit < 1) || !(o.prob_miss > 0 && o.prob_miss < 0.5))
    throw std::invalid_argument("scene map: needs 0.5 < prob_hit < 1 and 0 < prob_miss < 0.5");
  if ((o.clamping_max && !(*o.clamping_max > 0.5 && *o.clamping_max < 1)) ||
      (o.clamping_min && !(*o.clamping_min > 0 && *o.clamping_min < 0.5)))
    throw std::invalid_argument(
        "scene map: needs 0.5 < clamping_max < 1 and 0 < clamping_min < 0.5");
}

}  // namespace

SceneMap::SceneMap(const SceneMapOptions& options) : options_(options) {
  check_options(options_);
  tree_ = std::make_unique<octomap::OcTree>(options_.resolution);
  tree_->setProbHit(options_.prob_hit);
  tree_->setProbMiss(options_.prob_miss);
  if (options_.clamping_max) tree_->setClampingThresMax(*options_.clamping_max);
  if (options_.clamping_min) tree_->setClampingThresMin(*options_.clamping_min);
}

SceneMap::~SceneMap() = default;
SceneMap::SceneMap(SceneMap&&) noexcept = default;
SceneMap& SceneMap::operator=(SceneMap&&) noexcept = default;

FuseStats SceneMap::insert(const CameraView& view) {
  const CameraIntrinsics& in = view.intrinsics;
  const Image& depth = view.depth;
  if (depth.format != PixelFormat::kDepth32F && depth.format != PixelFormat::kDepth16Mm)
    throw std::invalid_argument(
        "scene map: the frame's depth is neither 32FC1 metres nor 16UC1 mm");
  if (depth.width != in.width || depth.height != in.height || in.width <= 0 || in.height <= 0)
    throw std::invalid_argument("scene map: the depth image (" + std::to_string(depth.width) +
                                " x " + std::to_string(depth.height) +
                                ") does not match the intrinsics (" + std::to_string(in.width) +
                                " x " + std::to_string(in.height) + ")");
  if (!(in.fx > 0) || !(in.fy > 0) || !std::isfinite(in.cx) || !std::isfinite(in.cy))
    throw std::invalid_argument("scene map: the frame's intrinsics are not a camera's");
  if (!view.T_robot_camera.matrix().allFinite())
    throw std::invalid_argument("scene map: the frame's camera pose is not finite");
  const bool masked = !options_.exclude_labels.empty();
  if (masked && (view.label.format != PixelFormat::kLabel16 || view.label.width != in.width ||
                 view.label.height != in.height))
    throw std::invalid_argument(
        "scene map: exclude_labels needs a 16-bit label image of the depth's size (the robot's "
        "self-filter mask); set exclude_labels to [] for frames without one");
  std::array<bool, 65536> excluded{};
  for (uint16_t l : options_.exclude_labels) excluded[l] = true;

  FuseStats stats;
  octomap::Pointcloud cloud;
  const Eigen::Vector3d origin = view.T_robot_camera.translation();
  const int s = options_.pixel_stride;
  for (int v = 0; v < in.height; v += s) {
    for (int u = 0; u < in.width; u += s) {
      double z = 0;
      if (depth.format == PixelFormat::kDepth32F)
        z = depth.row<float>(v)[u];
      else
        z = depth.row<uint16_t>(v)[u] * 0.001;
      if (!(z > 0) || !std::isfinite(z)) continue;
      if (masked && excluded[view.label.row<uint16_t>(v)[u]]) {
        ++stats.excluded;
        continue;
      }
      const Eigen::Vector3d p = view.T_robot_camera * Eigen::Vector3d((u - in.cx) / in.fx * z,
                                                                      (v - in.cy) / in.fy * z, z);
      if ((p - origin).norm() > options_.max_range || !options_.workspace.contains(p)) {
        ++stats.outside;
        continue;
      }
      cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                      static_cast<float>(p.z()));
      ++stats.rays;
    }
  }
  // Discretised: one ray per end voxel, each voxel updated once per frame; the inner nodes are
  // brought up to date once at the end (lazy), not after every voxel.
  tree_->insertPointCloud(
      cloud,
      octomap::point3d(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                       static_cast<float>(origin.z())),
      options_.max_range, true, true);
  tree_->updateInnerOccupancy();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it)
    if (tree_->isNodeOccupied(*it)) ++stats.occupied;
  return stats;
}

int64_t SceneMap::clear(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) return 0;
  const octomap::point3d lo(static_cast<float>(box.min().x()), static_cast<float>(box.min().y()),
                            static_cast<float>(box.min().z()));
  const octomap::point3d hi(static_cast<float>(box.max().x()), static_cast<float>(box.max().y()),
                            static_cast<float>(box.max().z()));
  // Keys first: setting values while iterating would change the tree under the iterator.
  std::vector<octomap::OcTreeKey> keys;
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it)
    if (tree_->isNodeOccupied(*it)) keys.push_back(it.getKey());
  for (const auto& k : keys) tree_->setNodeValue(k, tree_->getClampingThresMinLog());
  tree_->updateInnerOccupancy();
  return static_cast<int64_t>(keys.size());
}

PointCloud SceneMap::occupied() const {
  PointCloud out;
  out.frame = "robot";
  const double res = tree_->getResolution();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    // A pruned leaf stands for n^3 voxels of the finest level.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          out.points.emplace_back(static_cast<float>(c.x() + (i + 0.5 - 0.5 * n) * res),
                                  static_cast<float>(c.y() + (j + 0.5 - 0.5 * n) * res),
                                  static_cast<float>(c.z() + (k + 0.5 - 0.5 * n) * res));
  }
  return out;
}

std::vector<SceneObject> SceneMap::objects(const ObjectOptions& options) const {
  return cluster_objects(occupied(), tree_->getResolution(), options);
}

bool SceneMap::write_binary(const std::string& path) const {
  // The .bt layout (a text header, then the tree's binary data) written here rather than by
  // OcTree::writeBinary, which reports its progress on stderr. Binary files hold maximum-
  // likelihood occupancy, so a pruned copy keeps this map as it is.
  octomap::OcTree copy(*tree_);
  copy.toMaxLikelihood();
  copy.prune();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << "# Octomap OcTree binary file\nid " << copy.getTreeType() << "\nsize " << copy.size()
      << "\nres " << copy.getResolution() << "\ndata\n";
  copy.writeBinaryData(out);
  out.close();
  return static_cast<bool>(out);
}

std::vector<SceneObject> cluster_objects(const PointCloud& voxel_centres, double resolution,
                                         const ObjectOptions& options) {
  if (!(resolution > 0)) throw std::invalid_argument("cluster_objects: resolution must be > 0");
  using Key = std::array<int32_t, 3>;
  auto pack = [](const Key& k) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(k[0]) & 0x1FFFFF) << 42) |
           (static_cast<uint64_t>(static_cast<uint32_t>(k[1]) & 0x1FFFFF) << 21) |
           (static_cast<uint64_t>(static_cast<uint32_t>(k[2]) & 0x1FFFFF));
  };
  std::vector<Key> keys;
  const double floor_z = options.table_z + options.min_height;
  for (const auto& p : voxel_centres.points) {
    if (!p.allFinite() || p.z() <= floor_z) continue;
    const Eigen::Vector3d q = p.cast<double>() / resolution;
    if (q.cwiseAbs().maxCoeff() > 1e6)
      throw std::invalid_argument("cluster_objects: a voxel centre lies beyond 1e6 voxels");
    keys.push_back({static_cast<int32_t>(std::floor(q.x())),
                    static_cast<int32_t>(std::floor(q.y())),
                    static_cast<int32_t>(std::floor(q.z()))});
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::unordered_map<uint64_t, size_t> index;
  index.reserve(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) index.emplace(pack(keys[i]), i);

  std::vector<bool> seen(keys.size(), false);
  std::vector<SceneObject> out;
  std::vector<size_t> stack;
  for (size_t start = 0; start < keys.size(); ++start) {
    if (seen[start]) continue;
    seen[start] = true;
    stack.assign(1, start);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e18), hi = -lo;
    int64_t count = 0;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      ++count;
      const Eigen::Vector3d c =
          (Eigen::Vector3d(keys[i][0], keys[i][1], keys[i][2]) + Eigen::Vector3d::Constant(0.5)) *
          resolution;
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (!dx && !dy && !dz) continue;
            const auto f = index.find(pack({keys[i][0] + dx, keys[i][1] + dy, keys[i][2] + dz}));
            if (f == index.end() || seen[f->second]) continue;
            seen[f->second] = true;
            stack.push_back(f->second);
          }
    }
    if (count < options.min_voxels) continue;
    SceneObject o;
    o.xy = 0.5 * (lo + hi).head<2>();
    o.top_z = hi.z();
    o.size = hi - lo + Eigen::Vector3d::Constant(resolution);
    o.voxels = count;
    out.push_back(o);
  }
  std::sort(out.begin(), out.end(), [](const SceneObject& a, const SceneObject& b) {
    return a.xy.x() != b.xy.x() ? a.xy.x() < b.xy.x() : a.xy.y() < b.xy.y();
  });
  return out;
}

}  // namespace affordflow::scene
