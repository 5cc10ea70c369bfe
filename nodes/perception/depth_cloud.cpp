#include "perception/depth_cloud.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

namespace affordflow {

namespace {

/// The number of coefficients a model takes (-1: unknown model); "" and "none" take any number
/// of zeros (none applied).
int model_coefficients(const std::string& model) {
  if (model == "plumb_bob") return 5;
  if (model == "rational_polynomial") return 8;
  if (model == "equidistant") return 4;
  if (model.empty() || model == "none") return 0;
  return -1;
}

bool finite_all(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

std::string check_camera_info(const CameraInfo& info, bool rectified) {
  if (info.width <= 0 || info.height <= 0)
    return "camera info: image size " + std::to_string(info.width) + "x" +
           std::to_string(info.height);
  if (static_cast<int64_t>(info.width) * info.height > (int64_t{1} << 26))
    return "camera info: image of " + std::to_string(info.width) + "x" +
           std::to_string(info.height) + " pixels is larger than 2^26";
  if (rectified) {
    if (!finite_all(info.P.data(), info.P.size()) || !(info.P[0] > 0) || !(info.P[5] > 0))
      return "camera info: P needs finite values with fx' = P[0] > 0 and fy' = P[5] > 0";
    return "";
  }
  if (!finite_all(info.K.data(), info.K.size()) || !(info.K[0] > 0) || !(info.K[4] > 0))
    return "camera info: K needs finite values with fx = K[0] > 0 and fy = K[4] > 0";
  const int n = model_coefficients(info.distortion_model);
  if (n < 0)
    return "camera info: unknown distortion model '" + info.distortion_model +
           "' (plumb_bob, rational_polynomial, equidistant, none)";
  if (!finite_all(info.D.data(), info.D.size())) return "camera info: D has a non-finite value";
  if (n == 0) {
    for (double d : info.D)
      if (d != 0.0)
        return "camera info: distortion model '" + info.distortion_model +
               "' with non-zero coefficients in D";
  } else if (static_cast<int>(info.D.size()) != n &&
             !(info.distortion_model == "plumb_bob" && info.D.size() == 4)) {
    return "camera info: distortion model '" + info.distortion_model + "' takes " +
           std::to_string(n) + " coefficients, D has " + std::to_string(info.D.size());
  }
  return "";
}

DepthRays make_depth_rays(const CameraInfo& info, bool rectified) {
  const std::string problem = check_camera_info(info, rectified);
  if (!problem.empty()) throw std::invalid_argument(problem);
  DepthRays r;
  r.info = info;
  r.rectified = rectified;
  const size_t w = static_cast<size_t>(info.width), h = static_cast<size_t>(info.height);
  r.xy.resize(w * h);
  const bool distorted = !rectified && model_coefficients(info.distortion_model) > 0 &&
                         std::any_of(info.D.begin(), info.D.end(), [](double d) { return d != 0; });
  if (!distorted) {
    // Pinhole: K for the camera's own image, P for a rectified one.
    const double fx = rectified ? info.P[0] : info.K[0], fy = rectified ? info.P[5] : info.K[4];
    const double cx = rectified ? info.P[2] : info.K[2], cy = rectified ? info.P[6] : info.K[5];
    const double s = rectified ? info.P[1] : info.K[1];  // skew
    for (size_t v = 0; v < h; ++v) {
      const double y = (static_cast<double>(v) - cy) / fy;
      for (size_t u = 0; u < w; ++u) {
        const double x = (static_cast<double>(u) - cx - s * y) / fx;
        r.xy[v * w + u] = Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y));
      }
    }
    return r;
  }
  cv::Mat pixels(static_cast<int>(w * h), 1, CV_64FC2);
  for (size_t v = 0; v < h; ++v)
    for (size_t u = 0; u < w; ++u)
      pixels.at<cv::Vec2d>(static_cast<int>(v * w + u)) =
          cv::Vec2d(static_cast<double>(u), static_cast<double>(v));
  const cv::Matx33d K(info.K[0], info.K[1], info.K[2], info.K[3], info.K[4], info.K[5], info.K[6],
                      info.K[7], info.K[8]);
  cv::Mat normalised;
  if (info.distortion_model == "equidistant") {
    cv::fisheye::undistortPoints(pixels, normalised, K, cv::Mat(info.D, true));
  } else {
    // OpenCV iterates the inverse; more iterations than its default 5 for strong distortion.
    cv::undistortPoints(
        pixels, normalised, K, cv::Mat(info.D, true), cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  }
  for (size_t i = 0; i < w * h; ++i) {
    const cv::Vec2d p = normalised.at<cv::Vec2d>(static_cast<int>(i));
    r.xy[i] = Eigen::Vector2f(static_cast<float>(p[0]), static_cast<float>(p[1]));
  }
  return r;
}

DepthCloudResult depth_to_cloud(const Image& depth, const DepthRays& rays,
                                const DepthCloudOptions& options) {
  DepthCloudResult out;
  const bool f32 = depth.format == PixelFormat::kDepth32F;
  if (!f32 && depth.format != PixelFormat::kDepth16Mm) {
    out.error = "depth image: the encoding must be 16UC1 (mm) or 32FC1 (m)";
    return out;
  }
  if (depth.width != rays.info.width || depth.height != rays.info.height) {
    out.error = "depth image of " + std::to_string(depth.width) + "x" +
                std::to_string(depth.height) + " with a camera info of " +
                std::to_string(rays.info.width) + "x" + std::to_string(rays.info.height);
    return out;
  }
  if (depth.data.size() < depth.stride() * static_cast<size_t>(depth.height)) {
    out.error = "depth image: " + std::to_string(depth.data.size()) + " bytes for " +
                std::to_string(depth.width) + "x" + std::to_string(depth.height) + " pixels";
    return out;
  }
  const float lo = options.min_range > 0 ? options.min_range : 0.0f;
  const float hi = options.max_range > 0 ? options.max_range : INFINITY;
  const size_t w = static_cast<size_t>(depth.width);
  out.cloud.points.resize(w * static_cast<size_t>(depth.height));
  size_t kept = 0;
  for (int v = 0; v < depth.height; ++v) {
    const Eigen::Vector2f* ray = rays.xy.data() + static_cast<size_t>(v) * w;
    if (f32) {
      const float* z = depth.row<float>(v);
      for (size_t u = 0; u < w; ++u) {
        const float d = z[u];
        if (!(d > 0.0f) || !std::isfinite(d) || d < lo || d > hi) continue;  // NaN fails d > 0
        out.cloud.points[kept++] = Eigen::Vector3f(ray[u].x() * d, ray[u].y() * d, d);
      }
    } else {
      const uint16_t* z = depth.row<uint16_t>(v);
      for (size_t u = 0; u < w; ++u) {
        if (z[u] == 0) continue;
        const float d = static_cast<float>(z[u]) * 0.001f;
        if (d < lo || d > hi) continue;
        out.cloud.points[kept++] = Eigen::Vector3f(ray[u].x() * d, ray[u].y() * d, d);
      }
    }
  }
  out.invalid = out.cloud.points.size() - kept;
  out.cloud.points.resize(kept);
  return out;
}

}  // namespace affordflow
