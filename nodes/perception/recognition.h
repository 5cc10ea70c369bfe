// Tool recognition (thesis 7 and 8.2): which of a set of known tools is in the hand, how it is
// held, and "unknown" when none fits. Two stages, the fast one first:
//  1. a nearest-neighbour classifier over a descriptor of the partial view that does not change
//     when the tool turns about the handle (height above the tool's lowest point x distance from
//     the handle axis), trained on partial views synthesised from each known model's cloud in
//     many grasps and camera elevations;
//  2. pose estimation (incorporation.h) of the classifier's candidates in their order against
//     the view, with its feasibility checks and a tighter test of how much of the view the
//     aligned model explains; the first candidate that fits wins, and when none of the first
//     few fits the tool is unknown. (Ranking the candidates by their fit instead was worse:
//     within a family a thinner or shorter variant often fits a view more tightly.)
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/types/camera_view.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "perception/incorporation.h"
#include "perception/kdtree.h"

namespace affordflow {

/// A known tool: its canonical model (handle along -Y from the origin) and names.
struct KnownTool {
  std::string name;
  std::string family;  ///< "" when not known; reported beside the name
  PointCloud canonical;
};

struct RecognitionParams {
  /// Pose estimation of the candidates; its view filter also prepares the view for the
  /// descriptor. Its free-space check looks for a measurement 4 pixels around a model point
  /// (estimate_pose: 2): a handle seen face-on has its side faces exactly on the silhouette,
  /// where the depth edge often loses the rim pixels, and with 2 pixels a fifth of a right
  /// model can seem to lie in free space.
  PoseParams pose = [] {
    PoseParams p;
    p.free_space_window_px = 4;
    return p;
  }();
  int training_views = 64;  ///< synthesised partial views per known tool
  uint64_t seed = 1;        ///< of the synthesised grasps and camera elevations
  /// Grasp displacement range of the synthesised views (cm). The descriptor measures heights
  /// from the tool's lowest point, so the displacement matters only where the crop box cuts the
  /// handle's top.
  double delta_min_cm = -3, delta_max_cm = 3;
  /// Camera elevation above the hand's X-Z plane seen from the tool (degrees), and the camera's
  /// distance from the hand and the point below the hand it looks at (metres): the exploration
  /// views of the simulated robot span -30..20 deg at 0.36 m, looking 0.17 m below the hand.
  double elevation_min_deg = -35, elevation_max_deg = 35;
  double camera_distance_m = 0.36;
  double camera_look_below_m = 0.17;
  int candidates = 3;  ///< at most this many of the classifier's ranking are verified
  /// The classifier's first candidate, when its alignment fails, is aligned again from this
  /// many initial phi guesses, refining this many (a single view's alignment can settle in a
  /// wrong turn of the tool, which the free-space check then rejects).
  int retry_starts = 16, retry_refine = 4;
  /// A view farther than this from every training view is unknown without verification (the
  /// descriptor distance, see view_descriptor()).
  double max_descriptor_distance = 0.6;
  /// A fitting candidate must explain the view closely: at least `min_explained` of the view's
  /// points within `explain_distance_m` of the aligned model (pose estimation's own inlier
  /// test, at 8 mm, lets a rake's tines explain a plate); the unexplained fraction also weighs
  /// `explain_weight_m` in the candidate's score.
  double explain_distance_m = 0.004;
  double min_explained = 0.90;
  double explain_weight_m = 0.01;
};

struct RecognitionCandidate {
  size_t tool = 0;        ///< index into the known tools
  double distance = 0;    ///< descriptor distance to its nearest training view
  bool verified = false;  ///< pose estimation ran for it
  bool fits = false;      ///< ... and found a feasible alignment
  double score = 0;       ///< the alignment's fit score (lower is better), when it fits
  double explained = 0;   ///< fraction of the view within explain_distance_m of the model
  std::string why;        ///< why it does not fit
};

struct Recognition {
  bool known = false;  ///< false = unknown (no known tool fits the view)
  size_t tool = 0;     ///< index into the known tools, when known
  std::string name, family;
  /// 0 when unknown; else the classifier's margin d_other / (d_tool + d_other) over the nearest
  /// other tool not rejected by verification: 0.5 = a tie, towards 1 = no other tool is close.
  double confidence = 0;
  PoseEstimate pose;  ///< the recognised tool's pose (grasp, tooltip, oriented model)
  std::vector<RecognitionCandidate> candidates;  ///< the classifier's ranking, best first
  std::string reason;                            ///< why unknown, or "" when known
  std::string error;  ///< the view itself is unusable (no tool in it); "" otherwise
  int views_tried = 0;
  int views_used = 0;     ///< usable views that ranked the tools
  bool cut_view = false;  ///< the view used reaches the image's lower border (head maybe cut)
};

/// The descriptor of a hand-frame view cloud (see the file comment): a normalised 2D histogram
/// of (height above the lowest point, distance from the handle axis) in 3 cm x 2 cm cells, the
/// square root of each bin, plus the largest distance from the axis in 2 cm slices over the
/// lowest 30 cm, the height extent and the handle's thickness (the median distance from the
/// axis of the points more than 15 cm above the lowest one and within 2 cm of the axis, which
/// tells apart tools of one family whose heads are alike). Non-finite points are left out; empty
/// when fewer than 10 finite points remain.
std::vector<float> view_descriptor(const PointCloud& hand_view);

/// A partial view synthesised from a canonical model: the model held with grasp (phi, delta),
/// seen by a pinhole camera at `elevation_deg` (params' distance and aim); back faces, grazing
/// surfaces and occluded points removed; then cropped and voxelised as `view` filters a real
/// view.
PointCloud synthetic_view(const PointCloud& canonical, double phi_deg, double delta_cm,
                          double elevation_deg, const RecognitionParams& params);

/// True when a segmentation mask reaches the image's lowest row: the held tool hangs down, so
/// its head is then cut off by the image border and the view cannot tell tools apart.
bool touches_lower_border(const Image& mask);

class ToolRecognizer {
 public:
  /// Builds the classifier and a pose estimator per known tool. Throws std::invalid_argument
  /// for an empty set, duplicate names, or a model that is not canonical (naming the tool).
  explicit ToolRecognizer(std::vector<KnownTool> known, RecognitionParams params = {});
  /// The same with the classifier trained on the given hand-frame views of each known tool
  /// (e.g. rendered by a simulator, or recorded) instead of synthesised ones; `views[i]` are
  /// views of known[i].
  ToolRecognizer(std::vector<KnownTool> known, const std::vector<std::vector<PointCloud>>& views,
                 RecognitionParams params = {});
  ~ToolRecognizer();
  ToolRecognizer(const ToolRecognizer&) = delete;
  ToolRecognizer& operator=(const ToolRecognizer&) = delete;

  size_t size() const { return known_.size(); }
  const KnownTool& tool(size_t i) const { return known_[i]; }
  const RecognitionParams& params() const { return p_; }
  /// Training views of known tool i.
  size_t training_views(size_t i) const { return counts_[i]; }

  /// One hand-frame view cloud (as view_to_cloud() makes it; non-finite points are left out);
  /// `frame`, when given, enables
  /// pose estimation's free-space check, which tells apart tools of one family best.
  Recognition recognize_cloud(const PointCloud& view, const CameraView* frame) const;
  /// Views of one held tool (up to the pose parameters' max_views): every usable view ranks
  /// the known tools (mean squared descriptor distance), and the first view whose tool does not
  /// reach the image's lower border (else the first usable one) verifies the ranking.
  Recognition recognize(const std::vector<const CameraView*>& views) const;

 private:
  void build(const std::vector<std::vector<PointCloud>>* views);
  /// Squared descriptor distance from `d` to each known tool's nearest training view.
  std::vector<float> tool_distances(const std::vector<float>& d) const;
  /// Verification of a ranking (squared distances per tool) on one view; `closest`, with
  /// several views, each tool's smallest squared distance over them, for the unknown test.
  Recognition recognize_ranked(const PointCloud& view, const CameraView* frame,
                               const std::vector<float>& best,
                               const std::vector<float>* closest = nullptr) const;
  std::vector<KnownTool> known_;
  RecognitionParams p_;
  std::vector<std::unique_ptr<PoseEstimator>> estimators_;
  std::vector<std::unique_ptr<KdTree>> trees_;  ///< of each canonical model
  std::vector<std::vector<float>> train_;       ///< training descriptors
  std::vector<size_t> train_tool_;              ///< their tools
  std::vector<size_t> counts_;                  ///< training views per tool
};

}  // namespace affordflow
