// Neighbourhoods of every point of a cloud: its k nearest points, or all points within a radius.
// Coordinates in metres, any frame. Exact: the neighbour sets equal a brute-force search (up to
// the choice among points at exactly the k-th distance).
//
// Two backends:
// - kGrid (default): a uniform grid whose cell size is chosen from the cloud's density (about the
//   k-th neighbour distance); all points of a cell share one 3x3x3-cell candidate block, and a
//   query whose k-th distance reaches past that block falls back to a growing exact ring search.
//   For all-points k-nearest on tool-sized clouds about 4x faster than nanoflann (bench_features).
// - kKdTree: nanoflann's k-d tree (the reference the grid is tested against).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace affordflow {

enum class NeighbourBackend { kGrid, kKdTree };

struct NeighbourQuery {
  enum class Kind { kNearest, kRadius };
  Kind kind = Kind::kNearest;
  int k = 20;            ///< kNearest: neighbours per point, the point itself included (>= 1)
  float radius = 0.05f;  ///< kRadius: metres, inclusive (d <= radius); the point itself included
};

/// "grid" / "kdtree" <-> backend; false for an unknown name.
bool parse_neighbour_backend(const std::string& name, NeighbourBackend* out);

/// One point's neighbourhood (the point itself included, in no particular order): indices into
/// the searched points and, for speed, the same points' coordinates. Valid during the visit only.
struct Neighbourhood {
  uint32_t point = 0;               ///< the query point's index
  const uint32_t* index = nullptr;  ///< size() neighbour indices
  const float* x = nullptr;         ///< their coordinates, metres
  const float* y = nullptr;
  const float* z = nullptr;
  size_t size = 0;
};

using NeighbourVisitor = std::function<void(const Neighbourhood&)>;

/// Visits every point's neighbourhood, in an unspecified order. Every point must be finite.
/// kNearest with k > size() gives every point all points. Deterministic for a given input.
void for_each_neighbourhood(const std::vector<Eigen::Vector3f>& points, const NeighbourQuery& query,
                            NeighbourBackend backend, const NeighbourVisitor& visit);

}  // namespace affordflow
