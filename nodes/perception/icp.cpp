#include "perception/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>

namespace affordflow {

IcpTarget::IcpTarget(const PointCloud& target)
    : tree_(target.points),
      normals_(target.has_normals() ? target.normals : std::vector<Eigen::Vector3f>{}) {}

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

IcpResult evaluate_alignment(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                             const Eigen::Isometry3d& t, double max_correspondence_m) {
  IcpResult r;
  r.transform = t;
  if (source.empty() || target.tree().size() == 0) return r;
  const Eigen::Matrix3f R = t.linear().cast<float>();
  const Eigen::Vector3f T = t.translation().cast<float>();
  const float max_d2 = static_cast<float>(max_correspondence_m * max_correspondence_m);
  double sum = 0;
  for (const auto& p : source) {
    uint32_t idx;
    float d2;
    if (!target.tree().nearest(R * p + T, idx, d2) || d2 > max_d2) continue;
    sum += d2;
    ++r.inliers;
  }
  r.inlier_fraction = static_cast<double>(r.inliers) / static_cast<double>(source.size());
  r.rmse_m = r.inliers ? std::sqrt(sum / static_cast<double>(r.inliers)) : 0.0;
  return r;
}

IcpResult icp(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
              const Eigen::Isometry3d& init, const IcpParams& params) {
  return icp(source, {}, target, init, params);
}

IcpResult icp(const std::vector<Eigen::Vector3f>& source,
              const std::vector<Eigen::Vector3f>& source_normals, const IcpTarget& target,
              const Eigen::Isometry3d& init, const IcpParams& params) {
  IcpResult result;
  result.transform = init;
  if (source.empty() || target.tree().size() == 0) return result;
  const bool plane = params.point_to_plane && target.has_normals();
  const bool check_normals = params.max_normal_angle_deg > 0 && target.has_normals() &&
                             source_normals.size() == source.size();
  const float min_cos =
      static_cast<float>(std::cos(params.max_normal_angle_deg * 0.017453292519943295));
  const auto& tnormals = target.normals();
  // Whether source point i (normal turned by R) may pair with target point idx.
  const auto compatible = [&](const Eigen::Matrix3f& R, size_t i, uint32_t idx) {
    return !check_normals || (R * source_normals[i]).dot(tnormals[idx]) >= min_cos;
  };
  const float max_d2 =
      static_cast<float>(params.max_correspondence_m * params.max_correspondence_m);
  const auto& tpts = target.tree().points();
  Eigen::Isometry3d t = init;
  for (int it = 0; it < params.max_iterations; ++it) {
    result.iterations = it + 1;
    const Eigen::Matrix3f R = t.linear().cast<float>();
    const Eigen::Vector3f T = t.translation().cast<float>();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    if (plane) {
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      size_t used = 0;
      const double w = params.point_weight;
      for (size_t i = 0; i < source.size(); ++i) {
        const Eigen::Vector3f pf = R * source[i] + T;
        uint32_t idx;
        float d2;
        if (!target.tree().nearest(pf, idx, d2) || d2 > max_d2 || !compatible(R, i, idx)) continue;
        const Eigen::Vector3d p = pf.cast<double>();
        const Eigen::Vector3d q = tpts[idx].cast<double>();
        const Eigen::Vector3d n = target.normals()[idx].cast<double>();
        Eigen::Matrix<double, 6, 1> j;
        j.head<3>() = p.cross(n);
        j.tail<3>() = n;
        const double r = (p - q).dot(n);
        A += j * j.transpose();
        b += j * r;
        // Point-to-point term: residual p - q, Jacobian [-[p]x  I].
        Eigen::Matrix<double, 3, 6> jp;
        jp.leftCols<3>() = -skew(p);
        jp.rightCols<3>() = Eigen::Matrix3d::Identity();
        A += w * jp.transpose() * jp;
        b += w * jp.transpose() * (p - q);
        ++used;
      }
      if (used < 6) break;
      const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(-b);
      if (!x.allFinite()) break;
      const double angle = x.head<3>().norm();
      step.linear() = angle > 1e-12
                          ? Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix()
                          : Eigen::Matrix3d::Identity();
      step.translation() = x.tail<3>();
    } else {
      Eigen::Vector3d ms = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      size_t used = 0;
      // Two passes would need the pairs stored; accumulate raw sums instead.
      for (size_t i = 0; i < source.size(); ++i) {
        const Eigen::Vector3f pf = R * source[i] + T;
        uint32_t idx;
        float d2;
        if (!target.tree().nearest(pf, idx, d2) || d2 > max_d2 || !compatible(R, i, idx)) continue;
        const Eigen::Vector3d p = pf.cast<double>();
        const Eigen::Vector3d q = tpts[idx].cast<double>();
        ms += p;
        mt += q;
        H += p * q.transpose();
        ++used;
      }
      if (used < 3) break;
      const double inv = 1.0 / static_cast<double>(used);
      ms *= inv;
      mt *= inv;
      H = H * inv - ms * mt.transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
      step.linear() = svd.matrixV() * D * svd.matrixU().transpose();
      step.translation() = mt - step.linear() * ms;
    }
    t = step * t;
    const double dang = Eigen::AngleAxisd(step.linear()).angle();
    if (step.translation().norm() < params.translation_epsilon_m &&
        dang < params.rotation_epsilon_rad) {
      result.converged = true;
      break;
    }
  }
  IcpResult fin = evaluate_alignment(source, target, t, params.max_correspondence_m);
  fin.iterations = result.iterations;
  fin.converged = result.converged;
  return fin;
}

}  // namespace affordflow
