#include "perception/incorporation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "perception/cloud_filters.h"
#include "perception/cloud_ops.h"

namespace affordflow {

namespace {

constexpr double kDegToRad = 0.017453292519943295;

std::vector<Eigen::Vector3f> scaled(const std::vector<Eigen::Vector3f>& pts, double s) {
  std::vector<Eigen::Vector3f> out(pts);
  if (s != 1.0)
    for (auto& p : out) p *= static_cast<float>(s);
  return out;
}

/// Largest per-axis component of the rotation vector, degrees.
double max_axis_rotation_deg(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return (aa.angle() * aa.axis()).cwiseAbs().maxCoeff() / kDegToRad;
}

std::string fmt(double v, int digits = 1) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

float depth_at(const Image& depth, int u, int v) {
  if (depth.format == PixelFormat::kDepth32F) {
    const float z = depth.row<float>(v)[u];
    return std::isfinite(z) && z > 0 ? z : 0.f;
  }
  if (depth.format == PixelFormat::kDepth16Mm)
    return static_cast<float>(depth.row<uint16_t>(v)[u]) * 0.001f;
  return 0.f;
}

/// Fraction of model points (hand frame) the camera sees through: in front of the measured
/// depth by more than `margin` along the pixel's ray.
double free_space_violation(const std::vector<Eigen::Vector3f>& hand_points,
                            const CameraView& frame, double margin, int window_px) {
  const Eigen::Isometry3d T_camera_hand = frame.T_robot_camera.inverse() * frame.T_robot_hand;
  const Eigen::Matrix3f R = T_camera_hand.linear().cast<float>();
  const Eigen::Vector3f T = T_camera_hand.translation().cast<float>();
  const CameraIntrinsics& in = frame.intrinsics;
  size_t checked = 0, violations = 0;
  for (const auto& p : hand_points) {
    const Eigen::Vector3f c = R * p + T;
    if (c.z() <= 0.01f) continue;
    const int u = static_cast<int>(std::lround(in.fx * c.x() / c.z() + in.cx));
    const int v = static_cast<int>(std::lround(in.fy * c.y() / c.z() + in.cy));
    if (u < 0 || v < 0 || u >= frame.depth.width || v >= frame.depth.height) continue;
    // The nearest measurement around the pixel: a point on the silhouette's rim projects next
    // to pixels that see the tool, and is not free space because its own pixel sees past it.
    float d = 0;
    for (int dv = -window_px; dv <= window_px; ++dv)
      for (int du = -window_px; du <= window_px; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= frame.depth.width || vv >= frame.depth.height) continue;
        const float z = depth_at(frame.depth, uu, vv);
        if (z > 0 && (d <= 0 || z < d)) d = z;
      }
    if (d <= 0) continue;
    ++checked;
    if (c.z() < d - margin) ++violations;
  }
  return checked ? static_cast<double>(violations) / static_cast<double>(checked) : 0.0;
}

}  // namespace

ViewCloud view_to_cloud(const CameraView& view, const ViewCloudParams& p) {
  ViewCloud out;
  out.cloud.frame = "hand";
  if (!view.T_robot_camera.matrix().allFinite() || !view.T_robot_hand.matrix().allFinite()) {
    out.error = "view: camera or hand pose is not finite";
    return out;
  }
  out.segment = segment_closest_blob(view.depth, p.segment);
  if (!out.segment.error.empty()) {
    out.error = "segmentation: " + out.segment.error;
    return out;
  }
  const Eigen::Isometry3d T_hand_camera = view.T_robot_hand.inverse() * view.T_robot_camera;
  PointCloud cloud = seg2cloud(view.depth, out.segment.mask, view.intrinsics, T_hand_camera);
  out.raw_points = cloud.size();
  cloud = crop_box(cloud, p.crop_min, p.crop_max);
  cloud = remove_sphere(cloud, Eigen::Vector3f::Zero(), p.hand_radius_m);
  if (p.voxel_m > 0) cloud = voxel_grid(cloud, p.voxel_m);
  if (p.sor_k > 0) cloud = statistical_outlier_removal(cloud, p.sor_k, p.sor_std);
  if (p.normals_k > 0)
    estimate_normals(cloud, p.normals_k, T_hand_camera.translation().cast<float>());
  out.cloud = std::move(cloud);
  out.cloud.frame = "hand";
  if (out.cloud.size() < p.min_points)
    out.error = "view: " + std::to_string(out.cloud.size()) +
                " points left in the hand-frame crop box (of " + std::to_string(out.raw_points) +
                " segmented; at least " + std::to_string(p.min_points) + " needed)";
  return out;
}

Reconstruction merge_clouds(const std::vector<PointCloud>& clouds, const ReconstructParams& p) {
  Reconstruction rec;
  rec.model.frame = "hand";
  rec.views.resize(clouds.size());
  // The largest view first: ICP registering a view that sees more than the model so far can
  // slide it along the model (turn a hook's arm about the handle); a fuller start leaves less
  // room for that. Reports stay in the views' order.
  std::vector<size_t> order(clouds.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (p.largest_view_first)
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return clouds[a].size() > clouds[b].size(); });
  for (size_t vi : order) {
    const PointCloud& view = clouds[vi];
    ViewReport& report = rec.views[vi];
    report.points = view.size();
    if (view.size() < p.view.min_points) {
      report.reason = "too few points (" + std::to_string(view.size()) + ")";
      ++rec.rejected;
      continue;
    }
    if (rec.model.empty()) {
      rec.model = view;
      rec.model.frame = "hand";
      report.accepted = true;
      ++rec.accepted;
      continue;
    }
    const IcpTarget target(rec.model);
    const PointCloud source = subsample(view, p.icp_max_source);
    std::string last;
    for (double s : p.scales) {
      ++report.tries;
      const IcpResult r = icp(scaled(source.points, s), source.normals, target,
                              Eigen::Isometry3d::Identity(), p.icp);
      const double t = r.transform.translation().cwiseAbs().maxCoeff();
      const double rot = max_axis_rotation_deg(r.transform.linear());
      if (t > p.max_translation_m) {
        last = "translation " + fmt(t * 100) + " cm > " + fmt(p.max_translation_m * 100) + " cm";
      } else if (rot > p.max_rotation_deg) {
        last = "rotation " + fmt(rot) + " deg > " + fmt(p.max_rotation_deg) + " deg";
      } else if (r.inliers < 10 || r.rmse_m > p.max_rmse_m) {
        last = "misfit: rmse " + fmt(r.rmse_m * 1000, 2) + " mm over " + std::to_string(r.inliers) +
               " pairs";
      } else {
        report.accepted = true;
        report.scale = s;
        report.rmse_m = r.rmse_m;
        report.correction = r.transform;
        break;
      }
    }
    if (!report.accepted && p.keep_kinematic_pose) {
      // Every correction was implausible: keep the view where the kinematics put it when it
      // already fits the model there (ICP slid along a symmetric shape, e.g. turned a bar
      // about its axis, rather than correcting an error).
      const IcpResult r0 = evaluate_alignment(source.points, target, Eigen::Isometry3d::Identity(),
                                              p.icp.max_correspondence_m);
      if (r0.inlier_fraction >= p.kinematic_min_inliers && r0.rmse_m <= p.max_rmse_m) {
        report.accepted = true;
        report.kinematic = true;
        report.rmse_m = r0.rmse_m;
        report.reason = "ICP corrections implausible (" + last + "); kept the kinematic pose";
      }
    }
    if (!report.accepted) {
      report.reason = "rejected after " + std::to_string(report.tries) + " tries: " + last;
      ++rec.rejected;
      continue;
    }
    Eigen::Isometry3d t = report.correction;
    t.linear() *= report.scale;  // scale first, then the rigid correction
    const bool normals = view.has_normals() && rec.model.has_normals();
    rec.model.points.reserve(rec.model.size() + view.size());
    for (const auto& q : view.points)
      rec.model.points.push_back((t * q.cast<double>()).cast<float>());
    if (normals) {
      const Eigen::Matrix3f R = report.correction.linear().cast<float>();
      for (const auto& n : view.normals) rec.model.normals.push_back(R * n);
    } else {
      rec.model.normals.clear();
    }
    rec.model.rgb.clear();
    rec.model = voxel_grid(rec.model, p.merge_voxel_m);
    ++rec.accepted;
  }
  if (rec.accepted == 0) {
    rec.error = "reconstruction: no usable view (" + std::to_string(rec.rejected) + " rejected)";
    rec.model.points.clear();
    return rec;
  }
  if (p.final_min_neighbors > 0)
    for (int i = 0; i < p.final_radius_passes; ++i)
      rec.model = radius_outlier_removal(rec.model, p.final_radius_m, p.final_min_neighbors);
  if (p.final_sor_k > 0) rec.model = statistical_outlier_removal(rec.model, p.final_sor_k, 3.0);
  rec.model.frame = "hand";
  return rec;
}

namespace {
std::vector<const CameraView*> pointers(const std::vector<CameraView>& views) {
  std::vector<const CameraView*> out;
  out.reserve(views.size());
  for (const CameraView& v : views) out.push_back(&v);
  return out;
}
}  // namespace

Reconstruction reconstruct(const std::vector<CameraView>& views, const ReconstructParams& p) {
  return reconstruct(pointers(views), p);
}

Reconstruction reconstruct(const std::vector<const CameraView*>& views,
                           const ReconstructParams& p) {
  std::vector<PointCloud> clouds;
  std::vector<std::string> errors(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    ViewCloud vc = view_to_cloud(*views[i], p.view);
    errors[i] = vc.error;
    clouds.push_back(vc.error.empty() ? std::move(vc.cloud) : PointCloud{});
  }
  Reconstruction rec = merge_clouds(clouds, p);
  for (size_t i = 0; i < views.size() && i < rec.views.size(); ++i)
    if (!errors[i].empty()) rec.views[i].reason = errors[i];
  return rec;
}

std::string check_canonical(const PointCloud& model) {
  if (model.size() < 50)
    return "model has " + std::to_string(model.size()) + " points (at least 50 needed)";
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : model.points) {
    if (!p.allFinite()) return "model has non-finite points";
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    c += p.cast<double>();
  }
  c /= static_cast<double>(model.size());
  const Eigen::Vector3f ext = hi - lo;
  if (ext.y() < ext.x() || ext.y() < ext.z() || std::abs(hi.y()) > 0.05f || c.y() > 0)
    return "model is not in the canonical tool frame (handle along -Y from the origin): "
           "extent " +
           fmt(ext.x(), 3) + " x " + fmt(ext.y(), 3) + " x " + fmt(ext.z(), 3) + " m, top y " +
           fmt(hi.y(), 3) + " m, centroid y " + fmt(c.y(), 3) + " m";
  return "";
}

PoseEstimator::PoseEstimator(PointCloud canonical, PoseParams params)
    : model_(std::move(canonical)), p_(std::move(params)) {
  const std::string problem = check_canonical(model_);
  if (!problem.empty()) throw std::invalid_argument(problem);
  if (!model_.has_normals()) estimate_normals(model_, 12, Eigen::Vector3f(0, 0, 0));
  target_ = std::make_unique<IcpTarget>(model_);
  const ToolFrame f = estimate_tool_frame(model_);
  if (!f.ok) throw std::invalid_argument(f.error);
  tooltip_ = f.tooltip;
}

PoseEstimate PoseEstimator::estimate_cloud(const PointCloud& view, const CameraView* frame) const {
  return estimate_cloud(view, frame, p_.starts, p_.refine);
}

PoseEstimate PoseEstimator::estimate_cloud(const PointCloud& view, const CameraView* frame,
                                           int starts_n, int refine) const {
  PoseEstimate est;
  const PointCloud vox = p_.view_voxel_m > 0 ? voxel_grid(view, p_.view_voxel_m) : view;
  if (vox.size() < 30) {
    est.error = "view has " + std::to_string(vox.size()) + " points after voxelisation";
    return est;
  }
  const std::vector<Eigen::Vector3f> coarse = subsample(vox.points, p_.coarse_points);
  const std::vector<Eigen::Vector3f> fine = subsample(vox.points, p_.fine_points);
  const std::vector<Eigen::Vector3f> model_sparse = subsample(model_.points, 1500);
  struct Candidate {
    Eigen::Isometry3d T;  // view -> model
    double score;
    IcpResult r;
  };
  auto score_of = [](const IcpResult& r) { return r.rmse_m + 0.01 * (1.0 - r.inlier_fraction); };
  std::vector<Candidate> starts;
  const int n = std::max(starts_n, 1);
  for (int k = 0; k < n; ++k) {
    const double phi0 = 360.0 * k / n;
    Eigen::Isometry3d P0 = Eigen::Isometry3d::Identity();
    P0.linear() = Eigen::AngleAxisd(-phi0 * kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const IcpResult r = icp(coarse, *target_, P0.inverse(), p_.coarse);
    ++est.alignments;
    starts.push_back({r.transform, score_of(r), r});
  }
  std::sort(starts.begin(), starts.end(),
            [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
  struct Final {
    PoseEstimate e;
    double score;
    std::string why;
  };
  std::vector<Final> finals;
  for (double s : p_.scales) {
    for (int c = 0; c < std::min<int>(refine, static_cast<int>(starts.size())); ++c) {
      Eigen::Isometry3d init = starts[static_cast<size_t>(c)].T;
      const IcpResult r = icp(scaled(fine, 1.0 / s), *target_, init, p_.fine);
      ++est.alignments;
      Final f;
      f.e.P = r.transform.inverse();
      f.e.grasp = grasp_angles(f.e.P);
      f.e.rmse_m = r.rmse_m;
      f.e.inlier_fraction = r.inlier_fraction;
      f.e.scale = s;
      if (frame) {
        std::vector<Eigen::Vector3f> hp;
        hp.reserve(model_sparse.size());
        const Eigen::Affine3d Ps = Eigen::Scaling(s) * f.e.P;
        for (const auto& m : model_sparse) hp.push_back((Ps * m.cast<double>()).cast<float>());
        f.e.free_space_fraction =
            free_space_violation(hp, *frame, p_.free_space_margin_m, p_.free_space_window_px);
      }
      f.score = score_of(r) + p_.free_space_weight_m * f.e.free_space_fraction;
      const double t = f.e.P.translation().cwiseAbs().maxCoeff();
      if (t > p_.max_translation_m)
        f.why = "translation " + fmt(t * 100) + " cm > " + fmt(p_.max_translation_m * 100) + " cm";
      else if (f.e.grasp.tilt_deg < p_.tilt_min_deg || f.e.grasp.tilt_deg > p_.tilt_max_deg)
        f.why = "tilt " + fmt(f.e.grasp.tilt_deg) + " deg outside [" + fmt(p_.tilt_min_deg) + ", " +
                fmt(p_.tilt_max_deg) + "]";
      else if (f.e.grasp.roll_deg < p_.roll_min_deg || f.e.grasp.roll_deg > p_.roll_max_deg)
        f.why = "roll " + fmt(f.e.grasp.roll_deg) + " deg outside [" + fmt(p_.roll_min_deg) + ", " +
                fmt(p_.roll_max_deg) + "]";
      else if (r.rmse_m > p_.max_rmse_m)
        f.why = "rmse " + fmt(r.rmse_m * 1000, 2) + " mm > " + fmt(p_.max_rmse_m * 1000, 2) + " mm";
      else if (r.inlier_fraction < p_.min_inlier_fraction)
        f.why = "only " + fmt(100 * r.inlier_fraction) + "% of the view fits the model";
      else if (f.e.free_space_fraction > p_.max_free_space_fraction)
        f.why = fmt(100 * f.e.free_space_fraction) +
                "% of the model lies where the camera sees "
                "free space";
      finals.push_back(f);
    }
    // Scale retries only when no candidate at this scale is feasible.
    if (std::any_of(finals.begin(), finals.end(), [](const Final& f) { return f.why.empty(); }))
      break;
  }
  const Final* best = nullptr;
  const Final* best_any = nullptr;
  for (const Final& f : finals) {
    if (!best_any || f.score < best_any->score) best_any = &f;
    if (f.why.empty() && (!best || f.score < best->score)) best = &f;
  }
  if (!best) {
    est.error = best_any ? "no feasible alignment; best: " + best_any->why : "no alignment";
    if (best_any) {
      est.rmse_m = best_any->e.rmse_m;
      est.inlier_fraction = best_any->e.inlier_fraction;
    }
    return est;
  }
  const int alignments = est.alignments;
  est = best->e;
  est.score = best->score;
  est.alignments = alignments;
  est.ok = true;
  est.tooltip = est.P * (tooltip_ * est.scale);
  est.oriented = transform_cloud(scale_cloud(model_, static_cast<float>(est.scale)), est.P, "hand");
  return est;
}

PoseEstimate PoseEstimator::estimate(const std::vector<CameraView>& views) const {
  return estimate(pointers(views));
}

PoseEstimate PoseEstimator::estimate(const std::vector<const CameraView*>& views) const {
  PoseEstimate est;
  std::string last = "no views";
  const size_t budget = std::min(views.size(), static_cast<size_t>(std::max(p_.max_views, 1)));
  for (size_t i = 0; i < budget; ++i) {
    const ViewCloud vc = view_to_cloud(*views[i], p_.view);
    if (!vc.error.empty()) {
      last = vc.error;
      continue;
    }
    est = estimate_cloud(vc.cloud, views[i]);
    est.views_tried = static_cast<int>(i + 1);
    if (est.ok) return est;
    last = est.error;
  }
  est = PoseEstimate{};
  est.views_tried = static_cast<int>(budget);
  est.error = "pose estimation failed after " + std::to_string(budget) + " view(s): " + last;
  return est;
}

}  // namespace affordflow
