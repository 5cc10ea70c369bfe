// omsegi / omsegi_canonical / omsegi_augment: OMS-EGI descriptors of tool clouds (omsegi.h).
//
//   omsegi            in: cloud (PointCloud @hand)   out: features (FeatureVector), stats (Record)
//   omsegi_canonical  in: cloud (PointCloud @tool)   out: features, stats
//   omsegi_augment    in: cloud (PointCloud @hand)   out: features (K per cloud), stats
//   params: preset | depth, bins; neighbourhood, k, radius, viewpoint, search (normal estimation
//   when the cloud has none); omsegi_augment also samples, max_deg, seed, include_original.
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
#include "features/augment.h"
#include "features/feature_node_params.h"
#include "features/omsegi.h"

namespace affordflow {
namespace {

using feature_nodes::count_record;
using feature_nodes::NormalParams;
using feature_nodes::OmsEgiParams;

struct OmsEgiNodeParams {
  OmsEgiParams omsegi;
  NormalParams normals;

  template <class V>
  void visit(V& v) {
    omsegi.visit(v);
    normals.visit(v);
  }
  std::string validate() const {
    OmsEgiSpec spec;
    return omsegi.spec(&spec);
  }
};

const char* kStatsDoc =
    "one row per cloud: points (used), dropped_non_finite, normals_estimated (0/1), "
    "degenerate_normals";

std::shared_ptr<const std::vector<std::string>> stats_columns() {
  static const auto columns =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
          "points", "dropped_non_finite", "normals_estimated", "degenerate_normals"});
  return columns;
}

std::shared_ptr<Record> stats_of(const PreparedCloud& c) {
  return count_record(
      stats_columns(),
      {static_cast<int64_t>(c.points.size()), static_cast<int64_t>(c.dropped_non_finite),
       c.normals_estimated ? 1 : 0, static_cast<int64_t>(c.degenerate_normals)});
}

/// What the OMS-EGI nodes share: the spec, names, normal options.
class OmsEgiBase : public Node {
 public:
  struct Ports {
    InputPort<PointCloud> cloud;
    OutputPort<FeatureVector> features;
    OutputPort<Record> stats;
  };

 protected:
  OmsEgiBase(const OmsEgiParams& omsegi, const NormalParams& normals, OmsEgiVariant variant,
             Ports ports)
      : ports_(ports), variant_(variant), normals_(normals.options()) {
    omsegi.spec(&spec_);  // checked by validate() before the node is built
    descriptor_ = omsegi_descriptor(spec_, variant);
    names_ = std::make_shared<const std::vector<std::string>>(omsegi_value_names(spec_));
  }

  static Ports declare_ports(NodeDecl& d, const char* frame, const char* features_doc) {
    d.category("features");
    return {
        d.input<PointCloud>("cloud", std::string("tool cloud in frame '") + frame +
                                         "', metres; its normals are used when it has them, else "
                                         "estimated")
            .frame(frame),
        d.output<FeatureVector>("features", features_doc), d.output<Record>("stats", kStatsDoc)};
  }

  Status prepare(ProcessContext& ctx, PreparedCloud* out) const {
    *out = prepare_cloud(ctx.get(ports_.cloud), omsegi_frame(variant_), normals_);
    if (!out->error.empty()) return Status::Error(kind() + ": " + out->error);
    return Status::Ok();
  }

  std::shared_ptr<FeatureVector> vector_of(const PreparedCloud& c) const {
    auto f = std::make_shared<FeatureVector>();
    f->descriptor = descriptor_;
    f->names = names_;
    omsegi_histograms(c.points, c.normals, spec_, f->values);
    return f;
  }

  std::string kind() const { return descriptor_; }

  Ports ports_;
  OmsEgiVariant variant_;
  OmsEgiSpec spec_;
  NormalOptions normals_;
  std::string descriptor_;
  std::shared_ptr<const std::vector<std::string>> names_;
};

class OmsEgiNode : public OmsEgiBase {
 public:
  static constexpr const char* kType = "omsegi";
  using Params = OmsEgiNodeParams;

  static Ports declare(NodeDecl& d, const Params&) {
    d.doc(
        "OMS-EGI of the oriented tool model (the cloud as held, hand frame): voxel-wise normal "
        "histograms over octree levels of the tight bounding box, effector half only "
        "(omsegi.h has the exact definition and value order).");
    return declare_ports(d, "hand",
                         "descriptor 'omsegi:<preset>' (or 'omsegi:D<d>N<n>'), named values");
  }

  OmsEgiNode(const Params& p, Ports ports)
      : OmsEgiBase(p.omsegi, p.normals, OmsEgiVariant::kOriented, ports) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.cloud)) return Status::Ok();
    PreparedCloud c;
    if (Status s = prepare(ctx, &c); !s.ok()) return s;
    ctx.emit(ports_.features, vector_of(c));
    ctx.emit(ports_.stats, stats_of(c));
    return Status::Ok();
  }
};

class OmsEgiCanonicalNode : public OmsEgiBase {
 public:
  static constexpr const char* kType = "omsegi_canonical";
  using Params = OmsEgiNodeParams;

  static Ports declare(NodeDecl& d, const Params&) {
    d.doc(
        "OMS-EGI of the canonical tool model: the tool's cloud in its own base frame (frame "
        "'tool', pose P = I, as canonization outputs it), computed exactly like omsegi with the "
        "tool frame's axes in place of the hand's.");
    return declare_ports(d, "tool", "descriptor 'omsegi:<preset>:canonical', named values");
  }

  OmsEgiCanonicalNode(const Params& p, Ports ports)
      : OmsEgiBase(p.omsegi, p.normals, OmsEgiVariant::kCanonical, ports) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.cloud)) return Status::Ok();
    PreparedCloud c;
    if (Status s = prepare(ctx, &c); !s.ok()) return s;
    ctx.emit(ports_.features, vector_of(c));
    ctx.emit(ports_.stats, stats_of(c));
    return Status::Ok();
  }
};

struct OmsEgiAugmentParams {
  OmsEgiParams omsegi;
  NormalParams normals;
  int64_t samples = 30;
  double max_deg = 3.0;
  int64_t seed = 0;
  int64_t stream = 0;
  bool include_original = false;

  template <class V>
  void visit(V& v) {
    omsegi.visit(v);
    normals.visit(v);
    v("samples", samples, "K: jittered vectors per tool-pose", range(1, 100000));
    v("max_deg", max_deg, "each rotation angle (about hand x, y, z) is uniform in +/- max_deg",
      range(0.0, 180.0));
    v("seed", seed, "random seed; with the packet timestamp it fixes every rotation", at_least(0));
    v("stream", stream,
      "independent rotation streams of one seed: nodes with the same seed and different streams "
      "draw different rotations (e.g. 0 for augmentation, 1 for per-trial observation noise)",
      at_least(0));
    v("include_original", include_original,
      "also emit the unrotated vector first (K + 1 vectors per tool-pose)");
  }
  std::string validate() const {
    OmsEgiSpec spec;
    return omsegi.spec(&spec);
  }
};

class OmsEgiAugmentNode : public OmsEgiBase {
 public:
  static constexpr const char* kType = "omsegi_augment";
  using Params = OmsEgiAugmentParams;

  static Ports declare(NodeDecl& d, const Params&) {
    d.doc(
        "Data augmentation: K OMS-EGI vectors per tool-pose from small random rotations of the "
        "oriented model about the hand origin (default 30 within +/- 3 deg, as the thesis's "
        "code); normals are estimated once and rotated with the points. Every vector carries "
        "the cloud's timestamp; the rotations depend only on seed and timestamp (augment.h).");
    return declare_ports(d, "hand",
                         "K (or K + 1) vectors per cloud, descriptor as omsegi, same timestamp");
  }

  OmsEgiAugmentNode(const Params& p, Ports ports)
      : OmsEgiBase(p.omsegi, p.normals, OmsEgiVariant::kOriented, ports),
        jitter_{static_cast<int>(p.samples), p.max_deg,
                static_cast<uint64_t>(p.seed) +
                    static_cast<uint64_t>(p.stream) * 0x9E3779B97F4A7C15ull},
        include_original_(p.include_original) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.cloud)) return Status::Ok();
    PreparedCloud c;
    if (Status s = prepare(ctx, &c); !s.ok()) return s;
    if (include_original_) ctx.emit(ports_.features, vector_of(c));
    PreparedCloud rotated;
    for (const Eigen::Matrix3f& r :
         jitter_rotations(jitter_, static_cast<uint64_t>(ctx.timestamp()))) {
      rotate_vectors(c.points, r, rotated.points);
      rotate_vectors(c.normals, r, rotated.normals);
      ctx.emit(ports_.features, vector_of(rotated));
    }
    ctx.emit(ports_.stats, stats_of(c));
    return Status::Ok();
  }

 private:
  JitterOptions jitter_;
  bool include_original_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(OmsEgiNode);
AFFORDFLOW_REGISTER_NODE(OmsEgiCanonicalNode);
AFFORDFLOW_REGISTER_NODE(OmsEgiAugmentNode);

}  // namespace affordflow
