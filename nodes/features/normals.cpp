#include "features/normals.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace affordflow {

bool smallest_eigenvector(double a00, double a01, double a02, double a11, double a12, double a22,
                          Eigen::Vector3d* out) {
  if (!std::isfinite(a00) || !std::isfinite(a01) || !std::isfinite(a02) || !std::isfinite(a11) ||
      !std::isfinite(a12) || !std::isfinite(a22))
    return false;
  // Scale to unit magnitude so the thresholds below are relative.
  const double scale = std::max(
      {std::abs(a00), std::abs(a01), std::abs(a02), std::abs(a11), std::abs(a12), std::abs(a22)});
  if (!(scale > 0.0)) return false;
  const double s = 1.0 / scale;
  a00 *= s, a01 *= s, a02 *= s, a11 *= s, a12 *= s, a22 *= s;

  // Smallest eigenvalue: Newton's method on p(l) = det(A - l I) from l = 0. For a symmetric
  // positive semi-definite A, p is decreasing and convex left of its smallest root, so the
  // iterates rise monotonically to it (from a tiny negative root, the first step lands left of
  // it); planar neighbourhoods converge in a few steps. Cheaper than the trigonometric closed
  // form, and as exact for a simple root.
  const double c2 = a00 + a11 + a22;
  const double c1 = a00 * a11 - a01 * a01 + a00 * a22 - a02 * a02 + a11 * a22 - a12 * a12;
  const double c0 =
      a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02);
  const double mean = c2 / 3.0;
  const double b00 = a00 - mean, b11 = a11 - mean, b22 = a22 - mean;
  const double spread =
      b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12);
  if (spread < 1e-24) return false;  // a multiple of the identity: no preferred direction
  // p(l) = -l^3 + c2 l^2 - c1 l + c0
  double lambda = 0.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double value = ((-lambda + c2) * lambda - c1) * lambda + c0;
    const double slope = (-3.0 * lambda + 2.0 * c2) * lambda - c1;
    if (!(slope < 0.0)) break;  // flat: a multiple root, lambda is as close as it gets
    const double step = value / slope;
    lambda -= step;
    // 1e-13 of the trace: far below any eigenvalue gap that defines a direction.
    if (std::abs(step) <= 1e-13 * c2) break;
  }

  // The eigenvector is orthogonal to the rows of A - lambda I: the largest cross product of two
  // rows (rank 2), or any vector orthogonal to the largest row (rank 1: a double eigenvalue).
  const Eigen::Vector3d r0(a00 - lambda, a01, a02), r1(a01, a11 - lambda, a12),
      r2(a02, a12, a22 - lambda);
  const Eigen::Vector3d c[3] = {r0.cross(r1), r0.cross(r2), r1.cross(r2)};
  int best = 0;
  double best_norm = c[0].squaredNorm();
  for (int i = 1; i < 3; ++i) {
    const double n2 = c[i].squaredNorm();
    if (n2 > best_norm) best = i, best_norm = n2;
  }
  if (best_norm > 1e-24) {
    *out = c[best] / std::sqrt(best_norm);
    return out->allFinite();
  }
  const Eigen::Vector3d rows[3] = {r0, r1, r2};
  int row = 0;
  for (int i = 1; i < 3; ++i)
    if (rows[i].squaredNorm() > rows[row].squaredNorm()) row = i;
  if (rows[row].squaredNorm() < 1e-24) return false;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  Eigen::Index smallest = 0;
  rows[row].cwiseAbs().minCoeff(&smallest);
  axis[smallest] = 1.0;
  const Eigen::Vector3d v = rows[row].cross(axis);
  *out = v.normalized();
  return out->allFinite();
}

size_t estimate_normals(const std::vector<Eigen::Vector3f>& points, const NormalOptions& options,
                        std::vector<Eigen::Vector3f>& normals) {
  normals.resize(points.size());  // every point is visited once
  size_t degenerate = 0;
  const Eigen::Vector3f viewpoint = options.viewpoint;
  for_each_neighbourhood(points, options.neighbours, options.backend, [&](const Neighbourhood& nb) {
    const Eigen::Vector3f& p = points[nb.point];
    const Eigen::Vector3f to_view = viewpoint - p;
    const size_t count = nb.size;
    Eigen::Vector3d direction;
    bool ok = false;
    if (count >= 3) {
      // Sums about the query point (small numbers), in double.
      double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
      for (size_t j = 0; j < count; ++j) {
        const double x = static_cast<double>(nb.x[j]) - p.x();
        const double y = static_cast<double>(nb.y[j]) - p.y();
        const double z = static_cast<double>(nb.z[j]) - p.z();
        sx += x, sy += y, sz += z;
        sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
      }
      const double inv = 1.0 / static_cast<double>(count);
      const double mx = sx * inv, my = sy * inv, mz = sz * inv;
      ok = smallest_eigenvector(sxx * inv - mx * mx, sxy * inv - mx * my, sxz * inv - mx * mz,
                                syy * inv - my * my, syz * inv - my * mz, szz * inv - mz * mz,
                                &direction);
    }
    Eigen::Vector3f normal;
    if (ok) {
      normal = direction.cast<float>();
      if (normal.dot(to_view) < 0.0f) normal = -normal;
    } else {
      ++degenerate;
      const float length = to_view.norm();
      normal = length > 0.0f ? Eigen::Vector3f(to_view / length) : Eigen::Vector3f::UnitZ();
    }
    normals[nb.point] = normal;
  });
  return degenerate;
}

NormalEstimate estimate_cloud_normals(const PointCloud& cloud, const NormalOptions& options) {
  NormalEstimate result;
  result.cloud.frame = cloud.frame;
  const bool colors = cloud.has_colors();
  result.cloud.points.reserve(cloud.size());
  if (colors) result.cloud.rgb.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) {
      ++result.dropped_non_finite;
      continue;
    }
    result.cloud.points.push_back(cloud.points[i]);
    if (colors) result.cloud.rgb.push_back(cloud.rgb[i]);
  }
  if (result.cloud.points.empty()) return result;
  result.degenerate = estimate_normals(result.cloud.points, options, result.cloud.normals);
  return result;
}

}  // namespace affordflow
