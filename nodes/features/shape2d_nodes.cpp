// shape2d: the 75 2D shape features of a tool mask (shape2d.h).
//
//   in:  mask (Image, gray 8-bit), anchors (Record, optional: tip_u, tip_v, hand_u, hand_v)
//   out: features (FeatureVector "shape2d", 75 named values), normalised (Image: the mask the
//        features were computed on)
//   params: threshold, min_defect_depth_px, signature_samples, perimeter_tolerance_px,
//           signature_smoothing_px, crop_fraction
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/record.h"
#include "features/shape2d.h"

namespace affordflow {
namespace {

struct Shape2dParams {
  int64_t threshold = 128;
  double min_defect_depth_px = 1.0;
  int64_t signature_samples = 128;
  double perimeter_tolerance_px = 1.0;
  double signature_smoothing_px = 2.0;
  double crop_fraction = 0.75;

  template <class V>
  void visit(V& v) {
    v("threshold", threshold, "foreground pixels: gray value >= threshold", range(1, 255));
    v("min_defect_depth_px", min_defect_depth_px,
      "convexity defects shallower than this (pixels) are ignored", range(0.0, 1e6));
    v("signature_samples", signature_samples,
      "M: contour samples for the angle and centroid-distance signatures (power of two)",
      range(16, 4096));
    v("perimeter_tolerance_px", perimeter_tolerance_px,
      "Douglas-Peucker tolerance (pixels) of the contour whose length is the perimeter",
      range(0.0, 100.0));
    v("signature_smoothing_px", signature_smoothing_px,
      "Gaussian sigma (contour points ~ pixels) smoothing the contour before the angle and "
      "centroid-distance signatures (removes the pixel staircase)",
      range(0.0, 100.0));
    v("crop_fraction", crop_fraction,
      "with anchors: keep the rows from the top to this fraction of the tip-hand distance "
      "below the tooltip (the thesis: about 3/4)",
      range(0.01, 1.0));
  }

  Shape2dOptions options() const {
    Shape2dOptions o;
    o.threshold = static_cast<int>(threshold);
    o.min_defect_depth_px = min_defect_depth_px;
    o.signature_samples = static_cast<int>(signature_samples);
    o.perimeter_tolerance_px = perimeter_tolerance_px;
    o.signature_smoothing_px = signature_smoothing_px;
    return o;
  }
  std::string validate() const { return check_shape2d_options(options()); }
};

/// A numeric column of a record, or an error naming it.
Status column_value(const Record& r, const char* name, double* out) {
  const int i = r.column_index(name);
  if (i < 0)
    return Status::Error(std::string("shape2d: anchors record has no column '") + name + "'");
  if (!record_number(r.values[static_cast<size_t>(i)], out)) {
    return Status::Error(std::string("shape2d: anchors column '") + name + "' is not a number");
  }
  return Status::Ok();
}

class Shape2dNode : public Node {
 public:
  static constexpr const char* kType = "shape2d";
  using Params = Shape2dParams;

  struct Ports {
    InputPort<Image> mask;
    InputPort<Record> anchors;
    OutputPort<FeatureVector> features;
    OutputPort<Image> normalised;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("features");
    d.doc(
        "The thesis's 75 2D shape features (hull, convexity defects, skeleton, moments, shape "
        "descriptors, angle and centroid-distance signatures) of the largest blob of a tool "
        "mask. With anchors (the tooltip's and the hand's image positions), the mask is first "
        "rotated so the tooltip is straight above the hand and cropped crop_fraction of the way "
        "from the tooltip to the hand. Scale features by training statistics with "
        "feature_scaler.");
    return {d.input<Image>("mask", "gray 8-bit tool mask (foreground >= threshold)"),
            d.input<Record>("anchors",
                            "columns tip_u, tip_v, hand_u, hand_v: tooltip and hand in the mask, "
                            "pixels")
                .make_optional(),
            d.output<FeatureVector>("features", "descriptor 'shape2d', 75 named values"),
            d.output<Image>("normalised", "the (rotated and cropped) mask the features describe")};
  }

  Shape2dNode(const Params& p, Ports ports)
      : ports_(ports),
        options_(p.options()),
        crop_fraction_(p.crop_fraction),
        names_(std::make_shared<const std::vector<std::string>>(shape2d_names())) {}

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.mask)) return Status::Ok();
    std::shared_ptr<const Image> mask = ctx.packet(ports_.mask).share<Image>();
    if (ctx.has(ports_.anchors)) {
      const Record& a = ctx.get(ports_.anchors);
      double tu, tv, hu, hv;
      for (auto [name, out] : {std::pair{"tip_u", &tu}, std::pair{"tip_v", &tv},
                               std::pair{"hand_u", &hu}, std::pair{"hand_v", &hv}}) {
        if (Status s = column_value(a, name, out); !s.ok()) return s;
      }
      NormalisedMask n = normalise_mask_to_hand(*mask, Eigen::Vector2d(tu, tv),
                                                Eigen::Vector2d(hu, hv), crop_fraction_);
      if (!n.error.empty()) return Status::Error("shape2d: " + n.error);
      mask = std::make_shared<const Image>(std::move(n.mask));
    }
    Shape2dResult r = compute_shape2d(*mask, options_);
    if (!r.error.empty()) return Status::Error("shape2d: " + r.error);
    auto f = std::make_shared<FeatureVector>();
    f->descriptor = "shape2d";
    f->values = std::move(r.values);
    f->names = names_;
    ctx.emit(ports_.features, std::move(f));
    ctx.emit(ports_.normalised, std::move(mask));
    return Status::Ok();
  }

 private:
  Ports ports_;
  Shape2dOptions options_;
  double crop_fraction_;
  std::shared_ptr<const std::vector<std::string>> names_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(Shape2dNode);

}  // namespace affordflow
