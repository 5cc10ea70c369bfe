// `affordflow features omsegi|shape2d|normals`: the feature algorithms on single files.
//
//   affordflow features omsegi (--preset NAME | --depth D --bins N) [--canonical] CLOUD
//                              [--format csv|json] [normal options]
//   affordflow features shape2d MASK.png [--tip U V --hand U V [--crop F]] [--format csv|json]
//   affordflow features normals CLOUD --out FILE [--k K | --radius R] [--viewpoint X,Y,Z]
//                               [--search grid|kdtree] [--recompute] [--ascii]
// The normal options are the estimate_normals node's parameters (--neighbourhood knn|radius,
// --k, --radius, --viewpoint, --search); --radius alone implies --neighbourhood radius.
// csv: a header row of names, then one row of values. Exit 0 ok, 1 bad input, 2 usage error.
#include <nlohmann/json.hpp>

#include <charconv>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/param_options.h"
#include "features/feature_node_params.h"
#include "features/normals.h"
#include "features/omsegi.h"
#include "features/shape2d.h"
#include "io/cloud_io.h"

namespace affordflow::cli {

namespace {

/// The shortest text that reads back as the same float.
std::string float_text(float f) {
  char buf[32];
  auto end = std::to_chars(buf, buf + sizeof buf, f).ptr;
  return std::string(buf, end);
}

/// The double whose shortest text is the float's (so JSON shows 0.1, not 0.10000000149...).
double float_as_double(float f) {
  const std::string t = float_text(f);
  double d = 0;
  std::from_chars(t.data(), t.data() + t.size(), d);
  return d;
}

void print_csv(const std::vector<std::string>& names, const std::vector<float>& values) {
  std::string header, row;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) header += ',', row += ',';
    header += names[i];
    row += float_text(values[i]);
  }
  std::cout << header << "\n" << row << "\n";
}

nlohmann::ordered_json vector_json(const std::string& descriptor, const std::string& file,
                                   const std::vector<std::string>& names,
                                   const std::vector<float>& values) {
  nlohmann::ordered_json j;
  j["descriptor"] = descriptor;
  j["file"] = file;
  j["length"] = values.size();
  j["names"] = names;
  nlohmann::ordered_json v = nlohmann::ordered_json::array();
  for (float f : values) v.push_back(float_as_double(f));
  j["values"] = std::move(v);
  return j;
}

/// Normal estimation options: the estimate_normals node's parameters (feature_node_params.h),
/// with its defaults, ranges and messages (param_options.h).
struct NormalArgs {
  ParamOptions<feature_nodes::NormalParams> params;

  void add(CLI::App* cmd) { params.add_to(cmd); }
  /// After parsing: the options, or false with the problem on stderr.
  bool resolve(NormalOptions* out, std::string* description) const {
    std::string error;
    feature_nodes::NormalParams p = params.resolve(&error);
    if (!error.empty()) {
      std::cerr << "error: " << error << "\n";
      return false;
    }
    // --radius alone asks for a radius neighbourhood; with --neighbourhood knn it would be
    // ignored, which is an error rather than a surprise.
    if (params.given("radius") && !params.given("neighbourhood")) p.neighbourhood = "radius";
    if (params.given("radius") && p.neighbourhood != "radius") {
      std::cerr << "error: --radius: only with --neighbourhood radius\n";
      return false;
    }
    if (params.given("k") && p.neighbourhood == "radius") {
      std::cerr << "error: --k: only with --neighbourhood knn\n";
      return false;
    }
    *out = p.options();
    auto text = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      return std::string(buf);
    };
    *description = (p.neighbourhood == "radius" ? "radius " + text(p.radius) + " m"
                                                : std::to_string(p.k) + " nearest") +
                   ", viewpoint (" + text(p.viewpoint[0]) + ", " + text(p.viewpoint[1]) + ", " +
                   text(p.viewpoint[2]) + ")";
    return true;
  }
};

struct OmsEgiArgs {
  std::string preset;
  int depth = -1;
  int bins = -1;
  bool canonical = false;
  std::string cloud;
  std::string format = "csv";
  NormalArgs normals;
};

int run_omsegi(const OmsEgiArgs& a) {
  NormalOptions normals;
  std::string normals_text;
  if (!a.normals.resolve(&normals, &normals_text)) return 2;
  OmsEgiSpec spec;
  if (!a.preset.empty()) {
    if (!omsegi_preset(a.preset, &spec)) {
      std::cerr << "error: unknown preset '" << a.preset << "' (BALAN, OCCUP, EGI)\n";
      return 2;
    }
  } else if (a.depth >= 0 && a.bins >= 1) {
    spec = {a.depth, a.bins};
  } else {
    std::cerr << "error: give --preset NAME, or --depth D and --bins N\n";
    return 2;
  }
  if (std::string e = check_omsegi_spec(spec); !e.empty()) {
    std::cerr << "error: " << e << "\n";
    return 2;
  }
  CloudReadResult read = read_cloud_file(a.cloud, true);
  if (!read.error.empty()) {
    std::cerr << "error: " << read.error << "\n";
    return 1;
  }
  const OmsEgiVariant variant = a.canonical ? OmsEgiVariant::kCanonical : OmsEgiVariant::kOriented;
  read.cloud.frame = omsegi_frame(variant);  // files carry no frame: the command states it
  const OmsEgiResult r = compute_omsegi(read.cloud, spec, omsegi_frame(variant), normals);
  if (!r.error.empty()) {
    std::cerr << "error: " << a.cloud << ": " << r.error << "\n";
    return 1;
  }
  const size_t dropped = read.dropped_non_finite + r.dropped_non_finite;
  const std::vector<std::string> names = omsegi_value_names(spec);
  const std::string descriptor = omsegi_descriptor(spec, variant);
  if (a.format == "json") {
    nlohmann::ordered_json j = vector_json(descriptor, a.cloud, names, r.values);
    j["depth"] = spec.depth;
    j["bins"] = spec.bins;
    j["frame"] = omsegi_frame(variant);
    j["points"] = r.points;
    j["dropped_non_finite"] = dropped;
    j["normals"] = r.normals_estimated ? "estimated" : "given";
    j["degenerate_normals"] = r.degenerate_normals;
    std::cout << j.dump(2) << "\n";
  } else {
    print_csv(names, r.values);
  }
  if (dropped > 0) {
    std::cerr << "note: " << a.cloud << ": " << dropped
              << " points with non-finite values dropped\n";
  }
  return 0;
}

struct Shape2dArgs {
  std::string mask;
  std::string format = "csv";
  std::vector<double> tip, hand;
  double crop = 0.75;
  int threshold = 128;
};

int run_shape2d(const Shape2dArgs& a) {
  MaskReadResult read = read_mask_file(a.mask);
  if (!read.error.empty()) {
    std::cerr << "error: " << read.error << "\n";
    return 1;
  }
  Image mask = std::move(read.image);
  if (!a.tip.empty()) {
    NormalisedMask n = normalise_mask_to_hand(mask, Eigen::Vector2d(a.tip[0], a.tip[1]),
                                              Eigen::Vector2d(a.hand[0], a.hand[1]), a.crop);
    if (!n.error.empty()) {
      std::cerr << "error: " << a.mask << ": " << n.error << "\n";
      return 1;
    }
    mask = std::move(n.mask);
  }
  Shape2dOptions options;
  options.threshold = a.threshold;
  const Shape2dResult r = compute_shape2d(mask, options);
  if (!r.error.empty()) {
    std::cerr << "error: " << a.mask << ": " << r.error << "\n";
    return 1;
  }
  if (a.format == "json") {
    nlohmann::ordered_json j = vector_json("shape2d", a.mask, shape2d_names(), r.values);
    j["blobs"] = r.blobs;
    std::cout << j.dump(2) << "\n";
  } else {
    print_csv(shape2d_names(), r.values);
  }
  return 0;
}

struct NormalsArgs {
  std::string cloud;
  std::string out;
  bool recompute = false;
  bool ascii = false;
  NormalArgs normals;
};

int run_normals(const NormalsArgs& a) {
  NormalOptions normals;
  std::string normals_text;
  if (!a.normals.resolve(&normals, &normals_text)) return 2;
  if (!has_cloud_extension(a.out)) {
    std::cerr << "error: " << a.out << ": unsupported extension (expected .pcd or .ply)\n";
    return 2;
  }
  CloudReadResult read = read_cloud_file(a.cloud, true);
  if (!read.error.empty()) {
    std::cerr << "error: " << read.error << "\n";
    return 1;
  }
  PointCloud cloud;
  size_t dropped = read.dropped_non_finite, degenerate = 0;
  std::string how;
  if (read.cloud.has_normals() && !a.recompute) {
    for (size_t i = 0; i < read.cloud.size(); ++i) {
      if (!read.cloud.normals[i].allFinite()) {
        ++dropped;
        continue;
      }
      cloud.points.push_back(read.cloud.points[i]);
      cloud.normals.push_back(read.cloud.normals[i]);
      if (read.cloud.has_colors()) cloud.rgb.push_back(read.cloud.rgb[i]);
    }
    how = "normals as given in the file (--recompute to estimate them)";
  } else {
    NormalEstimate e = estimate_cloud_normals(read.cloud, normals);
    cloud = std::move(e.cloud);
    dropped += e.dropped_non_finite;
    degenerate = e.degenerate;
    how = "normals estimated (" + normals_text + ")";
  }
  if (cloud.empty()) {
    std::cerr << "error: " << a.cloud << ": no point with finite coordinates and normal\n";
    return 1;
  }
  if (std::string e = write_cloud_file(cloud, a.out, !a.ascii); !e.empty()) {
    std::cerr << "error: " << e << "\n";
    return 1;
  }
  std::cout << a.out << ": " << cloud.size() << " points, " << how << "; " << dropped
            << " non-finite dropped, " << degenerate << " degenerate\n";
  return 0;
}

}  // namespace

void add_features_command(CLI::App& app, int* exit_code) {
  CLI::App* features = app.add_subcommand(
      "features", "functional features of single files: OMS-EGI, 2D shape, normals");
  features->require_subcommand(1);

  auto oa = std::make_shared<OmsEgiArgs>();
  CLI::App* omsegi = features->add_subcommand(
      "omsegi",
      "print the OMS-EGI vector of a tool cloud (.pcd/.ply, hand frame; the tool frame with "
      "--canonical); normal_x/y/z in the file are used as given");
  auto* preset = omsegi->add_option("--preset", oa->preset, "BALAN (296), OCCUP (293), EGI (216)");
  auto* depth = omsegi->add_option("--depth", oa->depth, "D: octree levels (0-7)")
                    ->check(CLI::Range(0, kOmsEgiMaxDepth));
  auto* bins = omsegi->add_option("--bins", oa->bins, "N: bins per normal component (1-64)")
                   ->check(CLI::Range(1, kOmsEgiMaxBins));
  preset->excludes(depth)->excludes(bins);
  depth->needs(bins);
  bins->needs(depth);
  omsegi->add_flag("--canonical", oa->canonical,
                   "the cloud is the canonical model (tool frame): descriptor ...:canonical");
  omsegi->add_option("CLOUD", oa->cloud, "tool cloud, .pcd or .ply, metres")->required();
  omsegi->add_option("--format", oa->format, "csv (names row, values row) or json")
      ->check(CLI::IsMember({"csv", "json"}));
  oa->normals.add(omsegi);
  omsegi->callback([oa, exit_code]() { *exit_code = run_omsegi(*oa); });

  auto sa = std::make_shared<Shape2dArgs>();
  CLI::App* shape2d = features->add_subcommand(
      "shape2d", "print the 75 named 2D shape features of a tool mask image");
  shape2d->add_option("MASK", sa->mask, "mask image (PNG...; foreground >= threshold)")->required();
  shape2d->add_option("--format", sa->format, "csv (names row, values row) or json")
      ->check(CLI::IsMember({"csv", "json"}));
  auto* tip =
      shape2d->add_option("--tip", sa->tip, "tooltip U V in the image (pixels)")->expected(2);
  auto* hand =
      shape2d->add_option("--hand", sa->hand, "hand U V in the image (pixels)")->expected(2);
  tip->needs(hand);
  hand->needs(tip);
  shape2d
      ->add_option("--crop", sa->crop,
                   "with --tip/--hand: keep down to this fraction of the way to the hand")
      ->check(CLI::Range(0.01, 1.0));
  shape2d->add_option("--threshold", sa->threshold, "foreground gray level (1-255)")
      ->check(CLI::Range(1, 255));
  shape2d->callback([sa, exit_code]() { *exit_code = run_shape2d(*sa); });

  auto na = std::make_shared<NormalsArgs>();
  CLI::App* normals = features->add_subcommand(
      "normals", "write a cloud with normals (estimated unless the file has them)");
  normals->add_option("CLOUD", na->cloud, "input cloud, .pcd or .ply")->required();
  normals->add_option("--out", na->out, "output cloud, .pcd or .ply")->required();
  normals->add_flag("--recompute", na->recompute, "estimate even when the file has normals");
  normals->add_flag("--ascii", na->ascii, "write ASCII instead of binary");
  na->normals.add(normals);
  normals->callback([na, exit_code]() { *exit_code = run_normals(*na); });
}

}  // namespace affordflow::cli
