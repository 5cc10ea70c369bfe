// Tool recognition against the simulator's truth: the descriptor's invariance, recognition of
// known tools in unseen grasps, unknown tools, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "perception/recognition.h"
#include "recognition_training.h"

namespace affordflow {
namespace {

double distance(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

TEST(Recognition, DescriptorDoesNotChangeWhenTheToolTurnsAboutItsHandle) {
  const sim::ToolModel rake = sim::tool_by_name("rake3");
  const PointCloud a = sim::oriented_cloud(rake, {0, 0});
  const PointCloud b = sim::oriented_cloud(rake, {73, 0});
  const std::vector<float> da = view_descriptor(a), db = view_descriptor(b);
  ASSERT_EQ(da.size(), db.size());
  ASSERT_FALSE(da.empty());
  EXPECT_LT(distance(da, db), 0.02);
  // ... but it does tell a rake from a hoe.
  const std::vector<float> dh =
      view_descriptor(sim::oriented_cloud(sim::tool_by_name("hoe3"), {0, 0}));
  EXPECT_GT(distance(da, dh), 0.2);
  // Too few points: no descriptor.
  PointCloud few;
  few.points.resize(5, Eigen::Vector3f(0, -0.1f, 0));
  EXPECT_TRUE(view_descriptor(few).empty());
}

class RecognitionSet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const char* n : {"rake2", "hoe3", "hook5", "shovel1", "stick4", "stick7"})
      tools_.push_back(sim::tool_by_name(n));
    sim::RecognizerTraining training;
    training.views = 64;
    recognizer_ = sim::make_recognizer(tools_, training, RecognitionParams{}).release();
  }
  static void TearDownTestSuite() {
    delete recognizer_;
    recognizer_ = nullptr;
  }
  static std::vector<sim::ToolModel> tools_;
  static ToolRecognizer* recognizer_;
};
std::vector<sim::ToolModel> RecognitionSet::tools_;
ToolRecognizer* RecognitionSet::recognizer_ = nullptr;

TEST_F(RecognitionSet, RecognisesKnownToolsInGraspsNotTrainedOn) {
  std::mt19937_64 gen(4242);  // not the training seed
  std::uniform_real_distribution<double> phi(-90, 90), delta(-2, 2);
  int right = 0, cases = 0;
  for (const auto& tool : tools_) {
    for (int k = 0; k < 3; ++k) {
      const sim::Grasp g{phi(gen), delta(gen)};
      const CameraView v = sim::render_view(tool, g, 0, gen());
      const Recognition r = recognizer_->recognize({&v});
      ++cases;
      ASSERT_TRUE(r.error.empty()) << tool.name << ": " << r.error;
      if (!(r.known && r.name == tool.name))
        std::printf("%s phi %.0f delta %.1f: %s %s\n", tool.name.c_str(), g.phi_deg, g.delta_cm,
                    r.known ? r.name.c_str() : "unknown", r.reason.c_str());
      if (r.known && r.name == tool.name) {
        ++right;
        EXPECT_EQ(r.family, tool.family);
        EXPECT_GE(r.confidence, 0.5);
        EXPECT_LE(r.confidence, 1.0);
        EXPECT_TRUE(r.pose.ok);
        // The grasp estimate: the tooltip where the simulator put it.
        if (tool.family != "stick") {
          EXPECT_LT((r.pose.tooltip - sim::tooltip_in_hand(tool, g)).norm(), 0.02) << tool.name;
        }
      }
    }
  }
  // Two misses of 18 are allowed (recognize_tool.yaml measures 3.7 % over 600 views): a hook
  // whose arm points at the camera fits its own model only within 94 % of the view at 4 mm,
  // and stick4 and stick7 differ by 2.4 cm of length (hidden by the unknown grasp
  // displacement) and 1.4 mm of half-width.
  EXPECT_GE(right, cases - 2);
}

TEST_F(RecognitionSet, SeveralViewsRankTogether) {
  // A hook held with its arm pointing away from the camera (phi -90) hides most of the arm
  // behind the handle in the frontal view; the five exploration views rank the tools together
  // and the frontal one verifies.
  const sim::ToolModel hook = sim::tool_by_name("hook5");
  std::vector<CameraView> views;
  for (int k = 0; k < 5; ++k) views.push_back(sim::render_view(hook, {-90, 0.5}, k, 70 + k));
  std::vector<const CameraView*> all;
  for (const auto& v : views) all.push_back(&v);
  const Recognition r = recognizer_->recognize(all);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.views_used, 5);
  EXPECT_TRUE(r.known) << r.reason;
  EXPECT_EQ(r.name, "hook5");
}

TEST_F(RecognitionSet, ReportsToolsOutsideTheSetUnknown) {
  std::mt19937_64 gen(99);
  std::uniform_real_distribution<double> phi(-90, 90);
  for (const char* n : {"flat_top1", "star2", "flat_top3", "star4"}) {
    const sim::ToolModel t = sim::tool_by_name(n);
    const CameraView v = sim::render_view(t, {phi(gen), 0}, 0, gen());
    const Recognition r = recognizer_->recognize({&v});
    ASSERT_TRUE(r.error.empty()) << n << ": " << r.error;
    EXPECT_FALSE(r.known) << n << " recognised as " << r.name;
    EXPECT_EQ(r.confidence, 0.0);
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST_F(RecognitionSet, AViewWithoutAToolIsAnErrorNotAGuess) {
  CameraView v = sim::render_view(tools_[0], {0, 0}, 0, 1);
  std::fill(v.depth.data.begin(), v.depth.data.end(), 0);  // nothing measured
  const Recognition r = recognizer_->recognize({&v});
  EXPECT_FALSE(r.known);
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(recognizer_->recognize({}).error.empty(), false);
  const Recognition c = recognizer_->recognize_cloud(PointCloud{}, nullptr);
  EXPECT_FALSE(c.known);
  EXPECT_NE(c.error.find("no tool"), std::string::npos) << c.error;
  // NaN points (a file's holes) are left out: the rest of the view is still recognised.
  CameraView good = sim::render_view(tools_[1], {20, 0}, 0, 5);
  PointCloud cloud = view_to_cloud(good, RecognitionParams{}.pose.view).cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < cloud.size(); i += 7) cloud.points[i] = Eigen::Vector3f(nan, nan, nan);
  const Recognition h = recognizer_->recognize_cloud(cloud, &good);
  EXPECT_TRUE(h.error.empty()) << h.error;
  EXPECT_EQ(h.name, tools_[1].name);
  PointCloud all_nan;
  all_nan.points.assign(50, Eigen::Vector3f(nan, nan, nan));
  EXPECT_FALSE(recognizer_->recognize_cloud(all_nan, nullptr).error.empty());
}

TEST(Recognition, RefusesABadKnownSet) {
  EXPECT_THROW(ToolRecognizer({}, RecognitionParams{}), std::invalid_argument);
  const sim::ToolModel t = sim::tool_by_name("rake1");
  std::vector<KnownTool> twice{{"rake1", "rake", t.cloud}, {"rake1", "rake", t.cloud}};
  EXPECT_THROW(ToolRecognizer(twice, RecognitionParams{}), std::invalid_argument);
  // A model held 10 cm above the hand (the thesis's meshes as they are) is not canonical.
  PointCloud lifted = t.cloud;
  for (auto& p : lifted.points) p.y() += 0.10f;
  try {
    ToolRecognizer r({{"lifted", "rake", lifted}}, RecognitionParams{});
    FAIL() << "a non-canonical model was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lifted"), std::string::npos) << e.what();
  }
  // Training views for a tool that has none.
  std::vector<std::vector<PointCloud>> none(1);
  EXPECT_THROW(ToolRecognizer({{"rake1", "rake", t.cloud}}, none, RecognitionParams{}),
               std::invalid_argument);
}

TEST(Recognition, SyntheticViewsSeeOnlyTheFrontAndAreCropped) {
  const sim::ToolModel t = sim::tool_by_name("rake3");
  const PointCloud v = synthetic_view(t.cloud, 0, 0, 0, RecognitionParams{});
  ASSERT_GT(v.size(), 100u);
  size_t front = 0;
  for (const auto& p : v.points) {
    EXPECT_LE(p.y(), -0.008f + 1e-6f);  // the crop box's top
    front += p.z() > 0;
  }
  // The camera is on the hand's +Z side: most of what it sees faces it.
  EXPECT_GT(static_cast<double>(front) / static_cast<double>(v.size()), 0.6);
}

}  // namespace
}  // namespace affordflow
