#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace affordflow {

namespace {

/// Depth in metres as a float matrix (0 = no measurement), whatever the input format.
bool depth_metres(const Image& depth, cv::Mat& out, std::string& error) {
  if (depth.empty()) {
    error = "empty depth image";
    return false;
  }
  if (depth.data.size() < depth.stride() * static_cast<size_t>(depth.height)) {
    error = "depth image buffer is smaller than width x height";
    return false;
  }
  out.create(depth.height, depth.width, CV_32F);
  if (depth.format == PixelFormat::kDepth32F) {
    for (int y = 0; y < depth.height; ++y) {
      const float* s = depth.row<float>(y);
      float* d = out.ptr<float>(y);
      for (int x = 0; x < depth.width; ++x) d[x] = std::isfinite(s[x]) && s[x] > 0 ? s[x] : 0.f;
    }
  } else if (depth.format == PixelFormat::kDepth16Mm) {
    for (int y = 0; y < depth.height; ++y) {
      const uint16_t* s = depth.row<uint16_t>(y);
      float* d = out.ptr<float>(y);
      for (int x = 0; x < depth.width; ++x) d[x] = static_cast<float>(s[x]) * 0.001f;
    }
  } else {
    error = "depth image must be float metres or 16-bit millimetres";
    return false;
  }
  return true;
}

}  // namespace

SegmentResult segment_closest_blob(const Image& depth, const SegmentParams& p) {
  SegmentResult r;
  cv::Mat d;
  if (!depth_metres(depth, d, r.error)) return r;
  std::vector<float> valid;
  valid.reserve(static_cast<size_t>(d.total()) / 4);
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x)
      if (row[x] >= p.min_depth_m && row[x] <= p.max_depth_m) valid.push_back(row[x]);
  }
  if (valid.empty()) {
    r.error = "no valid depth in range [" + std::to_string(p.min_depth_m) + ", " +
              std::to_string(p.max_depth_m) + "] m (empty or all-invalid view)";
    return r;
  }
  const size_t q =
      std::min(valid.size() - 1,
               static_cast<size_t>(p.closest_quantile * static_cast<double>(valid.size())));
  std::nth_element(valid.begin(), valid.begin() + static_cast<long>(q), valid.end());
  r.closest_m = valid[q];
  const float lo = static_cast<float>(std::max(p.min_depth_m, r.closest_m - 0.01));
  const float hi = static_cast<float>(r.closest_m + p.near_range_m);
  const float jump = static_cast<float>(p.depth_jump_m);
  cv::Mat mask(d.rows, d.cols, CV_8U, cv::Scalar(0));
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < d.cols; ++x) {
      const float z = row[x];
      if (z < lo || z > hi) continue;
      // A pixel next to a much nearer neighbour lies behind a depth edge: not connected.
      bool edge = false;
      if (x > 0 && row[x - 1] > 0 && row[x - 1] < z - jump) edge = true;
      if (x + 1 < d.cols && row[x + 1] > 0 && row[x + 1] < z - jump) edge = true;
      if (y > 0 && d.ptr<float>(y - 1)[x] > 0 && d.ptr<float>(y - 1)[x] < z - jump) edge = true;
      if (y + 1 < d.rows && d.ptr<float>(y + 1)[x] > 0 && d.ptr<float>(y + 1)[x] < z - jump)
        edge = true;
      if (!edge) m[x] = 255;
    }
  }
  if (p.morph_radius_px > 0) {
    const int k = 2 * p.morph_radius_px + 1;
    const cv::Mat se = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, se);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, se);
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) {
      best_area = area;
      best = i;
    }
  }
  if (best == 0 || best_area < p.min_pixels) {
    r.error = "no object: the largest near blob has " + std::to_string(best_area) +
              " pixels (at least " + std::to_string(p.min_pixels) + " needed)";
    return r;
  }
  r.mask = Image(depth.width, depth.height, PixelFormat::kGray8);
  r.mask.frame = depth.frame;
  for (int y = 0; y < d.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* z = d.ptr<float>(y);
    uint8_t* out = r.mask.row<uint8_t>(y);
    for (int x = 0; x < d.cols; ++x) {
      if (l[x] != best) continue;
      out[x] = 255;
      if (z[x] > 0) ++r.pixels;
    }
  }
  return r;
}

PointCloud seg2cloud(const Image& depth, const Image& mask, const CameraIntrinsics& in,
                     const Eigen::Isometry3d& T_hand_camera) {
  PointCloud out;
  out.frame = "hand";
  cv::Mat d;
  std::string error;
  if (!depth_metres(depth, d, error)) return out;
  const bool use_mask = !mask.empty();
  if (use_mask && (mask.width != depth.width || mask.height != depth.height ||
                   mask.format != PixelFormat::kGray8))
    return out;
  const Eigen::Matrix3f R = T_hand_camera.linear().cast<float>();
  const Eigen::Vector3f T = T_hand_camera.translation().cast<float>();
  const float ifx = static_cast<float>(1.0 / in.fx), ify = static_cast<float>(1.0 / in.fy);
  const float cx = static_cast<float>(in.cx), cy = static_cast<float>(in.cy);
  for (int y = 0; y < d.rows; ++y) {
    const float* z = d.ptr<float>(y);
    const uint8_t* m = use_mask ? mask.row<uint8_t>(y) : nullptr;
    for (int x = 0; x < d.cols; ++x) {
      if ((m && !m[x]) || !(z[x] > 0)) continue;
      const Eigen::Vector3f pc((static_cast<float>(x) - cx) * ifx * z[x],
                               (static_cast<float>(y) - cy) * ify * z[x], z[x]);
      out.points.push_back(R * pc + T);
    }
  }
  return out;
}

}  // namespace affordflow
