// Depth image + CameraInfo -> cloud: against the closed form (pinhole), against seg2cloud (the
// existing back-projection of the simulator's views), and against OpenCV's forward projection
// (projectPoints, fisheye::projectPoints) for every distortion model: each pixel's point must
// project back onto that pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "perception/depth_cloud.h"
#include "perception/segmentation.h"

namespace affordflow {
namespace {

CameraInfo pinhole(int w, int h) {
  CameraInfo c;
  c.frame = "camera_depth_optical_frame";
  c.width = w;
  c.height = h;
  c.distortion_model = "plumb_bob";
  c.D = {0, 0, 0, 0, 0};
  c.K = {525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.P = {525.0, 0, 319.5, 0, 0, 525.0, 239.5, 0, 0, 0, 1, 0};
  return c;
}

/// A slanted plane's depth: z = 0.8 + 0.001 u + 0.0005 v metres.
Image slanted_depth(int w, int h) {
  Image img(w, h, PixelFormat::kDepth32F);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) img.row<float>(v)[u] = 0.8f + 0.001f * u + 0.0005f * v;
  return img;
}

TEST(DepthCloud, PinholeIsTheClosedFormAndSeg2cloud) {
  const CameraInfo info = pinhole(64, 48);
  const Image depth = slanted_depth(64, 48);
  DepthCloudResult r = depth_to_cloud(depth, make_depth_rays(info, false));
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.cloud.size(), 64u * 48u);
  EXPECT_EQ(r.invalid, 0u);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const Eigen::Vector3f& p = r.cloud.points[static_cast<size_t>(v * 64 + u)];
      const double z = depth.row<float>(v)[u];
      EXPECT_NEAR(p.z(), z, 1e-7);
      EXPECT_NEAR(p.x(), (u - 319.5) / 525.0 * z, 1e-6);
      EXPECT_NEAR(p.y(), (v - 239.5) / 525.0 * z, 1e-6);
    }
  }
  CameraIntrinsics in;
  in.width = 64;
  in.height = 48;
  const PointCloud ref = seg2cloud(depth, Image(), in, Eigen::Isometry3d::Identity());
  ASSERT_EQ(ref.size(), r.cloud.size());
  for (size_t i = 0; i < ref.size(); ++i)
    EXPECT_LT((ref.points[i] - r.cloud.points[i]).norm(), 1e-6f) << i;
}

// Rounding to millimetres moves z by at most 0.5 mm, so a point by at most 0.5 mm times the
// length of its ray (x/z, y/z, 1).
TEST(DepthCloud, MillimetreDepthGivesTheMetreCloudWithinHalfAMillimetreOfDepth) {
  const CameraInfo info = pinhole(64, 48);
  const Image metres = slanted_depth(64, 48);
  Image mm(64, 48, PixelFormat::kDepth16Mm);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      mm.row<uint16_t>(v)[u] = static_cast<uint16_t>(std::lround(metres.row<float>(v)[u] * 1000));
  const DepthRays rays = make_depth_rays(info, false);
  const DepthCloudResult a = depth_to_cloud(metres, rays), b = depth_to_cloud(mm, rays);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  float worst = 0;
  for (size_t i = 0; i < a.cloud.size(); ++i) {
    const float ray = Eigen::Vector3f(rays.xy[i].x(), rays.xy[i].y(), 1.0f).norm();
    worst = std::max(worst, (a.cloud.points[i] - b.cloud.points[i]).norm() / ray);
  }
  EXPECT_LE(worst, 0.0005f + 1e-6f);
}

/// Every pixel's point at depth 1 m projected by OpenCV with the calibration lands on the pixel.
void expect_projects_back(const CameraInfo& info, double tolerance_px) {
  Image depth(info.width, info.height, PixelFormat::kDepth32F);
  std::fill(reinterpret_cast<float*>(depth.data.data()),
            reinterpret_cast<float*>(depth.data.data()) + info.width * info.height, 1.0f);
  DepthCloudResult r = depth_to_cloud(depth, make_depth_rays(info, false));
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.cloud.size(), static_cast<size_t>(info.width * info.height));
  std::vector<cv::Point3d> points;
  for (const auto& p : r.cloud.points) points.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(info.K.data());
  std::vector<cv::Point2d> pixels;
  if (info.distortion_model == "equidistant") {
    cv::fisheye::projectPoints(points, pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                               cv::Mat(info.D, true));
  } else {
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::Mat(info.D, true),
                      pixels);
  }
  double worst = 0;
  for (int v = 0; v < info.height; ++v) {
    for (int u = 0; u < info.width; ++u) {
      const cv::Point2d q = pixels[static_cast<size_t>(v * info.width + u)];
      worst = std::max(worst, std::hypot(q.x - u, q.y - v));
    }
  }
  EXPECT_LT(worst, tolerance_px) << info.distortion_model;
}

TEST(DepthCloud, EveryDistortionModelIsUndoneAsOpenCVProjects) {
  CameraInfo info = pinhole(160, 120);
  info.K = {130.0, 0, 79.5, 0, 131.0, 59.5, 0, 0, 1};
  info.D = {-0.25, 0.08, 0.001, -0.0008, -0.01};  // a wide-angle depth camera's plumb_bob
  expect_projects_back(info, 0.01);
  info.distortion_model = "rational_polynomial";
  info.D = {-0.25, 0.08, 0.001, -0.0008, -0.01, 0.02, 0.005, 0.001};
  expect_projects_back(info, 0.01);
  info.distortion_model = "equidistant";
  info.D = {0.05, -0.01, 0.002, -0.0005};
  expect_projects_back(info, 0.01);
}

TEST(DepthCloud, ARectifiedImageIsProjectedWithP) {
  CameraInfo info = pinhole(32, 24);
  info.D = {-0.3, 0.1, 0, 0, 0};  // the raw image's distortion, not applied to image_rect
  info.P = {500.0, 0, 15.0, 0, 0, 510.0, 12.0, 0, 0, 0, 1, 0};
  Image depth = slanted_depth(32, 24);
  DepthCloudResult r = depth_to_cloud(depth, make_depth_rays(info, true));
  ASSERT_EQ(r.cloud.size(), 32u * 24u);
  const Eigen::Vector3f& p = r.cloud.points[5 * 32 + 7];
  const float z = depth.row<float>(5)[7];
  EXPECT_NEAR(p.x(), (7 - 15.0) / 500.0 * z, 1e-6);
  EXPECT_NEAR(p.y(), (5 - 12.0) / 510.0 * z, 1e-6);
}

TEST(DepthCloud, InvalidPixelsAreDroppedAndCounted) {
  const CameraInfo info = pinhole(4, 2);
  Image depth(4, 2, PixelFormat::kDepth32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float values[8] = {0.0f, nan, inf, -1.0f, 0.5f, 1.0f, 3.0f, 0.05f};
  std::copy(values, values + 8, reinterpret_cast<float*>(depth.data.data()));
  const DepthRays rays = make_depth_rays(info, false);
  DepthCloudResult r = depth_to_cloud(depth, rays);
  EXPECT_EQ(r.cloud.size(), 4u);  // 0.5, 1, 3, 0.05
  EXPECT_EQ(r.invalid, 4u);
  DepthCloudOptions o;
  o.min_range = 0.1f;
  o.max_range = 2.0f;
  r = depth_to_cloud(depth, rays, o);
  EXPECT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.invalid, 6u);
  Image mm(4, 2, PixelFormat::kDepth16Mm);  // all 0: no measurement
  r = depth_to_cloud(mm, rays);
  EXPECT_EQ(r.cloud.size(), 0u);
  EXPECT_EQ(r.invalid, 8u);
}

TEST(DepthCloud, BadCalibrationsAndImagesAreClearErrors) {
  CameraInfo info = pinhole(64, 48);
  info.K[0] = 0;
  EXPECT_NE(check_camera_info(info, false).find("fx = K[0] > 0"), std::string::npos);
  EXPECT_THROW(make_depth_rays(info, false), std::invalid_argument);
  info = pinhole(64, 48);
  info.distortion_model = "kannala";
  EXPECT_NE(check_camera_info(info, false).find("unknown distortion model 'kannala'"),
            std::string::npos);
  info = pinhole(64, 48);
  info.D = {0.1, 0.2};
  EXPECT_NE(check_camera_info(info, false).find("takes 5 coefficients, D has 2"),
            std::string::npos);
  info = pinhole(64, 48);
  info.distortion_model = "none";
  info.D = {0.1};
  EXPECT_NE(check_camera_info(info, false).find("non-zero"), std::string::npos);
  info = pinhole(0, 48);
  EXPECT_NE(check_camera_info(info, false).find("image size 0x48"), std::string::npos);
  info = pinhole(64, 48);
  info.P[0] = std::nan("");
  EXPECT_EQ(check_camera_info(info, false), "");  // P is not used for a raw image
  EXPECT_NE(check_camera_info(info, true).find("P needs"), std::string::npos);

  const DepthRays rays = make_depth_rays(pinhole(64, 48), false);
  EXPECT_NE(
      depth_to_cloud(slanted_depth(32, 48), rays).error.find("32x48 with a camera info of 64x48"),
      std::string::npos);
  EXPECT_NE(depth_to_cloud(Image(64, 48, PixelFormat::kRgb8), rays).error.find("16UC1"),
            std::string::npos);
  Image cut = slanted_depth(64, 48);
  cut.data.resize(100);
  EXPECT_NE(depth_to_cloud(cut, rays).error.find("100 bytes"), std::string::npos);
}

}  // namespace
}  // namespace affordflow
