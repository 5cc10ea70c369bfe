// Tool incorporation (methods.md 1.2 and 1.5): depth views -> hand-frame clouds -> merged
// oriented model; a canonical model + a view -> pose P, grasp parameters and tooltip.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/types/camera_view.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "perception/icp.h"
#include "perception/segmentation.h"
#include "perception/tool_frame.h"

namespace affordflow {

// The algorithms read a view's depth (kDepth32F metres or kDepth16Mm), intrinsics and camera
// and hand poses (robot root frame R); they take the views by reference or pointer, never by
// copy: a view's depth image is 1.2 MB.

struct ViewCloudParams {
  SegmentParams segment;
  /// Crop box in the hand frame. The thesis's box (0..0.35, -0.3..0, -0.15..0.15) assumes a tool
  /// along hand +X; in this project's hand frame tools hang along -Y down to -0.38 m and their
  /// effectors point to +-X or +-Z, so the default box is wider (see the report). Its top stops
  /// 8 mm below the hand origin: the palm's underside lies at y = 0 and, with the depth noise,
  /// reaches a few millimetres below it (the thesis removes the hand with an 8-10 cm sphere
  /// around the hand origin instead, `hand_radius_m`, which also removes the handle's top).
  Eigen::Vector3f crop_min{-0.20f, -0.45f, -0.20f};
  Eigen::Vector3f crop_max{0.20f, -0.008f, 0.20f};
  float hand_radius_m = 0.0f;  ///< points this near the hand origin are removed; 0 = off
  float voxel_m = 0.002f;      ///< per-view voxel grid (before the outlier filter); 0 = off
  int sor_k = 10;              ///< statistical outlier removal (thesis code: mean-K 10 ...)
  double sor_std = 3.0;        ///< ... std 3.0); k = 0 = off
  size_t min_points = 300;     ///< fewer points left = the view has no usable tool
  /// Normals from this many neighbours, facing the camera; 0 = none (pose estimation's views).
  int normals_k = 0;
};

struct ViewCloud {
  PointCloud cloud;  ///< hand frame, filtered
  SegmentResult segment;
  size_t raw_points = 0;
  std::string error;  ///< "" when the view is usable
};

/// Segmentation + seg2cloud + hand-frame filters for one view.
ViewCloud view_to_cloud(const CameraView& view, const ViewCloudParams& params);

struct ReconstructParams {
  /// Views get normals: the merge pairs only points whose normals agree within 45 degrees.
  ViewCloudParams view = [] {
    ViewCloudParams v;
    v.normals_k = 10;
    return v;
  }();
  IcpParams icp{30, 0.01, 1e-5, 1e-4, false, 0.05, 45.0};
  size_t icp_max_source = 1500;     ///< source points per ICP (deterministic subsample)
  double max_translation_m = 0.10;  ///< plausibility: per axis
  double max_rotation_deg = 30.0;   ///< plausibility: about any axis
  double max_rmse_m = 0.005;        ///< an alignment worse than this is also rejected
  std::vector<double> scales{1.0, 0.99, 1.01, 0.98, 1.02, 0.97, 1.03, 0.96, 1.04, 0.95};
  /// A view whose every ICP correction is implausible is kept uncorrected when it fits the
  /// model as it is (at least this fraction of its points within the correspondence distance,
  /// RMS within max_rmse_m); otherwise it is rejected.
  bool keep_kinematic_pose = true;
  bool largest_view_first = true;  ///< merge order: by decreasing points (else as given)
  double kinematic_min_inliers = 0.8;
  float merge_voxel_m = 0.002f;
  float final_radius_m = 0.01f;  ///< final radius outlier removal ...
  int final_min_neighbors = 12;  ///< ... neighbours needed; 0 = off
  int final_radius_passes = 1;
  int final_sor_k = 10;
};

struct ViewReport {
  bool accepted = false;
  std::string reason;  ///< why a view was rejected
  size_t points = 0;
  int tries = 0;
  bool kinematic = false;  ///< accepted without a correction (see keep_kinematic_pose)
  double scale = 1.0;
  double rmse_m = 0;
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
};

struct Reconstruction {
  PointCloud model;  ///< oriented model, hand frame
  std::vector<ViewReport> views;
  int accepted = 0, rejected = 0;
  std::string error;  ///< "" on success (at least one view accepted)
};

/// Merges the views of one held tool into an oriented model (methods.md 1.2 steps 3-5).
Reconstruction reconstruct(const std::vector<const CameraView*>& views,
                           const ReconstructParams& params);
/// The same for views held by value.
Reconstruction reconstruct(const std::vector<CameraView>& views, const ReconstructParams& params);
/// The same from already filtered hand-frame clouds.
Reconstruction merge_clouds(const std::vector<PointCloud>& clouds, const ReconstructParams& params);

struct PoseParams {
  /// The view is filtered at the alignment's own 3 mm voxel size (the outlier filter then has
  /// half the points of the reconstruction's 2 mm).
  ViewCloudParams view = [] {
    ViewCloudParams v;
    v.voxel_m = 0.003f;
    return v;
  }();
  float view_voxel_m = 0.003f;  ///< the view is voxelised for alignment
  size_t coarse_points = 250;   ///< source points in the coarse multi-start stage
  size_t fine_points = 700;     ///< ... and in the refinement
  int starts = 8;               ///< initial phi guesses, 360/starts apart
  int refine = 2;               ///< best coarse candidates refined
  IcpParams coarse{12, 0.03, 1e-5, 1e-4, true, 0.05};
  IcpParams fine{25, 0.008, 1e-6, 1e-5, true, 0.05};
  double max_translation_m = 0.10;  ///< feasibility, per axis
  /// Feasible tilt (about f_sym) and roll (about f_eff). The thesis's (0, 90) tilt window was
  /// centred on its 45-degree grasp; this simulator grasps with tilt 0 by default and 45 like
  /// the thesis's on request, hence -45..90 (a tool pointing out of the fingers or behind the
  /// thumb is still refused).
  double tilt_min_deg = -45, tilt_max_deg = 90;
  double roll_min_deg = -45, roll_max_deg = 45;
  double max_rmse_m = 0.004;
  double min_inlier_fraction = 0.8;
  double free_space_margin_m = 0.01;  ///< model points this far in front of the measured depth
  int free_space_window_px = 2;       ///< ... nearest measured depth within this many pixels
  double free_space_weight_m = 0.02;  ///< ... weigh this much (per unit fraction) in the score
  double max_free_space_fraction = 0.10;
  std::vector<double> scales{1.0, 0.98, 1.02};
  int max_views = 10;  ///< retry budget: views tried before failing
};

struct PoseEstimate {
  bool ok = false;
  std::string error;
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();  ///< canonical -> hand
  GraspAngles grasp;
  Eigen::Vector3d tooltip = Eigen::Vector3d::Zero();  ///< hand frame
  double rmse_m = 0, inlier_fraction = 0, free_space_fraction = 0, scale = 1.0;
  /// The alignment's score: rmse + 1 cm x (1 - inliers) + free-space weight x fraction (metres;
  /// lower is better); comparable between models aligned to the same view.
  double score = 0;
  int views_tried = 0, alignments = 0;
  PointCloud oriented;  ///< the model as held (hand frame)
};

/// Pose estimation against one canonical model (built once: k-d tree, normals, tooltip).
class PoseEstimator {
 public:
  /// Throws std::invalid_argument for a model that is empty or not canonical (handle along -Y
  /// from the origin).
  explicit PoseEstimator(PointCloud canonical, PoseParams params = {});
  const Eigen::Vector3d& model_tooltip() const { return tooltip_; }
  const PointCloud& model() const { return model_; }

  /// Tries the views in order (up to max_views) until one gives a feasible alignment.
  PoseEstimate estimate(const std::vector<const CameraView*>& views) const;
  /// The same for views held by value.
  PoseEstimate estimate(const std::vector<CameraView>& views) const;
  /// One hand-frame view cloud; `frame` (optional) enables the free-space check.
  PoseEstimate estimate_cloud(const PointCloud& view, const CameraView* frame) const;
  /// The same with another number of initial phi guesses and refined candidates (a retry
  /// after a failure).
  PoseEstimate estimate_cloud(const PointCloud& view, const CameraView* frame, int starts,
                              int refine) const;

 private:
  PointCloud model_;
  PoseParams p_;
  std::unique_ptr<IcpTarget> target_;
  Eigen::Vector3d tooltip_ = Eigen::Vector3d::Zero();
};

/// Checks a canonical model: "" or the problem.
std::string check_canonical(const PointCloud& model);

}  // namespace affordflow
