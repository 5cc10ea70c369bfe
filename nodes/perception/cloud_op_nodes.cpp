// crop_box / scale_cloud / cloud_stats: nodes over the plain algorithms of cloud_ops.h.
#include <Eigen/Core>
#include <charconv>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "perception/cloud_ops.h"

namespace affordflow {
namespace {

struct CropBoxParams {
  std::vector<double> min = {0.0, -0.3, -0.15};
  std::vector<double> max = {0.35, 0.0, 0.15};

  template <class V>
  void visit(V& v) {
    v("min", min, "box corner [x, y, z], metres, in the cloud's frame (inclusive)",
      list_size(3, 3));
    v("max", max, "box corner [x, y, z], metres, in the cloud's frame (inclusive)",
      list_size(3, 3));
  }

  std::string validate() const {
    if (min.size() != 3 || max.size() != 3) return "min and max must each have 3 values";
    const char* axes[3] = {"x", "y", "z"};
    for (size_t i = 0; i < 3; ++i) {
      if (!(min[i] < max[i])) {
        return std::string("min must be below max on every axis; on ") + axes[i] + " min is " +
               std::to_string(min[i]) + " and max is " + std::to_string(max[i]);
      }
    }
    return "";
  }
};

Eigen::Vector3f to_vector(const std::vector<double>& v) {
  return Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]),
                         static_cast<float>(v[2]));
}

/// The double whose shortest text equals the float's shortest text (0.1f -> 0.1, not
/// 0.10000000149011612), so tables show the values the cloud holds.
double float_as_written(float f) {
  char buf[32];
  auto end = std::to_chars(buf, buf + sizeof buf, f).ptr;
  double d = 0;
  std::from_chars(buf, end, d);
  return d;
}

class CropBox : public Node {
 public:
  static constexpr const char* kType = "crop_box";
  using Params = CropBoxParams;

  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<PointCloud> out;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception");
    d.doc(
        "Keeps the points of a hand-frame cloud inside an axis-aligned box (inclusive bounds), "
        "with their normals and colours; the default box is the thesis's tool crop box.");
    return {
        d.input<PointCloud>("in", "cloud to crop, in the hand frame").frame("hand"),
        d.output<PointCloud>("out", "the points inside the box, same frame").same_type_as("in")};
  }

  CropBox(const Params& p, Ports ports)
      : ports_(ports), min_(to_vector(p.min)), max_(to_vector(p.max)) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    ctx.emit(ports_.out, std::make_shared<PointCloud>(crop_box(ctx.get(ports_.in), min_, max_)));
    return Status::Ok();
  }

 private:
  Ports ports_;
  Eigen::Vector3f min_;
  Eigen::Vector3f max_;
};

struct ScaleCloudParams {
  double factor = 1.0;

  template <class V>
  void visit(V& v) {
    v("factor", factor, "multiplier applied to every coordinate (normals unchanged)",
      range(1e-6, 1e6));
  }
};

class ScaleCloud : public Node {
 public:
  static constexpr const char* kType = "scale_cloud";
  using Params = ScaleCloudParams;

  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<PointCloud> out;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception");
    d.doc(
        "Multiplies every coordinate by a factor (about the frame origin); normals and "
        "colours unchanged.");
    return {d.input<PointCloud>("in", "cloud to scale"),
            d.output<PointCloud>("out", "scaled cloud, same frame").same_type_as("in")};
  }

  ScaleCloud(const Params& p, Ports ports) : ports_(ports), factor_(static_cast<float>(p.factor)) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    ctx.emit(ports_.out, std::make_shared<PointCloud>(scale_cloud(ctx.get(ports_.in), factor_)));
    return Status::Ok();
  }

 private:
  Ports ports_;
  float factor_;
};

class CloudStatsNode : public Node {
 public:
  static constexpr const char* kType = "cloud_stats";
  using Params = NoParams;

  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<Record> stats;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception");
    d.doc(
        "Point count, bounding box and centroid of every cloud (metres, in its frame); all "
        "zeros for an empty cloud.");
    return {d.input<PointCloud>("in", "cloud to measure"),
            d.output<Record>("stats",
                             "columns points, min_x, min_y, min_z, max_x, max_y, max_z, "
                             "centroid_x, centroid_y, centroid_z")};
  }

  CloudStatsNode(const Params&, Ports ports)
      : ports_(ports),
        columns_(std::make_shared<const std::vector<std::string>>(
            std::vector<std::string>{"points", "min_x", "min_y", "min_z", "max_x", "max_y", "max_z",
                                     "centroid_x", "centroid_y", "centroid_z"})) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    const CloudStats s = cloud_stats(ctx.get(ports_.in));
    auto record = std::make_shared<Record>();
    record->columns = columns_;
    record->values.reserve(columns_->size());
    record->values.emplace_back(static_cast<int64_t>(s.points));
    for (const Eigen::Vector3f* v : {&s.min, &s.max, &s.centroid}) {
      for (int k = 0; k < 3; ++k) record->values.emplace_back(float_as_written((*v)[k]));
    }
    ctx.emit(ports_.stats, std::move(record));
    return Status::Ok();
  }

 private:
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(CropBox);
AFFORDFLOW_REGISTER_NODE(ScaleCloud);
AFFORDFLOW_REGISTER_NODE(CloudStatsNode);

}  // namespace affordflow
