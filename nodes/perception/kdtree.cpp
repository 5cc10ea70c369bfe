#include "perception/kdtree.h"

#include <nanoflann.hpp>

namespace affordflow {

// Named rather than anonymous: KdTree::Impl (external linkage) has members of these types.
namespace kdtree_detail {
struct Adaptor {
  const std::vector<Eigen::Vector3f>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return (*pts)[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                 Adaptor, 3, uint32_t>;
}  // namespace kdtree_detail

namespace {
/// Counts the points inside a radius without storing them.
struct CountResult {
  float radius_sq;
  size_t count = 0;
  void init() {}
  void clear() { count = 0; }
  size_t size() const { return count; }
  bool full() const { return true; }
  bool addPoint(float dist, uint32_t) {
    if (dist < radius_sq) ++count;
    return true;
  }
  float worstDist() const { return radius_sq; }
};
}  // namespace

struct KdTree::Impl {
  kdtree_detail::Adaptor adaptor;
  kdtree_detail::Tree tree;
  explicit Impl(const std::vector<Eigen::Vector3f>* p)
      : adaptor{p}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

KdTree::KdTree(std::vector<Eigen::Vector3f> points)
    : points_(std::move(points)), impl_(std::make_unique<Impl>(&points_)) {}

KdTree::~KdTree() = default;

bool KdTree::nearest(const Eigen::Vector3f& q, uint32_t& index, float& dist_sq) const {
  if (points_.empty()) return false;
  nanoflann::KNNResultSet<float, uint32_t> result(1);
  result.init(&index, &dist_sq);
  impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.f, false));
  return result.size() == 1;
}

size_t KdTree::knn(const Eigen::Vector3f& q, size_t k, uint32_t* indices, float* dist_sq) const {
  if (points_.empty() || k == 0) return 0;
  nanoflann::KNNResultSet<float, uint32_t> result(k);
  result.init(indices, dist_sq);
  impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.f, true));
  return result.size();
}

size_t KdTree::radius_count(const Eigen::Vector3f& q, float radius) const {
  if (points_.empty()) return 0;
  CountResult result{radius * radius};
  impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.f, false));
  return result.count;
}

}  // namespace affordflow
