#include "incorporation_accuracy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "affordflow/engine/registry.h"
#include "affordflow/sim/tool_pose.h"
#include "affordflow/types/record.h"
#include "perception/kdtree.h"
#include "report_node.h"
#include "sim_port_types.h"

namespace affordflow::sim {
namespace {

namespace fs = std::filesystem;

/// Mean distance between a canonical cloud and itself turned about the handle axis (Y): even
/// samples against odd samples, so that a zero turn measures the sampling spacing.
double turn_mismatch(const PointCloud& full, double deg) {
  std::vector<Eigen::Vector3f> c, ref;
  for (size_t i = 0; i < full.size(); ++i) (i % 2 ? ref : c).push_back(full.points[i]);
  if (c.empty() || ref.empty()) return 0.0;
  const KdTree tree(ref);
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(static_cast<float>(deg * M_PI / 180), Eigen::Vector3f::UnitY())
          .toRotationMatrix();
  double s = 0;
  for (const auto& p : c) {
    uint32_t i;
    float d2;
    tree.nearest(r * p, i, d2);
    s += std::sqrt(d2);
  }
  return s / static_cast<double>(c.size());
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

nlohmann::json summary(const std::vector<const AccuracyRow*>& rs) {
  std::vector<double> nn, ptip, pphi, rtip, rphi, pms, rms;
  size_t ok = 0, rejected = 0;
  for (const AccuracyRow* r : rs) {
    if (r->nn_mm >= 0) nn.push_back(r->nn_mm);
    if (r->rec_tip_mm >= 0) rtip.push_back(r->rec_tip_mm);
    if (r->rec_phi_err >= 0) rphi.push_back(r->rec_phi_err);
    rejected += static_cast<size_t>(r->rec_rejected);
    if (r->rec_ms >= 0) rms.push_back(r->rec_ms);
    if (r->pose_ms >= 0) pms.push_back(r->pose_ms);
    if (r->pose_ok) {
      ++ok;
      ptip.push_back(r->pose_tip_mm);
      pphi.push_back(r->pose_phi_err);
    }
  }
  const double n = static_cast<double>(std::max<size_t>(rs.size(), 1));
  auto within = [&](const std::vector<double>& v, double lim) {
    return 100.0 *
           static_cast<double>(
               std::count_if(v.begin(), v.end(), [&](double x) { return x <= lim; })) /
           n;
  };
  nlohmann::json j = {
      {"tool_poses", rs.size()},
      {"reconstruction_nn_mm", {{"median", quantile(nn, 0.5)}, {"p90", quantile(nn, 0.9)}}},
      {"tooltip_error_mm",
       {{"median", quantile(ptip, 0.5)},
        {"p90", quantile(ptip, 0.9)},
        {"within_10mm_pct", within(ptip, 10)}}},
      {"phi_error_deg", {{"median", quantile(pphi, 0.5)}, {"within_10deg_pct", within(pphi, 10)}}},
      {"pose_success_pct", 100.0 * static_cast<double>(ok) / n},
      {"reconstruction",
       {{"rejected_views", rejected},
        {"tooltip_error_mm",
         {{"median", quantile(rtip, 0.5)},
          {"p90", quantile(rtip, 0.9)},
          {"within_10mm_pct", within(rtip, 10)}}},
        {"phi_error_deg",
         {{"median", quantile(rphi, 0.5)}, {"within_10deg_pct", within(rphi, 10)}}}}}};
  if (!pms.empty()) j["pose_ms"] = {{"median", quantile(pms, 0.5)}};
  if (!rms.empty()) j["reconstruction"]["ms_median"] = quantile(rms, 0.5);
  return j;
}

}  // namespace

int symmetry_period(const ToolModel& tool) {
  const double lim = 1.5 * turn_mismatch(tool.cloud, 0.0) + 0.0003;
  if (turn_mismatch(tool.cloud, 90) < lim) return 90;
  if (turn_mismatch(tool.cloud, 180) < lim) return 180;
  return 360;
}

double phi_error_deg(double estimated, double truth, int period) {
  double a = std::fmod(estimated - truth + 180.0, 360.0);
  if (a < 0) a += 360.0;
  double e = std::abs(a - 180.0);
  if (period < 360) {
    const double m = std::fmod(e, period);
    e = std::min(m, period - m);
  }
  return e;
}

double mean_surface_distance(const ToolModel& tool, const Grasp& g,
                             const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return 0.0;
  std::unique_ptr<KdTree> fallback;
  if (tool.boxes.empty()) fallback = std::make_unique<KdTree>(oriented_cloud(tool, g).points);
  const Eigen::Isometry3d to_tool = grasp_transform(g).inverse();
  double sum = 0;
  for (const Eigen::Vector3f& pf : points) {
    if (fallback) {
      uint32_t i;
      float d2;
      fallback->nearest(pf, i, d2);
      sum += std::sqrt(d2);
      continue;
    }
    const Eigen::Vector3d c = to_tool * pf.cast<double>();
    double best = 1e9;
    for (const auto& b : tool.boxes) {
      const Eigen::Vector3d q = (b.rotation.transpose() * (c - b.center)).cwiseAbs() - b.half;
      best = std::min(best, std::abs(q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0)));
    }
    sum += best;
  }
  return sum / static_cast<double>(points.size());
}

nlohmann::json accuracy_json(const std::vector<AccuracyRow>& rows) {
  std::vector<const AccuracyRow*> all;
  std::map<std::string, std::vector<const AccuracyRow*>> fam;
  for (const AccuracyRow& r : rows) {
    all.push_back(&r);
    fam[r.family].push_back(&r);
  }
  nlohmann::json j = summary(all);
  for (const auto& [f, rs] : fam) j["per_family"][f] = summary(rs);
  nlohmann::json detail = nlohmann::json::array();
  for (const AccuracyRow& r : rows) {
    detail.push_back({{"tool", r.tool},
                      {"phi_deg", r.phi},
                      {"symmetry_period_deg", r.symmetry_period},
                      {"nn_mm", r.nn_mm},
                      {"rec_tooltip_mm", r.rec_tip_mm},
                      {"rec_phi_err_deg", r.rec_phi_err},
                      {"rejected_views", r.rec_rejected},
                      {"pose_ok", r.pose_ok},
                      {"pose_tooltip_mm", r.pose_tip_mm},
                      {"pose_phi_err_deg", r.pose_phi_err},
                      {"error", r.error}});
  }
  j["tool_pose_rows"] = detail;
  return j;
}

std::string accuracy_table(const nlohmann::json& j) {
  std::string s =
      "| family | tool-poses | reconstruction NN (mm, median) | pose: tooltip (mm, median) | "
      "pose: tooltip <= 1 cm | pose: phi <= 10 deg | pose success | reconstruction: tooltip "
      "(mm, median) | reconstruction: tooltip <= 1 cm | reconstruction: phi <= 10 deg |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto line = [&](const std::string& name, const nlohmann::json& f) {
    char buf[512];
    std::snprintf(
        buf, sizeof buf,
        "| %s | %d | %.2f | %.2f | %.1f %% | %.1f %% | %.1f %% | %.2f | %.1f %% | %.1f %% |\n",
        name.c_str(), f["tool_poses"].get<int>(), f["reconstruction_nn_mm"]["median"].get<double>(),
        f["tooltip_error_mm"]["median"].get<double>(),
        f["tooltip_error_mm"]["within_10mm_pct"].get<double>(),
        f["phi_error_deg"]["within_10deg_pct"].get<double>(), f["pose_success_pct"].get<double>(),
        f["reconstruction"]["tooltip_error_mm"]["median"].get<double>(),
        f["reconstruction"]["tooltip_error_mm"]["within_10mm_pct"].get<double>(),
        f["reconstruction"]["phi_error_deg"]["within_10deg_pct"].get<double>());
    s += buf;
  };
  if (j.contains("per_family")) {
    for (const auto& [f, v] : j["per_family"].items()) line(f, v);
  }
  line("**all**", j);
  return s;
}

namespace {

// ---- The graph node -----------------------------------------------------------------------------

struct AccuracyParams {
  std::string json = "accuracy.json";
  std::string table = "accuracy.md";
  std::string pictures = "pictures";
  template <class V>
  void visit(V& v) {
    v("json", json, "accuracy.json path (relative to the run directory)", non_empty().written());
    v("table", table, "Markdown table path (relative to the run directory); empty = none",
      written_path());
    v("pictures", pictures,
      "directory of the per-tool-pose pictures (relative to the run directory); empty = none",
      written_path());
  }
};

Eigen::Vector3d vec(const Record& r, const std::string& prefix) {
  return {r.number(prefix + "_x"), r.number(prefix + "_y"), r.number(prefix + "_z")};
}

/// Two views of one tool-pose (hand X-Y and Z-Y planes): the true model, the reconstruction,
/// the pose-estimated model, the reconstruction's tool frame, and the three tooltips.
void picture(const std::string& path, const std::string& title, const PointCloud& truth,
             const PointCloud* rec, const PointCloud* posed, const Record* frame,
             const Eigen::Vector3d& tip_true, const Eigen::Vector3d* tip_rec,
             const Eigen::Vector3d* tip_pose) {
  const int panel = 380, top = 58, bottom = 80;
  cv::Mat img(top + panel + bottom, 2 * panel + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t cut = title.find(": ");
  cv::putText(img, title.substr(0, cut), {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1,
              cv::LINE_AA);
  if (cut != std::string::npos) {
    cv::putText(img, title.substr(cut + 2), {10, 44}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = Eigen::Vector3f::Constant(-1e9f);
  for (const auto& p : truth.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo -= Eigen::Vector3f::Constant(0.02f);
  hi += Eigen::Vector3f::Constant(0.02f);
  for (int k = 0; k < 2; ++k) {
    const int a = k == 0 ? 0 : 2;  // horizontal axis: hand X, then hand Z
    const int x0 = 10 + k * (panel + 10);
    const double span = std::max({hi[a] - lo[a], hi[1] - lo[1], 0.05f});
    const double scale = (panel - 20) / span;
    auto at = [&](const Eigen::Vector3d& p) {
      return cv::Point(x0 + 10 + static_cast<int>((p[a] - lo[a]) * scale),
                       top + 10 + static_cast<int>((hi[1] - p[1]) * scale));
    };
    cv::rectangle(img, {x0, top}, {x0 + panel, top + panel}, {200, 200, 200}, 1);
    auto dots = [&](const PointCloud& c, const cv::Scalar& colour, size_t step) {
      for (size_t i = 0; i < c.size(); i += step)
        cv::circle(img, at(c.points[i].cast<double>()), 1, colour, cv::FILLED);
    };
    dots(truth, {200, 200, 200}, 1);
    if (rec) dots(*rec, {160, 90, 30}, 1);
    if (posed) dots(*posed, {40, 140, 240}, 3);
    if (frame) {
      const Eigen::Vector3d o = vec(*frame, "origin");
      const cv::Scalar colours[3] = {{0, 0, 220}, {0, 170, 0}, {220, 0, 0}};
      const char* names[3] = {"eff", "han", "sym"};
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d d = vec(*frame, names[j]);
        cv::arrowedLine(img, at(o), at(o + 0.05 * d), colours[j], 2, cv::LINE_AA, 0, 0.2);
      }
    }
    cv::circle(img, at(tip_true), 7, {0, 160, 0}, 2, cv::LINE_AA);
    if (tip_rec) cv::drawMarker(img, at(*tip_rec), {200, 0, 200}, cv::MARKER_DIAMOND, 12, 2);
    if (tip_pose) cv::drawMarker(img, at(*tip_pose), {0, 0, 230}, cv::MARKER_CROSS, 14, 2);
    cv::putText(img, k == 0 ? "side: hand X (right) / Y (up)" : "front: hand Z (right) / Y (up)",
                {x0 + 4, top + panel - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {80, 80, 80}, 1,
                cv::LINE_AA);
  }
  const int ly = top + panel + 22;
  const char* legend[] = {
      "grey: true model, dark blue: reconstruction, orange: pose-estimated model",
      "arrows (5 cm): the reconstruction's tool frame, eff red, han green, sym blue",
      "tooltips: green circle true, magenta diamond reconstruction, red cross pose estimation"};
  for (int i = 0; i < 3; ++i) {
    cv::putText(img, legend[i], {10, ly + 18 * i}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": could not write the picture");
}

std::string fmt_phi(double phi) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.0f", phi);
  return buf;
}

class IncorporationAccuracy : public ReportNode {
 public:
  static constexpr const char* kType = "incorporation_accuracy";
  using Params = AccuracyParams;

  struct Ports {
    InputPort<ToolPose> pose;
    InputPort<PointCloud> reconstructed;
    InputPort<Record> reports;
    InputPort<Record> frames;
    InputPort<Record> estimates;
    InputPort<PointCloud> posed;
    OutputPort<Record> summary;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("perception");
    d.doc(
        "Tool incorporation against the simulator's ground truth, at the end of the streams: per "
        "tool-pose the reconstruction's mean distance to the true surface, its tooltip and phi "
        "(from tool_frame), and pose estimation's tooltip, phi and success (estimate_pose); "
        "writes accuracy.json (per family and overall), a Markdown table and pictures. Phi "
        "errors are modulo the tool's symmetry about its handle. Joins on the tool-pose "
        "timestamp.");
    return {d.input<ToolPose>("pose", "the tool-poses (truth)").make_collect(),
            d.input<PointCloud>("reconstructed", "reconstructed oriented models (reconstruct_tool)")
                .frame("hand")
                .make_collect()
                .make_optional(),
            d.input<Record>("reports", "reconstruct_tool reports (rejected views)")
                .make_collect()
                .make_optional(),
            d.input<Record>("frames", "tool_frame records of the reconstructions")
                .make_collect()
                .make_optional(),
            d.input<Record>("estimates", "estimate_pose records").make_collect().make_optional(),
            d.input<PointCloud>("posed", "estimate_pose's oriented models (pictures only)")
                .frame("hand")
                .make_collect()
                .make_optional(),
            d.output<Record>("summary",
                             "one row per family and 'all': family, tool_poses, nn_mm, tooltip_mm, "
                             "tooltip_within_10mm_pct, phi_within_10deg_pct, pose_success_pct")};
  }

  IncorporationAccuracy(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    resolve_paths(env, p_.json, p_.table, p_.pictures);
    return Status::Ok();
  }

 private:
  Status evaluate(ProcessContext& ctx) override {
    const auto poses = by_timestamp(ctx.collected(ports_.pose), ports_.pose);
    if (poses.empty()) return Status::Error("pose: no tool-poses arrived");
    const auto recs = by_timestamp(ctx.collected(ports_.reconstructed), ports_.reconstructed);
    const auto reports = by_timestamp(ctx.collected(ports_.reports), ports_.reports);
    const auto frames = by_timestamp(ctx.collected(ports_.frames), ports_.frames);
    const auto estimates = by_timestamp(ctx.collected(ports_.estimates), ports_.estimates);
    const auto posed = by_timestamp(ctx.collected(ports_.posed), ports_.posed);
    if (!directory_.empty()) fs::create_directories(directory_);
    std::map<std::string, int> periods;  // per tool
    std::vector<AccuracyRow> rows;
    for (const auto& [ts, tp] : poses) {
      const ToolModel& tool = *tp->tool;
      AccuracyRow r;
      r.tool = tool.name;
      r.family = tool.family;
      r.phi = tp->grasp.phi_deg;
      auto pit = periods.find(tool.name);
      if (pit == periods.end()) pit = periods.emplace(tool.name, symmetry_period(tool)).first;
      r.symmetry_period = pit->second;
      const Eigen::Vector3d tip = tooltip_in_hand(tool, tp->grasp);
      const PointCloud* rec = find_at(recs, ts);
      if (rec) r.nn_mm = 1000 * mean_surface_distance(tool, tp->grasp, rec->points);
      if (const Record* rep = find_at(reports, ts)) {
        r.rec_rejected = static_cast<int>(rep->number("rejected"));
      }
      Eigen::Vector3d tip_rec, tip_pose;
      const Record* frame = find_at(frames, ts);
      if (frame) {
        tip_rec = vec(*frame, "tooltip");
        r.rec_tip_mm = 1000 * (tip_rec - tip).norm();
        r.rec_phi_err = phi_error_deg(frame->number("phi_deg"), r.phi, r.symmetry_period);
      } else if (!ctx.collected(ports_.frames).empty()) {
        r.error = "no tool frame (reconstruction failed)";
      }
      const Record* est = find_at(estimates, ts);
      if (est) {
        r.pose_ok = est->number("ok") != 0.0;
        if (r.pose_ok) {
          tip_pose = vec(*est, "tooltip");
          r.pose_tip_mm = 1000 * (tip_pose - tip).norm();
          r.pose_phi_err = phi_error_deg(est->number("phi_deg"), r.phi, r.symmetry_period);
        } else {
          r.error += (r.error.empty() ? "" : "; ") +
                     (est->column_index("error") >= 0 ? est->text("error") : std::string());
        }
      }
      if (!directory_.empty()) {
        char title[256];
        std::snprintf(title, sizeof title,
                      "%s, phi %s deg: reconstruction %.1f mm from the surface; tooltip error "
                      "%.1f mm (reconstruction), %.1f mm (pose estimation)",
                      tool.name.c_str(), fmt_phi(r.phi).c_str(), r.nn_mm, r.rec_tip_mm,
                      r.pose_tip_mm);
        picture((fs::path(directory_) / (tool.name + "_phi" + fmt_phi(r.phi) + ".png")).string(),
                title, oriented_cloud(tool, tp->grasp), rec,
                r.pose_ok ? find_at(posed, ts) : nullptr, frame, tip, frame ? &tip_rec : nullptr,
                r.pose_ok ? &tip_pose : nullptr);
      }
      rows.push_back(std::move(r));
    }
    const nlohmann::json j = accuracy_json(rows);
    {
      std::ofstream out(json_);
      out << j.dump(2) << "\n";
      if (!out) return Status::Error(json_ + ": write failed");
    }
    if (!table_.empty()) {
      std::ofstream t(table_);
      t << "# Tool incorporation accuracy (" << rows.size() << " tool-poses)\n\n"
        << accuracy_table(j) << "\n";
      if (!t) return Status::Error(table_ + ": write failed");
    }
    emit_summary(ctx, j);
    return Status::Ok();
  }

  void emit_summary(ProcessContext& ctx, const nlohmann::json& j) {
    auto columns = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{
        "family", "tool_poses", "nn_mm", "tooltip_mm", "tooltip_within_10mm_pct",
        "phi_within_10deg_pct", "pose_success_pct"});
    int64_t ts = 0;
    auto row = [&](const std::string& family, const nlohmann::json& f) {
      auto r = std::make_shared<Record>();
      r->columns = columns;
      r->values = {family,
                   f["tool_poses"].get<int64_t>(),
                   f["reconstruction_nn_mm"]["median"].get<double>(),
                   f["tooltip_error_mm"]["median"].get<double>(),
                   f["tooltip_error_mm"]["within_10mm_pct"].get<double>(),
                   f["phi_error_deg"]["within_10deg_pct"].get<double>(),
                   f["pose_success_pct"].get<double>()};
      ctx.emit(ports_.summary, std::move(r), ts++);
    };
    for (const auto& [f, v] : j["per_family"].items()) row(f, v);
    row("all", j);
  }

  Params p_;
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(IncorporationAccuracy);

}  // namespace
}  // namespace affordflow::sim
