// Tool incorporation against the simulator's ground truth: ICP, seg2cloud, reconstruction,
// tool frame, pose estimation, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "perception/cloud_filters.h"
#include "perception/icp.h"
#include "perception/incorporation.h"
#include "perception/kdtree.h"
#include "perception/segmentation.h"
#include "perception/tool_frame.h"

namespace affordflow {
namespace {

/// Distance from p (hand frame) to the surface of the tool's boxes held with grasp g.
double surface_distance(const sim::ToolModel& tool, const sim::Grasp& g, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = sim::grasp_transform(g).inverse() * p;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : tool.boxes) {
    const Eigen::Vector3d l = b.rotation.transpose() * (c - b.center);
    const Eigen::Vector3d q = l.cwiseAbs() - b.half;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    best = std::min(best, std::abs(outside + inside));
  }
  return best;
}

TEST(KdTree, NearestMatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Vector3f> pts(2000);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const KdTree tree(pts);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng));
    size_t best = 0;
    for (size_t j = 1; j < pts.size(); ++j)
      if ((pts[j] - q).squaredNorm() < (pts[best] - q).squaredNorm()) best = j;
    uint32_t idx;
    float d2;
    ASSERT_TRUE(tree.nearest(q, idx, d2));
    EXPECT_EQ(idx, best);
  }
  const KdTree empty(std::vector<Eigen::Vector3f>{});
  uint32_t idx;
  float d2;
  EXPECT_FALSE(empty.nearest(Eigen::Vector3f::Zero(), idx, d2));
}

class IcpRecovers : public ::testing::TestWithParam<bool> {};

TEST_P(IcpRecovers, KnownTransformOfAToolCloud) {
  const sim::ToolModel tool = sim::make_tool("hook", 3);
  const IcpTarget target(tool.cloud);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = (Eigen::AngleAxisd(0.12, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(-0.08, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.012, -0.008, 0.006);
  // Source = target points moved by truth^-1 (so truth maps source onto target), with noise.
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.f, 0.0005f);
  std::vector<Eigen::Vector3f> src;
  for (const auto& p : tool.cloud.points)
    src.push_back((truth.inverse() * p.cast<double>()).cast<float>() +
                  Eigen::Vector3f(n(rng), n(rng), n(rng)));
  IcpParams params;
  params.point_to_plane = GetParam();
  params.max_iterations = 60;
  params.max_correspondence_m = 0.05;
  const IcpResult r = icp(src, target, Eigen::Isometry3d::Identity(), params);
  const Eigen::Isometry3d err = r.transform * truth.inverse();
  EXPECT_LT(err.translation().norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 0.5);
  EXPECT_GT(r.inlier_fraction, 0.99);
  EXPECT_LT(r.rmse_m, 0.0015);
}
INSTANTIATE_TEST_SUITE_P(PointToPointAndPlane, IcpRecovers, ::testing::Values(false, true));

TEST(Seg2Cloud, RenderedViewLiesOnTheTrueToolSurface) {
  const sim::ToolModel tool = sim::make_tool("rake", 2);
  for (double phi : {-90.0, 0.0, 90.0}) {
    const sim::Grasp g{phi, 0.0};
    const sim::View v = sim::render_view(tool, g, 0, 11);
    const ViewCloud vc = view_to_cloud(v, ViewCloudParams{});
    ASSERT_TRUE(vc.error.empty()) << vc.error;
    ASSERT_GT(vc.cloud.size(), 300u);
    std::vector<double> d;
    for (const auto& p : vc.cloud.points) d.push_back(surface_distance(tool, g, p.cast<double>()));
    std::sort(d.begin(), d.end());
    EXPECT_LT(d[d.size() / 2], 0.002) << "phi " << phi;
    EXPECT_LT(d[d.size() * 95 / 100], 0.006) << "phi " << phi;
  }
}

TEST(Segmentation, MaskFollowsTheToolAndHand) {
  const sim::ToolModel tool = sim::make_tool("hoe", 1);
  const sim::View v = sim::render_view(tool, {0, 0}, 0, 5);
  const SegmentResult s = segment_closest_blob(v.depth, {});
  ASSERT_TRUE(s.error.empty()) << s.error;
  size_t hit = 0, total = 0, table = 0;
  for (int y = 0; y < v.depth.height; ++y)
    for (int x = 0; x < v.depth.width; ++x) {
      const uint16_t l = v.label.row<uint16_t>(y)[x];
      const bool m = s.mask.row<uint8_t>(y)[x] != 0;
      if (l == 1 && v.depth.row<float>(y)[x] > 0) {
        ++total;
        hit += m;
      }
      if (l == 3 && m) ++table;
    }
  EXPECT_GT(static_cast<double>(hit) / total, 0.9);
  EXPECT_LT(table, total / 50);
}

/// The segmentation's definition computed the plain way: every valid depth sorted for the
/// quantile, the clean-up and the components on the whole image.
SegmentResult reference_segment(const Image& depth, const SegmentParams& p) {
  SegmentResult r;
  cv::Mat d(depth.height, depth.width, CV_32F);
  std::vector<float> valid;
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.row<float>(y)[x];
      d.at<float>(y, x) = std::isfinite(z) && z > 0 ? z : 0.f;
      if (d.at<float>(y, x) >= p.min_depth_m && d.at<float>(y, x) <= p.max_depth_m)
        valid.push_back(d.at<float>(y, x));
    }
  if (valid.empty()) return r;
  std::sort(valid.begin(), valid.end());
  r.closest_m =
      valid[std::min(valid.size() - 1, static_cast<size_t>(p.closest_quantile * valid.size()))];
  const float lo = static_cast<float>(std::max(p.min_depth_m, r.closest_m - 0.01));
  const float hi = static_cast<float>(r.closest_m + p.near_range_m);
  const float jump = static_cast<float>(p.depth_jump_m);
  cv::Mat mask(d.rows, d.cols, CV_8U, cv::Scalar(0));
  auto at = [&](int y, int x) { return d.at<float>(y, x); };
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float z = at(y, x);
      if (z < lo || z > hi) continue;
      bool edge = false;
      for (auto [dy, dx] : {std::pair{0, -1}, std::pair{0, 1}, std::pair{-1, 0}, std::pair{1, 0}}) {
        const int yy = y + dy, xx = x + dx;
        if (yy < 0 || xx < 0 || yy >= d.rows || xx >= d.cols) continue;
        if (at(yy, xx) > 0 && at(yy, xx) < z - jump) edge = true;
      }
      if (!edge) mask.at<uint8_t>(y, x) = 255;
    }
  const int k = 2 * p.morph_radius_px + 1;
  const cv::Mat se = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, se);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, se);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  if (best == 0 || best_area < p.min_pixels) return r;
  r.mask = Image(depth.width, depth.height, PixelFormat::kGray8);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (labels.at<int>(y, x) == best) r.mask.row<uint8_t>(y)[x] = 255;
  return r;
}

// The histogram quantile and the bounding-box clean-up give the plain computation's result,
// on rendered views and on a noisy image with NaN, zeros and out-of-range depths.
TEST(Segmentation, SameAsThePlainComputation) {
  std::vector<Image> depths;
  for (const char* name : {"hook3", "rake7", "stick2"})
    for (int k : {0, 2, 4})
      depths.push_back(sim::render_view(sim::tool_by_name(name), {0, 0}, k, 9).depth);
  Image noisy(200, 150, PixelFormat::kDepth32F);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < noisy.height; ++y)
    for (int x = 0; x < noisy.width; ++x) {
      // A blob at about 0.5 m with a nearer bump, a far background reaching past the range, and
      // scattered near speckles.
      float z = 0.8f + 1.7f * u(rng);
      if (x > 60 && x < 120 && y > 40 && y < 100) z = 0.5f + 0.02f * u(rng) - (x > 100) * 0.05f;
      if ((x * 13 + y * 11) % 1009 == 0) z = 0.05f + 0.6f * u(rng);
      if ((x * 7 + y * 3) % 41 == 0) z = std::numeric_limits<float>::quiet_NaN();
      if ((x + y * 5) % 37 == 0) z = 0;
      noisy.row<float>(y)[x] = z;
    }
  depths.push_back(noisy);
  for (size_t i = 0; i < depths.size(); ++i) {
    SCOPED_TRACE("image " + std::to_string(i));
    const SegmentResult a = segment_closest_blob(depths[i], {});
    const SegmentResult b = reference_segment(depths[i], {});
    ASSERT_TRUE(a.error.empty()) << a.error;
    EXPECT_EQ(a.closest_m, b.closest_m);
    ASSERT_EQ(a.mask.data.size(), b.mask.data.size());
    EXPECT_TRUE(a.mask.data == b.mask.data);
  }
}

TEST(BadInput, EmptyAllBackgroundAndNaNViewsGiveClearErrors) {
  CameraView f;
  ViewCloud vc = view_to_cloud(f, {});
  EXPECT_NE(vc.error.find("empty depth"), std::string::npos) << vc.error;

  f.depth = Image(640, 480, PixelFormat::kDepth32F);  // all zeros: no measurement
  vc = view_to_cloud(f, {});
  EXPECT_NE(vc.error.find("no valid depth"), std::string::npos) << vc.error;

  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      f.depth.row<float>(y)[x] = std::numeric_limits<float>::quiet_NaN();
  vc = view_to_cloud(f, {});
  EXPECT_NE(vc.error.find("no valid depth"), std::string::npos) << vc.error;

  // Only a far wall (no tool near the hand): segmented, but nothing in the hand-frame box.
  const sim::View v = sim::render_view(sim::make_tool("stick", 0), {0, 0}, 0, 1);
  f = v;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) f.depth.row<float>(y)[x] = 1.5f;
  vc = view_to_cloud(f, {});
  EXPECT_FALSE(vc.error.empty());

  Reconstruction rec = reconstruct({f, f}, {});
  EXPECT_FALSE(rec.error.empty());
  EXPECT_EQ(rec.rejected, 2);
  EXPECT_TRUE(rec.model.empty());

  const PoseEstimator est(sim::make_tool("hook", 0).cloud);
  const PoseEstimate e = est.estimate({f});
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.error.find("failed after 1 view"), std::string::npos) << e.error;

  // A model in the wrong frame (oriented at phi 90 and moved) is refused.
  PointCloud wrong = sim::oriented_cloud(sim::make_tool("hook", 0), {90, 0});
  for (auto& p : wrong.points) p = Eigen::Vector3f(p.y(), p.x(), p.z());
  EXPECT_THROW(PoseEstimator{wrong}, std::invalid_argument);
}

TEST(CameraView, ViewsOfAToolPoseAreNamedByOneRule) {
  EXPECT_EQ(view_timestamp(0, 0), 0);
  EXPECT_EQ(view_timestamp(3, 2), 3 * kViewsPerToolPose + 2);
  for (int64_t pose : {0, 1, 7, 149})
    for (int k : {0, 4, static_cast<int>(kViewsPerToolPose - 1)})
      EXPECT_EQ(tool_pose_of_timestamp(view_timestamp(pose, k)), pose);
  // A view that carries its tool-pose is grouped by it; one replayed from a recording (no
  // indices) by its timestamp.
  CameraView v;
  EXPECT_EQ(tool_pose_of(v, view_timestamp(5, 3)), 5);
  v.tool_pose = 9;
  v.view = 3;
  EXPECT_EQ(tool_pose_of(v, 0), 9);
  // The simulator's renderer leaves the indices to sim_camera_views.
  const sim::View r = sim::render_view(sim::make_tool("stick", 0), {0, 0}, 0, 1);
  EXPECT_EQ(r.tool_pose, -1);
  EXPECT_EQ(r.view, -1);
}

TEST(ToolFrame, CanonicalToolsGiveTheCanonicalFrame) {
  for (const char* name : {"rake4", "hoe2", "hook7", "shovel5"}) {
    const sim::ToolModel tool = sim::tool_by_name(name);
    const ToolFrame f = estimate_tool_frame(tool.cloud);
    ASSERT_TRUE(f.ok) << f.error;
    EXPECT_GT(f.axes.col(1).dot(Eigen::Vector3d::UnitY()), 0.97) << name;
    EXPECT_GT(f.axes.col(0).dot(Eigen::Vector3d::UnitX()), 0.9) << name;
    EXPECT_LT((f.tooltip - tool.tooltip).norm(), 0.01) << name;
    EXPECT_LT(f.base.translation().norm(), 0.01) << name;
  }
}

TEST(ToolFrame, TooltipRuleOnEveryLibraryToolAndOnlySticksAreSticks) {
  // A shovel's blade barely reaches across the handle axis but is wide sideways: it must not
  // take the stick rule (the handle's end), which put shovel tooltips 1-1.5 cm off.
  double worst = 0.0;
  for (const sim::ToolModel& tool : sim::default_library()) {
    const ToolFrame f = estimate_tool_frame(tool.cloud);
    ASSERT_TRUE(f.ok) << tool.name << ": " << f.error;
    EXPECT_EQ(f.stick, tool.family == "stick") << tool.name;
    worst = std::max(worst, (f.tooltip - tool.tooltip).norm());
    EXPECT_LT((f.tooltip - tool.tooltip).norm(), 0.01) << tool.name;  // the acceptance: 1 cm
  }
  std::printf("worst tooltip error over the 50 tools: %.1f mm\n", worst * 1000);
}

// Five exploration views of tools that used to go wrong: a hook whose effector points away
// from the camera, a square stick whose views see different faces (ICP turned them about the
// bar and the views were rejected; the palm's underside also pulled them), a rake and a hoe.
TEST(Reconstruction, FiveViewsCloseToTheTrueSurface) {
  struct Case {
    const char* family;
    int index;
    double phi;
  };
  for (const Case c :
       {Case{"hook", 4, 90}, Case{"stick", 0, 0}, Case{"rake", 1, -90}, Case{"hoe", 3, 0}}) {
    const sim::ToolModel tool = sim::make_tool(c.family, c.index);
    const sim::Grasp g{c.phi, 0};
    SCOPED_TRACE(tool.name + " phi " + std::to_string(c.phi));
    std::vector<CameraView> views;
    for (int k = 0; k < 5; ++k) views.push_back(sim::render_view(tool, g, k, 20 + k));
    const Reconstruction rec = reconstruct(views, {});
    ASSERT_TRUE(rec.error.empty()) << rec.error;
    EXPECT_EQ(rec.accepted, 5);
    EXPECT_EQ(rec.rejected, 0);
    ASSERT_TRUE(rec.model.has_normals());
    double sum = 0;
    for (const auto& p : rec.model.points) sum += surface_distance(tool, g, p.cast<double>());
    EXPECT_LT(sum / rec.model.size(), 0.003);
    // The palm (6 x 4 cm, its underside at y = 0) is not in the model: near the hand origin
    // only the handle (at most 12 mm from its axis) remains.
    for (const auto& p : rec.model.points)
      if (p.y() > -0.01) {
        ASSERT_LT(std::hypot(p.x(), p.z()), 0.015) << "a point of the palm";
      }
    const ToolFrame f = estimate_tool_frame(rec.model);
    ASSERT_TRUE(f.ok);
    EXPECT_EQ(f.stick, tool.family == "stick");
    EXPECT_LT((f.tooltip - sim::tooltip_in_hand(tool, g)).norm(), 0.01);
    if (!f.stick) {
      EXPECT_NEAR(grasp_angles(f.base).phi_deg, c.phi, 10);
    }
  }
}

TEST(PoseEstimation, RecoversGraspOfKnownTool) {
  for (const char* name : {"rake1", "hoe6", "hook2"}) {
    const sim::ToolModel tool = sim::tool_by_name(name);
    const PoseEstimator est(tool.cloud);
    for (double phi : {-90.0, 0.0, 90.0}) {
      const sim::Grasp g{phi, 0};
      std::vector<CameraView> views;
      for (int k = 0; k < 5; ++k) views.push_back(sim::render_view(tool, g, k, 40 + k));
      const PoseEstimate e = est.estimate(views);
      ASSERT_TRUE(e.ok) << name << " phi " << phi << ": " << e.error;
      EXPECT_NEAR(e.grasp.phi_deg, phi, 10) << name;
      EXPECT_NEAR(e.grasp.delta_cm, 0, 1.5) << name;
      EXPECT_LT((e.tooltip - sim::tooltip_in_hand(tool, g)).norm(), 0.01) << name << " " << phi;
    }
  }
}

}  // namespace
}  // namespace affordflow
