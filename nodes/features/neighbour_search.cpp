#include "features/neighbour_search.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

namespace affordflow {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// ---------------------------------------------------------------------------------------------
// Uniform grid. Points are sorted by cell (x outermost, z innermost) into structure-of-arrays
// coordinates, so the cells (x, y, z0..z1) of one grid row are one contiguous range.
struct Grid {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  float cell = 1.0f;
  float inv_cell = 1.0f;
  int nx = 1, ny = 1, nz = 1;
  std::vector<uint32_t> start;    // per cell, its first sorted position; size cells + 1
  std::vector<uint32_t> order;    // sorted position -> point index
  std::vector<float> xs, ys, zs;  // sorted coordinates

  int coord(float v, float o, int n) const {
    const int c = static_cast<int>((v - o) * inv_cell);
    return std::clamp(c, 0, n - 1);
  }
  size_t index(int x, int y, int z) const {
    return (static_cast<size_t>(x) * ny + y) * static_cast<size_t>(nz) + z;
  }
};

struct Extent {
  Eigen::Vector3f min, max;
};

Extent extent_of(const std::vector<Eigen::Vector3f>& points) {
  Extent e{points.front(), points.front()};
  for (const Eigen::Vector3f& p : points) {
    e.min = e.min.cwiseMin(p);
    e.max = e.max.cwiseMax(p);
  }
  return e;
}

/// Cells per axis for a cell size; the product as a double (may be huge before capping).
double cell_counts(const Eigen::Vector3f& size, double cell, int n[3]) {
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(static_cast<double>(size[a]) / cell) + 1.0;
    n[a] = c > 1e9 ? 1000000000 : static_cast<int>(c);
    total *= c;
  }
  return total;
}

/// Grows `cell` until the grid has at most `cap` cells.
double capped_cell(const Eigen::Vector3f& size, double cell, double cap, int n[3]) {
  for (int guard = 0; guard < 64; ++guard) {
    const double total = cell_counts(size, cell, n);
    if (total <= cap) break;
    cell *= std::cbrt(total / cap) * 1.01;
  }
  return cell;
}

double max_cells(size_t n) {
  return 8.0 * static_cast<double>(n) + 1024.0;
}

/// Cell size about the k-th neighbour distance of a surface-like cloud: the surface area is
/// estimated from the occupied cells of a trial grid (coarse enough that cells hold a few
/// points), which gives the point density and so the radius of a disc holding k points.
double knn_cell_size(const std::vector<Eigen::Vector3f>& points, const Extent& e, int k) {
  const Eigen::Vector3f size = e.max - e.min;
  const double largest = size.maxCoeff();
  if (!(largest > 0.0)) return 1.0;  // all points coincide: one cell
  const double n = static_cast<double>(points.size());
  double volume = 1.0;
  for (int a = 0; a < 3; ++a) volume *= std::max(static_cast<double>(size[a]), largest * 1e-3);
  double t = std::cbrt(volume / n);
  int dims[3];
  std::vector<uint8_t> occupied;
  double occupied_count = 1.0;
  for (int round = 0; round < 24; ++round) {
    t = capped_cell(size, t, max_cells(points.size()), dims);
    occupied.assign(static_cast<size_t>(dims[0]) * dims[1] * dims[2], 0);
    size_t count = 0;
    const double inv = 1.0 / t;
    for (const Eigen::Vector3f& p : points) {
      int c[3];
      for (int a = 0; a < 3; ++a) {
        c[a] = std::clamp(static_cast<int>((p[a] - e.min[a]) * inv), 0, dims[a] - 1);
      }
      uint8_t& cell = occupied[(static_cast<size_t>(c[0]) * dims[1] + c[1]) * dims[2] + c[2]];
      count += cell == 0;
      cell = 1;
    }
    occupied_count = static_cast<double>(count);
    if (n >= 3.0 * occupied_count || t >= largest) break;
    t *= 2.0;
  }
  // A disc of radius r holds k points at density n / (occupied * t^2); 1.2 keeps the k-th
  // neighbour inside the shared 3x3x3 block for nearly every query (measured on tool clouds).
  return 1.2 * t * std::sqrt(static_cast<double>(k) * occupied_count / (M_PI * n));
}

Grid build_grid(const std::vector<Eigen::Vector3f>& points, const Extent& e, double cell) {
  Grid g;
  g.origin = e.min;
  const Eigen::Vector3f size = e.max - e.min;
  int dims[3] = {1, 1, 1};
  if (size.maxCoeff() > 0.0f) {
    cell = capped_cell(size, std::max(cell, static_cast<double>(size.maxCoeff()) * 1e-6),
                       max_cells(points.size()), dims);
  } else {
    cell = 1.0;
  }
  g.cell = static_cast<float>(cell);
  g.inv_cell = static_cast<float>(1.0 / cell);
  g.nx = dims[0];
  g.ny = dims[1];
  g.nz = dims[2];
  const size_t n = points.size();
  const size_t cells = static_cast<size_t>(g.nx) * g.ny * g.nz;
  g.start.assign(cells + 1, 0);
  std::vector<uint32_t> cell_of(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = points[i];
    cell_of[i] = static_cast<uint32_t>(g.index(g.coord(p.x(), g.origin.x(), g.nx),
                                               g.coord(p.y(), g.origin.y(), g.ny),
                                               g.coord(p.z(), g.origin.z(), g.nz)));
    ++g.start[cell_of[i] + 1];
  }
  for (size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  g.order.resize(n);
  g.xs.resize(n);
  g.ys.resize(n);
  g.zs.resize(n);
  std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t s = fill[cell_of[i]]++;
    g.order[s] = static_cast<uint32_t>(i);
    g.xs[s] = points[i].x();
    g.ys[s] = points[i].y();
    g.zs[s] = points[i].z();
  }
  return g;
}

/// A buffer of n values that is not zero-filled (every use writes before it reads).
template <class T>
struct Buffer {
  std::unique_ptr<T[]> data;
  explicit Buffer(size_t n = 0) : data(new T[n > 0 ? n : 1]) {}
  T& operator[](size_t i) { return data[i]; }
  const T& operator[](size_t i) const { return data[i]; }
  T* get() { return data.get(); }
};

/// Candidates gathered from a block of cells: coordinates and sorted positions.
struct Block {
  Buffer<float> x, y, z;
  Buffer<uint32_t> pos;
  size_t size = 0;
  // Faces of the block; infinite where the block reaches the grid's edge (nothing beyond).
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};

  explicit Block(size_t n) : x(n), y(n), z(n), pos(n) {}
  /// Distance from q to the nearest face beyond which points may lie, shrunk by a relative
  /// 1e-5 so that float rounding of cell assignment can never hide a nearer point.
  float margin(float qx, float qy, float qz) const {
    const float m =
        std::min({qx - lo[0], hi[0] - qx, qy - lo[1], hi[1] - qy, qz - lo[2], hi[2] - qz});
    return m * (1.0f - 1e-5f);
  }
  bool covers_grid() const {
    return lo[0] == -kInf && hi[0] == kInf && lo[1] == -kInf && hi[1] == kInf && lo[2] == -kInf &&
           hi[2] == kInf;
  }
};

/// Gathers the cells within `half` cells of (cx, cy, cz) (Chebyshev distance) into `b`.
void gather(const Grid& g, int cx, int cy, int cz, int half, Block& b) {
  const int x0 = std::max(cx - half, 0), x1 = std::min(cx + half, g.nx - 1);
  const int y0 = std::max(cy - half, 0), y1 = std::min(cy + half, g.ny - 1);
  const int z0 = std::max(cz - half, 0), z1 = std::min(cz + half, g.nz - 1);
  size_t m = 0;
  for (int x = x0; x <= x1; ++x) {
    for (int y = y0; y <= y1; ++y) {
      const uint32_t s = g.start[g.index(x, y, z0)];
      const uint32_t e = g.start[g.index(x, y, z1) + 1];
      const size_t len = e - s;
      std::memcpy(b.x.get() + m, g.xs.data() + s, len * sizeof(float));
      std::memcpy(b.y.get() + m, g.ys.data() + s, len * sizeof(float));
      std::memcpy(b.z.get() + m, g.zs.data() + s, len * sizeof(float));
      for (size_t j = 0; j < len; ++j) b.pos[m + j] = static_cast<uint32_t>(s + j);
      m += len;
    }
  }
  b.size = m;
  const int lo_cell[3] = {x0, y0, z0}, hi_cell[3] = {x1, y1, z1}, dims[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = lo_cell[a] > 0 ? g.origin[a] + static_cast<float>(lo_cell[a]) * g.cell : -kInf;
    b.hi[a] =
        hi_cell[a] < dims[a] - 1 ? g.origin[a] + static_cast<float>(hi_cell[a] + 1) * g.cell : kInf;
  }
}

/// Key of a candidate: its squared distance's bits (monotonic for non-negative floats) above
/// its block index, so keys are unique and order by distance, then by block index.
inline uint64_t make_key(float d2, uint32_t j) {
  uint32_t bits;
  std::memcpy(&bits, &d2, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | j;
}
inline float key_distance(uint64_t key) {
  const uint32_t bits = static_cast<uint32_t>(key >> 32);
  float d2;
  std::memcpy(&d2, &bits, sizeof d2);
  return d2;
}

/// Moves the k smallest keys of a[0..n) into a[0..k) (in no order); k <= n. Quickselect with a
/// branch-free Lomuto partition: tuned for the few dozen candidates a query keeps.
void select_smallest(uint64_t* a, size_t n, size_t k) {
  size_t lo = 0, hi = n;
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    const uint64_t x = a[lo], y = a[mid], z = a[hi - 1];
    const uint64_t median = std::max(std::min(x, y), std::min(std::max(x, y), z));
    if (median == x) {
      std::swap(a[lo], a[hi - 1]);
    } else if (median == y) {
      std::swap(a[mid], a[hi - 1]);
    }
    const uint64_t pivot = a[hi - 1];
    size_t store = lo;
    for (size_t i = lo; i + 1 < hi; ++i) {
      const uint64_t v = a[i];
      a[i] = a[store];
      a[store] = v;
      store += v < pivot ? 1 : 0;
    }
    std::swap(a[store], a[hi - 1]);
    // Now a[lo, store) < pivot = a[store] < a(store, hi).
    if (store == k || store + 1 == k) return;
    if (store < k) {
      lo = store + 1;
    } else {
      hi = store;
    }
  }
}

class GridKnn {
 public:
  GridKnn(const Grid& g, size_t k)
      : g_(g),
        k_(k),
        block_(g.order.size()),
        ring_(g.order.size()),
        d2_(g.order.size()),
        survivors_(g.order.size()),
        keys_(g.order.size()),
        index_(k),
        x_(k),
        y_(k),
        z_(k) {}

  void run(const NeighbourVisitor& visit) {
    Neighbourhood nb;
    nb.index = index_.get();
    nb.x = x_.get();
    nb.y = y_.get();
    nb.z = z_.get();
    nb.size = k_;
    for (int ix = 0; ix < g_.nx; ++ix) {
      for (int iy = 0; iy < g_.ny; ++iy) {
        for (int iz = 0; iz < g_.nz; ++iz) {
          const size_t c = g_.index(ix, iy, iz);
          const uint32_t first = g_.start[c], last = g_.start[c + 1];
          if (first == last) continue;
          gather(g_, ix, iy, iz, 1, block_);
          for (uint32_t s = first; s < last; ++s) {
            if (query_block(s)) {
              emit(block_);
            } else {
              emit(query_rings(s, ix, iy, iz));
            }
            nb.point = g_.order[s];
            visit(nb);
          }
        }
      }
    }
  }

 private:
  /// The k nearest from the shared block into keys_[0, k); false when they are not provably
  /// the true ones.
  bool query_block(uint32_t s) {
    const Block& b = block_;
    const size_t m = b.size;
    if (m < k_) return false;
    const float qx = g_.xs[s], qy = g_.ys[s], qz = g_.zs[s];
    float* d2 = d2_.get();
    const float* bx = b.x.data.get();
    const float* by = b.y.data.get();
    const float* bz = b.z.data.get();
    for (size_t j = 0; j < m; ++j) {  // vectorised
      const float dx = bx[j] - qx, dy = by[j] - qy, dz = bz[j] - qz;
      d2[j] = dx * dx + dy * dy + dz * dz;
    }
    // Keep the candidates under a threshold learnt from the previous query (neighbouring
    // queries have similar k-th distances), widening it until at least k pass.
    uint32_t* survivors = survivors_.get();
    size_t count = 0;
    float tau = tau_;
    for (int attempt = 0;; ++attempt) {
      count = 0;
      for (size_t j = 0; j < m; ++j) {  // branch-free compaction
        survivors[count] = static_cast<uint32_t>(j);
        count += d2[j] <= tau ? 1 : 0;
      }
      if (count >= k_) break;
      tau = attempt < 3 ? tau * 1.4f : kInf;
    }
    uint64_t* keys = keys_.get();
    for (size_t j = 0; j < count; ++j) keys[j] = make_key(d2[survivors[j]], survivors[j]);
    select_smallest(keys, count, k_);
    uint64_t worst = 0;
    for (size_t j = 0; j < k_; ++j) worst = std::max(worst, keys[j]);
    const float dk = key_distance(worst);
    tau_ = dk > 0.0f ? dk * 1.2f : kInf;
    const float margin = b.margin(qx, qy, qz);
    return dk <= margin * margin;
  }

  /// Exact search in blocks of growing size (rare: sparse regions and grid edges); the result
  /// in keys_[0, k) over the returned block.
  const Block& query_rings(uint32_t s, int ix, int iy, int iz) {
    const float qx = g_.xs[s], qy = g_.ys[s], qz = g_.zs[s];
    uint64_t* keys = keys_.get();
    for (int half = 2;; ++half) {
      gather(g_, ix, iy, iz, half, ring_);
      const size_t m = ring_.size;
      if (m < k_ && !ring_.covers_grid()) continue;
      for (size_t j = 0; j < m; ++j) {
        const float dx = ring_.x[j] - qx, dy = ring_.y[j] - qy, dz = ring_.z[j] - qz;
        keys[j] = make_key(dx * dx + dy * dy + dz * dz, static_cast<uint32_t>(j));
      }
      select_smallest(keys, m, k_);
      uint64_t worst = 0;
      for (size_t j = 0; j < k_; ++j) worst = std::max(worst, keys[j]);
      const float dk = key_distance(worst);
      const float margin = ring_.margin(qx, qy, qz);
      if (ring_.covers_grid() || dk <= margin * margin) return ring_;
    }
  }

  /// keys_[0, k) over block b -> the visited neighbourhood arrays.
  void emit(const Block& b) {
    for (size_t j = 0; j < k_; ++j) {
      const uint32_t c = static_cast<uint32_t>(keys_[j]);
      index_[j] = g_.order[b.pos[c]];
      x_[j] = b.x[c];
      y_[j] = b.y[c];
      z_[j] = b.z[c];
    }
  }

  const Grid& g_;
  size_t k_;
  Block block_, ring_;
  Buffer<float> d2_;
  Buffer<uint32_t> survivors_;
  Buffer<uint64_t> keys_;
  Buffer<uint32_t> index_;
  Buffer<float> x_, y_, z_;
  float tau_ = kInf;
};

void grid_radius(const Grid& g, float radius, const NeighbourVisitor& visit) {
  // The block must reach at least the radius past the query's cell (a little more, so float
  // rounding of the cell assignment cannot hide a point).
  const int half = std::max(1, static_cast<int>(std::ceil(radius * (1.0f + 1e-5f) / g.cell)));
  const float r2 = radius * radius;
  const size_t n = g.order.size();
  Block block(n);
  std::vector<uint32_t> index;
  std::vector<float> x, y, z;
  for (auto* v : {&x, &y, &z}) v->reserve(n);
  index.reserve(n);
  Neighbourhood nb;
  for (int ix = 0; ix < g.nx; ++ix) {
    for (int iy = 0; iy < g.ny; ++iy) {
      for (int iz = 0; iz < g.nz; ++iz) {
        const size_t c = g.index(ix, iy, iz);
        const uint32_t first = g.start[c], last = g.start[c + 1];
        if (first == last) continue;
        gather(g, ix, iy, iz, half, block);
        for (uint32_t s = first; s < last; ++s) {
          const float qx = g.xs[s], qy = g.ys[s], qz = g.zs[s];
          index.clear(), x.clear(), y.clear(), z.clear();
          for (size_t j = 0; j < block.size; ++j) {
            const float dx = block.x[j] - qx, dy = block.y[j] - qy, dz = block.z[j] - qz;
            if (dx * dx + dy * dy + dz * dz > r2) continue;
            index.push_back(g.order[block.pos[j]]);
            x.push_back(block.x[j]);
            y.push_back(block.y[j]);
            z.push_back(block.z[j]);
          }
          nb.point = g.order[s];
          nb.index = index.data();
          nb.x = x.data();
          nb.y = y.data();
          nb.z = z.data();
          nb.size = index.size();
          visit(nb);
        }
      }
    }
  }
}

/// Visits with the coordinates of the given indices gathered from the points.
class GatheringVisitor {
 public:
  GatheringVisitor(const std::vector<Eigen::Vector3f>& points, const NeighbourVisitor& visit)
      : points_(points), visit_(visit) {}
  void operator()(uint32_t point, const uint32_t* index, size_t count) {
    x_.resize(count), y_.resize(count), z_.resize(count);
    for (size_t j = 0; j < count; ++j) {
      const Eigen::Vector3f& p = points_[index[j]];
      x_[j] = p.x(), y_[j] = p.y(), z_[j] = p.z();
    }
    Neighbourhood nb;
    nb.point = point;
    nb.index = index;
    nb.x = x_.data();
    nb.y = y_.data();
    nb.z = z_.data();
    nb.size = count;
    visit_(nb);
  }

 private:
  const std::vector<Eigen::Vector3f>& points_;
  const NeighbourVisitor& visit_;
  std::vector<float> x_, y_, z_;
};

// ---------------------------------------------------------------------------------------------
// nanoflann k-d tree.
struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return points[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                        CloudAdaptor, 3, uint32_t>;

void kdtree_search(const std::vector<Eigen::Vector3f>& points, const NeighbourQuery& query,
                   const NeighbourVisitor& user_visit) {
  GatheringVisitor visit(points, user_visit);
  const CloudAdaptor adaptor{points};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const size_t n = points.size();
  if (query.kind == NeighbourQuery::Kind::kNearest) {
    const size_t k = std::min(static_cast<size_t>(query.k), n);
    std::vector<uint32_t> indices(k);
    std::vector<float> d2(k);
    for (size_t i = 0; i < n; ++i) {
      const size_t found = tree.knnSearch(points[i].data(), k, indices.data(), d2.data());
      visit(static_cast<uint32_t>(i), indices.data(), found);
    }
    return;
  }
  // nanoflann's radius is a squared distance and its test is strict (d2 < r2).
  const float r2 = std::nextafter(query.radius * query.radius, kInf);
  std::vector<std::pair<uint32_t, float>> matches;
  std::vector<uint32_t> indices;
  const nanoflann::SearchParams params(32, 0.0f, false);
  for (size_t i = 0; i < n; ++i) {
    matches.clear();
    tree.radiusSearch(points[i].data(), r2, matches, params);
    indices.clear();
    for (const auto& m : matches) indices.push_back(m.first);
    visit(static_cast<uint32_t>(i), indices.data(), indices.size());
  }
}

}  // namespace

bool parse_neighbour_backend(const std::string& name, NeighbourBackend* out) {
  if (name == "grid") {
    *out = NeighbourBackend::kGrid;
    return true;
  }
  if (name == "kdtree") {
    *out = NeighbourBackend::kKdTree;
    return true;
  }
  return false;
}

void for_each_neighbourhood(const std::vector<Eigen::Vector3f>& points, const NeighbourQuery& query,
                            NeighbourBackend backend, const NeighbourVisitor& visit) {
  const size_t n = points.size();
  if (n == 0) return;
  if (query.kind == NeighbourQuery::Kind::kNearest) {
    const size_t k = static_cast<size_t>(std::max(query.k, 1));
    if (k >= n) {  // every point's neighbourhood is the whole cloud
      std::vector<uint32_t> all(n);
      for (size_t i = 0; i < n; ++i) all[i] = static_cast<uint32_t>(i);
      GatheringVisitor gathering(points, visit);
      for (size_t i = 0; i < n; ++i) gathering(static_cast<uint32_t>(i), all.data(), n);
      return;
    }
    if (backend == NeighbourBackend::kKdTree) {
      NeighbourQuery q = query;
      q.k = static_cast<int>(k);
      kdtree_search(points, q, visit);
      return;
    }
    const Extent e = extent_of(points);
    const Grid g = build_grid(points, e, knn_cell_size(points, e, static_cast<int>(k)));
    GridKnn(g, k).run(visit);
    return;
  }
  if (backend == NeighbourBackend::kKdTree) {
    kdtree_search(points, query, visit);
    return;
  }
  const Extent e = extent_of(points);
  // Cells of about half the radius: a 5x5x5 block holds fewer candidates than 3x3x3 of radius.
  const Grid g = build_grid(points, e, std::max(query.radius, 1e-9f) * 0.50005);
  grid_radius(g, std::max(query.radius, 0.0f), visit);
}

}  // namespace affordflow
