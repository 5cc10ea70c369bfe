// estimate_normals / feature_scaler / feature_to_record.
//
//   estimate_normals   in: in (PointCloud, any frame)  out: out (PointCloud +normals), stats
//   feature_scaler     in: train (FeatureVector, collect), test (FeatureVector, collect, optional)
//                      out: train_scaled, test_scaled (FeatureVector), stats (Record per feature)
//   feature_to_record  in: features (FeatureVector)    out: record (Record)
#include <charconv>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "features/feature_node_params.h"
#include "features/feature_scaler.h"
#include "features/normals.h"

namespace affordflow {
namespace {

using feature_nodes::count_record;
using feature_nodes::NormalParams;

struct EstimateNormalsParams {
  NormalParams normals;
  bool recompute = false;

  template <class V>
  void visit(V& v) {
    normals.visit(v);
    v("recompute", recompute,
      "when the cloud already has normals: keep them as given (false) or estimate anew (true)");
  }
};

class EstimateNormals : public Node {
 public:
  static constexpr const char* kType = "estimate_normals";
  using Params = EstimateNormalsParams;

  struct Ports {
    InputPort<PointCloud> in;
    OutputPort<PointCloud> out;
    OutputPort<Record> stats;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("features");
    d.doc(
        "Unit surface normals from the k nearest neighbours (default 20) or a radius, by the "
        "smallest eigenvector of the neighbourhood covariance, flipped towards the viewpoint "
        "(default the frame origin: the hand). Points with NaN/inf coordinates are dropped and "
        "counted. A cloud that has normals passes unchanged unless recompute is set.");
    return {d.input<PointCloud>("in", "points, metres, any frame"),
            d.output<PointCloud>("out", "the finite points with normals (and rgb), same frame")
                .same_type_as("in")
                .fields({"normals"}),
            d.output<Record>("stats",
                             "one row per cloud: points, dropped_non_finite, degenerate (normals "
                             "set to point at the viewpoint: fewer than 3 neighbours or no "
                             "plane), estimated (0/1)")};
  }

  EstimateNormals(const Params& p, Ports ports)
      : options_(p.normals.options()), p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.in)) return Status::Ok();
    const PointCloud& in = ctx.get(ports_.in);
    static const auto columns = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"points", "dropped_non_finite", "degenerate", "estimated"});
    if (in.has_normals() && !p_.recompute) {
      size_t non_finite = 0;
      for (size_t i = 0; i < in.size(); ++i)
        non_finite += (in.points[i].allFinite() && in.normals[i].allFinite()) ? 0 : 1;
      if (non_finite == 0) {
        ctx.emit(ports_.out, ctx.packet(ports_.in));  // the same shared cloud: no copy
      } else {
        auto out = std::make_shared<PointCloud>();
        out->frame = in.frame;
        for (size_t i = 0; i < in.size(); ++i) {
          if (!in.points[i].allFinite() || !in.normals[i].allFinite()) continue;
          out->points.push_back(in.points[i]);
          out->normals.push_back(in.normals[i]);
          if (in.has_colors()) out->rgb.push_back(in.rgb[i]);
        }
        ctx.emit(ports_.out, std::move(out));
      }
      ctx.emit(ports_.stats, count_record(columns, {static_cast<int64_t>(in.size() - non_finite),
                                                    static_cast<int64_t>(non_finite), 0, 0}));
      return Status::Ok();
    }
    NormalEstimate e = estimate_cloud_normals(in, options_);
    if (e.cloud.empty()) {
      return Status::Error(in.empty() ? "cloud has no points"
                                      : "all " + std::to_string(in.size()) +
                                            " points have non-finite coordinates");
    }
    const int64_t points = static_cast<int64_t>(e.cloud.size());
    ctx.emit(ports_.out, std::make_shared<PointCloud>(std::move(e.cloud)));
    ctx.emit(ports_.stats,
             count_record(columns, {points, static_cast<int64_t>(e.dropped_non_finite),
                                    static_cast<int64_t>(e.degenerate), 1}));
    return Status::Ok();
  }

 private:
  NormalOptions options_;
  Params p_;
  Ports ports_;
};

struct FeatureScalerParams {
  std::string scale_by = "std";

  template <class V>
  void visit(V& v) {
    v("scale_by", scale_by,
      "divide (x - training mean) by the training standard deviation (std, the usual z-score) "
      "or by the training variance (variance, as the thesis's text says); zero spread -> 1",
      one_of({"std", "variance"}));
  }
};

class FeatureScalerNode : public Node {
 public:
  static constexpr const char* kType = "feature_scaler";
  using Params = FeatureScalerParams;

  struct Ports {
    InputPort<FeatureVector> train;
    InputPort<FeatureVector> test;
    OutputPort<FeatureVector> train_scaled;
    OutputPort<FeatureVector> test_scaled;
    OutputPort<Record> stats;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("features");
    d.doc(
        "Per-feature standardisation fitted on the training vectors only, then applied to the "
        "training and the test vectors alike, so test data never leaks into the statistics "
        "(population statistics, double precision). Runs once both streams have ended.");
    return {d.input<FeatureVector>("train",
                                   "training vectors (one length); the statistics' only source")
                .make_collect(),
            d.input<FeatureVector>("test", "vectors to scale with the training statistics")
                .make_collect()
                .make_optional(),
            d.output<FeatureVector>("train_scaled", "the training vectors scaled, same timestamps"),
            d.output<FeatureVector>("test_scaled", "the test vectors scaled, same timestamps"),
            d.output<Record>("stats", "one row per feature: feature, mean, scale")};
  }

  FeatureScalerNode(const Params& p, Ports ports) : ports_(ports) {
    parse_scale_by(p.scale_by, &by_);
  }

  Status process(ProcessContext& ctx) override {
    const std::vector<Packet>& train = ctx.collected(ports_.train);
    std::vector<const std::vector<float>*> rows;
    rows.reserve(train.size());
    for (const Packet& p : train) rows.push_back(&p.get<FeatureVector>().values);
    ScalerFit fit = fit_feature_scaler(rows, by_);
    if (!fit.error.empty()) return Status::Error("feature_scaler: " + fit.error);
    if (Status s = scale_all(ctx, train, fit.scaler, ports_.train_scaled, "training"); !s.ok())
      return s;
    if (Status s =
            scale_all(ctx, ctx.collected(ports_.test), fit.scaler, ports_.test_scaled, "test");
        !s.ok())
      return s;
    static const auto columns = std::make_shared<const std::vector<std::string>>(
        std::vector<std::string>{"feature", "mean", "scale"});
    const auto& first = train.front().get<FeatureVector>();
    for (size_t j = 0; j < fit.scaler.mean.size(); ++j) {
      auto r = std::make_shared<Record>();
      r->columns = columns;
      r->values.emplace_back(first.names && j < first.names->size() ? (*first.names)[j]
                                                                    : std::to_string(j));
      r->values.emplace_back(fit.scaler.mean[j]);
      r->values.emplace_back(fit.scaler.scale[j]);
      ctx.emit(ports_.stats, std::move(r), static_cast<int64_t>(j));
    }
    return Status::Ok();
  }

 private:
  static Status scale_all(ProcessContext& ctx, const std::vector<Packet>& packets,
                          const FeatureScaler& scaler, OutputPort<FeatureVector> port,
                          const char* what) {
    for (size_t i = 0; i < packets.size(); ++i) {
      const FeatureVector& in = packets[i].get<FeatureVector>();
      std::string error;
      auto out = std::make_shared<FeatureVector>();
      out->descriptor = in.descriptor;
      out->names = in.names;
      out->values = apply_feature_scaler(scaler, in.values, &error);
      if (!error.empty()) {
        return Status::Error(std::string("feature_scaler: ") + what + " vector " +
                             std::to_string(i) + ": " + error);
      }
      ctx.emit(port, std::move(out), packets[i].timestamp_ns);
    }
    return Status::Ok();
  }

  Ports ports_;
  ScaleBy by_ = ScaleBy::kStd;
};

struct FeatureToRecordParams {
  bool descriptor_column = true;

  template <class V>
  void visit(V& v) {
    v("descriptor_column", descriptor_column,
      "start every row with a 'descriptor' column holding the vector's descriptor");
  }
};

/// The double whose shortest text is the float's shortest text (0.1f -> 0.1).
double float_as_written(float f) {
  char buf[32];
  auto end = std::to_chars(buf, buf + sizeof buf, f).ptr;
  double d = 0;
  std::from_chars(buf, end, d);
  return d;
}

class FeatureToRecord : public Node {
 public:
  static constexpr const char* kType = "feature_to_record";
  using Params = FeatureToRecordParams;

  struct Ports {
    InputPort<FeatureVector> features;
    OutputPort<Record> record;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("features");
    d.doc(
        "A feature vector as a table row (for csv_sink/json_sink): one column per value, named "
        "by the vector's names (else v0, v1, ...). Every vector of a stream must have the first "
        "one's length.");
    return {d.input<FeatureVector>("features", "vectors to tabulate"),
            d.output<Record>("record", "[descriptor,] one double column per value")};
  }

  FeatureToRecord(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.features)) return Status::Ok();
    const FeatureVector& f = ctx.get(ports_.features);
    if (!columns_) {
      std::vector<std::string> c;
      if (p_.descriptor_column) c.push_back("descriptor");
      for (size_t i = 0; i < f.values.size(); ++i)
        c.push_back(f.names && i < f.names->size() ? (*f.names)[i] : "v" + std::to_string(i));
      columns_ = std::make_shared<const std::vector<std::string>>(std::move(c));
      length_ = f.values.size();
    }
    if (f.values.size() != length_) {
      return Status::Error("feature_to_record: vector has " + std::to_string(f.values.size()) +
                           " values; the stream's first had " + std::to_string(length_));
    }
    auto r = std::make_shared<Record>();
    r->columns = columns_;
    r->values.reserve(columns_->size());
    if (p_.descriptor_column) r->values.emplace_back(f.descriptor);
    for (float v : f.values) r->values.emplace_back(float_as_written(v));
    ctx.emit(ports_.record, std::move(r));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  size_t length_ = 0;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(EstimateNormals);
AFFORDFLOW_REGISTER_NODE(FeatureScalerNode);
AFFORDFLOW_REGISTER_NODE(FeatureToRecord);

}  // namespace affordflow
