#include "perception/tool_frame.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "perception/cloud_filters.h"
#include "perception/kdtree.h"

namespace affordflow {

namespace {

constexpr double kRadToDeg = 57.29577951308232;
constexpr double kGripLength = 0.05;  // metres of handle a hand surely holds

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

/// Mean distance from the mirror images (plane through o, normal n) of sample points to the
/// cloud.
double mirror_distance(const KdTree& tree, const std::vector<Eigen::Vector3f>& sample,
                       const Eigen::Vector3d& o, const Eigen::Vector3d& n) {
  double sum = 0;
  for (const auto& pf : sample) {
    const Eigen::Vector3d p = pf.cast<double>();
    const Eigen::Vector3d m = p - 2.0 * (p - o).dot(n) * n;
    uint32_t idx;
    float d2;
    tree.nearest(m.cast<float>(), idx, d2);
    sum += std::sqrt(static_cast<double>(d2));
  }
  return sample.empty() ? 0 : sum / static_cast<double>(sample.size());
}

/// How much further the effector half reaches to one side of the handle's axis than to the
/// other along direction c (metres): large along f_eff (a rake's tines, a hook's arm, a leaning
/// blade), small along f_sym. Extents survive partial views; mirrored distances do not.
double reach_asymmetry(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& han, const Eigen::Vector3d& c) {
  double ymin = 1e9, ymax = -1e9;
  for (const auto& p : pts) {
    const double y = (p.cast<double>() - o).dot(han);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  const double ymid = 0.5 * (ymin + ymax);
  std::vector<double> handle, effector;
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - o;
    (d.dot(han) >= ymid ? handle : effector).push_back(d.dot(c));
  }
  if (handle.empty() || effector.empty()) return 0;
  const double axis = 0.5 * (quantile(handle, 0.02) + quantile(handle, 0.98));
  return std::abs((quantile(effector, 0.995) - axis) - (axis - quantile(effector, 0.005)));
}

}  // namespace

ToolFrame estimate_tool_frame(const PointCloud& cloud, const ToolFrameParams& params) {
  ToolFrame f;
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (p.allFinite()) pts.push_back(p);
  if (pts.size() < 50) {
    f.error = "tool frame: the cloud has " + std::to_string(pts.size()) +
              " finite points (at least 50 needed)";
    return f;
  }
  // 1. Covariance: centroid and candidate axes.
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (const auto& p : pts) o += p.cast<double>();
  o /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - o;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // 2. Handle axis: largest eigenvalue. 5. Positive towards the hand origin.
  Eigen::Vector3d han = es.eigenvectors().col(2);
  if ((-o).dot(han) < 0) han = -han;
  // Refinement (not in the thesis): a large effector tilts the first principal axis away from
  // the handle, uneven sampling (a view-based cloud) tilts it too, and a bent or wavy shaft
  // (several of the thesis's hooks and sticks) has no one axis. The axis is re-fitted on the
  // grip, the 5 cm of the handle half nearest its end (the thesis's grips are 6-8 cm long, some
  // thicker than the shaft), where the thesis's canonical frame puts -Y, from the middles of its
  // cross-sections: each slab's extent across, not its point density, places its centre.
  for (int iter = 0; iter < 3; ++iter) {
    double lo = 1e9, hi = -1e9;
    for (const auto& p : pts) {
      const double y = (p.cast<double>() - o).dot(han);
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    const double mid = std::max(0.5 * (lo + hi), hi - kGripLength);
    Eigen::Vector3d u = han.unitOrthogonal(), w = han.cross(u);
    constexpr int kSlabs = 6;
    std::vector<std::vector<double>> su(kSlabs), sw(kSlabs);
    for (const auto& p : pts) {
      const Eigen::Vector3d d = p.cast<double>() - o;
      const double y = d.dot(han);
      if (y < mid) continue;
      const int k = std::min(kSlabs - 1, static_cast<int>((y - mid) / (hi - mid + 1e-12) * kSlabs));
      su[k].push_back(d.dot(u));
      sw[k].push_back(d.dot(w));
    }
    // Least-squares line through the slab centres (y_k, centre_k).
    std::vector<Eigen::Vector3d> centres;
    for (int k = 0; k < kSlabs; ++k) {
      if (su[k].size() < 5) continue;
      // The cross-section's centre from its extents in 8 directions (the least-squares point
      // whose projection on each direction is the middle of the extent along it): exact for a
      // symmetric section, and a square bar seen along its diagonal no longer hangs on the few
      // points at its corners.
      Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      std::vector<double> proj(su[k].size());
      for (int j = 0; j < 8; ++j) {
        const double ang = j * 3.14159265358979323846 / 8;
        const Eigen::Vector2d dir(std::cos(ang), std::sin(ang));
        for (size_t i = 0; i < proj.size(); ++i) proj[i] = dir.x() * su[k][i] + dir.y() * sw[k][i];
        const double m = 0.5 * (quantile(proj, 0.02) + quantile(proj, 0.98));
        a += dir * dir.transpose();
        b += dir * m;
      }
      const Eigen::Vector2d c = a.ldlt().solve(b);
      const double cy = mid + (k + 0.5) * (hi - mid) / kSlabs;
      centres.emplace_back(cy, c.x(), c.y());
    }
    if (centres.size() < 4) break;
    // Least-squares line through the slab centres.
    double my = 0, mu = 0, mw = 0;
    for (const auto& c : centres) {
      my += c[0];
      mu += c[1];
      mw += c[2];
    }
    const double n = static_cast<double>(centres.size());
    my /= n;
    mu /= n;
    mw /= n;
    double syy = 0, syu = 0, syw = 0;
    for (const auto& c : centres) {
      syy += (c[0] - my) * (c[0] - my);
      syu += (c[0] - my) * (c[1] - mu);
      syw += (c[0] - my) * (c[2] - mw);
    }
    if (syy <= 0) break;
    const Eigen::Vector3d a = (han + (syu / syy) * u + (syw / syy) * w).normalized();
    han = a;
  }
  // Candidate effector/symmetry axes, from the principal axes of the cloud across the handle.
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - han * han.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ps(across * cov * across);
  // 3. Symmetry plane: the candidate with the smaller mirrored distance.
  const KdTree tree(pts);
  const std::vector<Eigen::Vector3f> sample =
      subsample(pts, static_cast<size_t>(std::max(params.mirror_samples, 10)));
  // The principal axes across are ill-defined when the two spreads are alike (a rake as wide
  // as it is deep), so the plane through the handle axis that mirrors the tool best is searched
  // over every direction from the first principal axis (3-degree steps on a third of the
  // sample, then 0.5-degree steps on all of it).
  const Eigen::Vector3d p0 = ps.eigenvectors().col(1), p1 = ps.eigenvectors().col(2);
  const auto normal_at = [&](double deg) {
    const double t = deg / kRadToDeg;
    return Eigen::Vector3d(std::cos(t) * p0 + std::sin(t) * p1);
  };
  const std::vector<Eigen::Vector3f> coarse = subsample(sample, sample.size() / 3 + 1);
  double best_deg = 0, best_m = mirror_distance(tree, coarse, o, p0);
  for (double deg = 3; deg < 180; deg += 3) {
    const double m = mirror_distance(tree, coarse, o, normal_at(deg));
    if (m < best_m) {
      best_m = m;
      best_deg = deg;
    }
  }
  best_m = mirror_distance(tree, sample, o, normal_at(best_deg));
  for (double deg = best_deg - 2.5; deg <= best_deg + 2.5; deg += 0.5) {
    const double m = mirror_distance(tree, sample, o, normal_at(deg));
    if (m < best_m) {
      best_m = m;
      best_deg = deg;
    }
  }
  // Candidates: the best plane's normal and the direction across both; c0 the thinner one.
  Eigen::Vector3d c0 = normal_at(best_deg), c1 = han.cross(c0).normalized();
  if (c0.dot(cov * c0) > c1.dot(cov * c1)) std::swap(c0, c1);
  const double m0 = mirror_distance(tree, sample, o, c0);
  const double m1 = mirror_distance(tree, sample, o, c1);
  Eigen::Vector3d sym = m0 <= m1 ? c0 : c1;
  Eigen::Vector3d eff = m0 <= m1 ? c1 : c0;
  // Both planes mirror the tool about as well (a flat shovel blade, a bar): the effector faces
  // along the thinner axis across the handle (a blade pushes with its face), as the thesis's
  // canonical shovels do; otherwise the choice would follow noise in the mirrored distances.
  if (std::max(m0, m1) <= params.both_symmetric_ratio * std::min(m0, m1)) {
    eff = c0;
    sym = c1;
  }
  // ... unless the effector clearly reaches out to one side along one candidate only: that
  // candidate is f_eff (a partly seen model can look mirror-symmetric about the wrong plane,
  // e.g. a wide rake seen from the front, or a thin blade about its own mid-plane).
  const double a0 = reach_asymmetry(pts, o, han, c0), a1 = reach_asymmetry(pts, o, han, c1);
  if (std::max(a0, a1) >= params.min_asymmetry_m &&
      std::max(a0, a1) >= params.asymmetry_ratio * std::min(a0, a1)) {
    eff = a0 > a1 ? c0 : c1;
    sym = a0 > a1 ? c1 : c0;
  }
  f.symmetry_mirror_m = std::min(m0, m1);
  f.other_mirror_m = std::max(m0, m1);
  // 6. Sign of f_eff: the side of the handle axis the effector half reaches further towards
  // (the thesis's "furthest point" rule, made robust to very wide rakes by comparing the
  // 1st/99th percentiles of the effector half against the handle half's axis).
  std::vector<double> eff_half, han_half_x, han_half_width;
  double ymin = 1e9, ymax = -1e9;
  for (const auto& p : pts) {
    const double y = (p.cast<double>() - o).dot(han);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  const double ymid = 0.5 * (ymin + ymax);
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - o;
    if (d.dot(han) < ymid)
      eff_half.push_back(d.dot(eff));
    else
      han_half_x.push_back(d.dot(eff));
  }
  // The handle's axis across: the middle of its extent. The median of a partly seen bar's
  // surface lies on the side the camera saw; the extent's middle does not.
  const auto middle = [](const std::vector<double>& v) {
    return 0.5 * (quantile(v, 0.02) + quantile(v, 0.98));
  };
  double axis_x = middle(han_half_x);
  for (double x : han_half_x) han_half_width.push_back(std::abs(x - axis_x));
  const double half_width = std::max(quantile(han_half_width, 0.95), 0.002);
  const double reach_pos = quantile(eff_half, 0.995) - axis_x;
  const double reach_neg = axis_x - quantile(eff_half, 0.005);
  if (reach_neg > reach_pos) {
    // The handle's axis was measured along the unflipped axis: it flips with it.
    eff = -eff;
    axis_x = -axis_x;
  }
  // 7. f_sym = f_eff x f_han... the frame must be right-handed with Z = X x Y.
  sym = eff.cross(han);
  f.centroid = o;
  f.axes.col(0) = eff;
  f.axes.col(1) = han;
  f.axes.col(2) = sym;
  f.eigenvalues = Eigen::Vector3d(eff.dot(cov * eff), han.dot(cov * han), sym.dot(cov * sym));
  // A stick: the effector half reaches no further from the handle axis than a few handle
  // half-widths, across (f_eff) and sideways (f_sym). A shovel's blade barely reaches across
  // but is wide sideways: not a stick.
  std::vector<double> eff_side, han_side;
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - o;
    (d.dot(han) < ymid ? eff_side : han_side).push_back(d.dot(sym));
  }
  const double side_axis = middle(han_side);
  for (double& z : han_side) z = std::abs(z - side_axis);
  const double side_half_width = std::max(quantile(han_side, 0.95), 0.002);
  const double side_reach =
      std::max(quantile(eff_side, 0.995) - side_axis, side_axis - quantile(eff_side, 0.005));
  f.stick = std::max(reach_pos, reach_neg) < params.stick_ratio * half_width &&
            side_reach < params.stick_ratio * side_half_width;
  // A stick's cross-section has no principal axes worth the name (a square bar's covariance is
  // the same in every direction across it). With normals, its faces give the axes instead: the
  // normals' directions across the handle, folded modulo 90 degrees, agree on the faces' turn.
  if (f.stick && cloud.has_normals() && cloud.normals.size() == cloud.points.size()) {
    double re = 0, im = 0, wsum = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.points[i].allFinite() || !cloud.normals[i].allFinite()) continue;
      const Eigen::Vector3d n = cloud.normals[i].cast<double>();
      const double a = n.dot(eff), b = n.dot(sym), w = a * a + b * b;
      if (w < 0.25) continue;  // a normal along the handle (its end): no information
      const double th = std::atan2(b, a);
      re += w * std::cos(4 * th);
      im += w * std::sin(4 * th);
      wsum += w;
    }
    if (wsum > 0 && std::hypot(re, im) > params.stick_face_agreement * wsum) {
      // The face direction nearest the current effector axis (which keeps its sign rule).
      const double face = std::atan2(im, re) / 4;  // in (-45, 45] degrees from eff
      const Eigen::Vector3d turned = std::cos(face) * eff + std::sin(face) * sym;
      eff = turned.normalized();
      sym = eff.cross(han);
      f.axes.col(0) = eff;
      f.axes.col(2) = sym;
      f.eigenvalues = Eigen::Vector3d(eff.dot(cov * eff), han.dot(cov * han), sym.dot(cov * sym));
      std::vector<double> x;
      for (const auto& p : pts)
        if ((p.cast<double>() - o).dot(han) >= ymid) x.push_back((p.cast<double>() - o).dot(eff));
      axis_x = middle(x);
    }
  }

  // Frame coordinates relative to o.
  std::vector<Eigen::Vector3d> c(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) c[i] = f.axes.transpose() * (pts[i].cast<double>() - o);
  const double axis_z = [&] {
    std::vector<double> z;
    for (const auto& v : c)
      if (v.y() >= ymid) z.push_back(v.z());
    return middle(z);
  }();
  // Base frame b: orientation of f, origin on the handle axis at its most positive point.
  f.base.linear() = f.axes;
  f.base.translation() = o + f.axes * Eigen::Vector3d(axis_x, ymax, axis_z);

  // Tooltip in base coordinates (the rule of tooltip_by_rule on the canonical cloud).
  const Eigen::Vector3d base_o = f.base.translation();
  double cx = 0;
  for (const auto& v : c) cx += v.x();
  cx /= static_cast<double>(c.size());
  if (f.stick) {
    // The handle's end: lowest handle coordinate among dense points, on the axis.
    std::vector<double> ys;
    for (const auto& v : c) ys.push_back(v.y());
    const double yend = quantile(ys, 0.002);
    f.tooltip = o + f.axes * Eigen::Vector3d(axis_x, yend, axis_z);
  } else {
    std::vector<std::pair<double, size_t>> cand;
    for (size_t i = 0; i < c.size(); ++i) {
      if (c[i].y() > ymid) continue;
      const Eigen::Vector3d b = f.axes * c[i] + o - base_o;  // relative to the base origin
      cand.push_back({0.8 * (c[i].x() - cx) + 0.2 * b.norm(), i});
    }
    std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    size_t chosen = cand.empty() ? 0 : cand.front().second;
    for (const auto& [score, i] : cand) {
      if (tree.radius_count(pts[i], static_cast<float>(params.tip_density_radius_m)) >=
          static_cast<size_t>(params.tip_min_neighbors) + 1) {
        chosen = i;
        break;
      }
    }
    Eigen::Vector3d tip = c[chosen];
    tip.z() = axis_z;  // onto the symmetry plane (through the handle's axis)
    f.tooltip = o + f.axes * tip;
  }
  f.ok = true;
  return f;
}

PointCloud canonize(const PointCloud& cloud, const ToolFrame& frame) {
  return transform_cloud(cloud, frame.base.inverse(), "tool");
}

Canonization canonize_model(const PointCloud& model, const ToolFrameParams& params,
                            double min_end_ratio, double min_end_difference_m) {
  Canonization out;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(model.size());
  for (const auto& p : model.points)
    if (p.allFinite()) pts.push_back(p.cast<double>());
  if (pts.size() < 50) {
    out.error = "canonize: the model has " + std::to_string(pts.size()) +
                " finite points (at least 50 needed)";
    return out;
  }
  // The long axis and the spread of the cross-section at each end (the outer 15 % of the
  // length): an effector spreads, a handle's end does not.
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (const auto& p : pts) o += p;
  o /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - o) * (p - o).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d axis = es.eigenvectors().col(2);
  double lo = 1e18, hi = -1e18;
  for (const auto& p : pts) {
    const double t = (p - o).dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  const double slab = 0.15 * (hi - lo);
  std::vector<Eigen::Vector3d> lo_end, hi_end;
  for (const auto& p : pts) {
    const double t = (p - o).dot(axis);
    if (t <= lo + slab) lo_end.push_back(p);
    if (t >= hi - slab) hi_end.push_back(p);
  }
  // Spread = 95th percentile of the distance from the end's own centre line, so the effector's
  // offset from the handle axis counts as much as its width.
  const auto spread = [&](const std::vector<Eigen::Vector3d>& end) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : end) c += p;
    c /= static_cast<double>(std::max<size_t>(end.size(), 1));
    std::vector<double> r;
    for (const auto& p : end) {
      const Eigen::Vector3d d = p - c;
      r.push_back((d - d.dot(axis) * axis).norm());
    }
    return std::max(quantile(r, 0.95), 1e-4);
  };
  const double s_lo = spread(lo_end), s_hi = spread(hi_end);
  out.end_spread_ratio = std::max(s_lo, s_hi) / std::min(s_lo, s_hi);
  out.handle_end_spread_m = std::min(s_lo, s_hi);
  out.effector_end_spread_m = std::max(s_lo, s_hi);
  // estimate_tool_frame takes the handle side from the origin: put a virtual origin 2 cm
  // beyond the handle's end, or use the model's own origin when the ends are alike.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (out.end_spread_ratio >= min_end_ratio &&
      out.effector_end_spread_m - out.handle_end_spread_m >= min_end_difference_m) {
    out.handle_side = HandleSide::Shape;
    const bool handle_at_lo = s_lo < s_hi;
    const double t_end = handle_at_lo ? lo - 0.02 : hi + 0.02;
    shift = o + t_end * axis;
  } else {
    out.handle_side = HandleSide::Origin;
  }
  PointCloud shifted = model;
  for (auto& p : shifted.points) p = (p.cast<double>() - shift).cast<float>();
  out.frame = estimate_tool_frame(shifted, params);
  if (!out.frame.ok) {
    out.error = out.frame.error;
    return out;
  }
  out.frame.centroid += shift;
  out.frame.base.translation() += shift;
  out.frame.tooltip += shift;
  out.to_canonical = out.frame.base.inverse();
  out.tooltip = out.to_canonical * out.frame.tooltip;
  out.ok = true;
  return out;
}

GraspAngles grasp_angles(const Eigen::Isometry3d& P) {
  GraspAngles g;
  const Eigen::Matrix3d R = P.linear();
  const Eigen::Vector3d x = R.col(0), y = R.col(1);
  g.phi_deg = std::atan2(x.z(), x.x()) * kRadToDeg;
  g.tilt_deg = std::atan2(-y.x(), y.y()) * kRadToDeg;
  // Roll (about the effector axis): how far the handle leaves the plane spanned by the hand's
  // Y axis and the effector axis.
  const Eigen::Vector3d side = x.cross(Eigen::Vector3d::UnitY());
  const double sn = side.norm();
  g.roll_deg = sn > 1e-9 ? std::asin(std::clamp(y.dot(side / sn), -1.0, 1.0)) * kRadToDeg : 90.0;
  g.delta_cm = -P.translation().y() * 100.0;
  return g;
}

}  // namespace affordflow
