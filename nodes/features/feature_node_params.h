// Parameter groups shared by the feature node adapters (normal estimation, OMS-EGI spec).
// Adapter-only: includes engine headers; algorithms never include this.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/params.h"
#include "affordflow/types/record.h"
#include "features/normals.h"
#include "features/omsegi.h"

namespace affordflow::feature_nodes {

struct NormalParams {
  std::string neighbourhood = "knn";
  int64_t k = 20;
  double radius = 0.05;
  std::vector<double> viewpoint = {0.0, 0.0, 0.0};
  std::string search = "grid";

  template <class V>
  void visit(V& v) {
    v("neighbourhood", neighbourhood,
      "normals: from the k nearest neighbours (knn) or from all points within radius",
      one_of({"knn", "radius"}));
    v("k", k, "normals: neighbours per point for knn, the point itself included", range(1, 100000));
    v("radius", radius, "normals: neighbourhood radius for radius, metres", range(1e-6, 100.0));
    v("viewpoint", viewpoint,
      "normals: flipped to point towards this [x, y, z], metres, in the cloud's frame (default "
      "the frame origin: the hand)",
      list_size(3, 3));
    v("search", search,
      "normals: neighbour search, a uniform grid (fast) or nanoflann's k-d tree (same result)",
      one_of({"grid", "kdtree"}));
  }

  NormalOptions options() const {
    NormalOptions o;
    o.neighbours.kind =
        neighbourhood == "radius" ? NeighbourQuery::Kind::kRadius : NeighbourQuery::Kind::kNearest;
    o.neighbours.k = static_cast<int>(k);
    o.neighbours.radius = static_cast<float>(radius);
    if (viewpoint.size() == 3) {
      o.viewpoint =
          Eigen::Vector3f(static_cast<float>(viewpoint[0]), static_cast<float>(viewpoint[1]),
                          static_cast<float>(viewpoint[2]));
    }
    parse_neighbour_backend(search, &o.backend);
    return o;
  }
};

/// preset BALAN | OCCUP | EGI | custom; depth and bins only with custom (-1 = from the preset).
struct OmsEgiParams {
  std::string preset = "BALAN";
  int64_t depth = -1;
  int64_t bins = -1;

  template <class V>
  void visit(V& v) {
    v("preset", preset,
      "OMS-EGI setting: BALAN (D=2, N=2, 296 values), OCCUP (D=3, N=1, 293), EGI (D=0, N=6, "
      "216), or custom (give depth and bins)",
      one_of({"BALAN", "OCCUP", "EGI", "custom"}));
    v("depth", depth, "D, octree levels below the whole box (with preset custom; -1: unset)",
      range(-1, kOmsEgiMaxDepth));
    v("bins", bins, "N, bins per normal component (with preset custom; -1: unset)",
      range(-1, kOmsEgiMaxBins));
  }

  /// "" and the spec, or what is wrong.
  std::string spec(OmsEgiSpec* out) const {
    if (preset != "custom") {
      if (depth >= 0 || bins >= 0) {
        return "depth and bins are set by preset " + preset +
               "; remove them, or use preset: custom";
      }
      omsegi_preset(preset, out);
      return "";
    }
    if (depth < 0 || bins < 1) return "preset custom needs depth (>= 0) and bins (>= 1)";
    out->depth = static_cast<int>(depth);
    out->bins = static_cast<int>(bins);
    return check_omsegi_spec(*out);
  }
};

/// A one-row Record of counts, for the nodes' optional stats outputs.
inline std::shared_ptr<Record> count_record(
    const std::shared_ptr<const std::vector<std::string>>& columns,
    const std::vector<int64_t>& values) {
  auto r = std::make_shared<Record>();
  r->columns = columns;
  for (int64_t v : values) r->values.emplace_back(v);
  return r;
}

}  // namespace affordflow::feature_nodes
